//! The presentation API used wrongly gives typed errors, and used rightly
//! presents validation-clean: a real X window (Xvfb) in this process, a
//! surface, a swapchain and a graph runner. One test: winit allows one event
//! loop per process.

use std::sync::Arc;

use lanterna::graph::{GraphRunner, LoadOp, RenderGraph};
use lanterna::present::{PresentMode, Surface, Swapchain, SwapchainDesc};
use lanterna::{Context, ContextDesc, Error, Validation};
use winit::event_loop::EventLoop;
use winit::platform::x11::EventLoopBuilderExtX11;

fn clear<'a>(frame: &lanterna::present::SwapchainFrame) -> RenderGraph<'a> {
    let mut g = RenderGraph::new();
    let target = g.import_swapchain(frame);
    g.add_pass("clear")
        .write_color(target, LoadOp::Clear([0.2, 0.4, 0.6, 1.0]));
    g
}

#[test]
fn misuse_is_refused_and_use_is_clean() {
    let x = lanterna_tests::window::XServer::start();
    // SAFETY (of set_var): the only test of this binary, set before any
    // thread that reads the environment starts.
    std::env::set_var("DISPLAY", &x.display);
    std::env::remove_var("WAYLAND_DISPLAY");

    let event_loop = EventLoop::builder().with_any_thread(true).build().unwrap();
    #[allow(deprecated)]
    let window = Arc::new(
        event_loop
            .create_window(
                winit::window::Window::default_attributes()
                    .with_inner_size(winit::dpi::PhysicalSize::new(64u32, 48u32)),
            )
            .unwrap(),
    );

    // A headless context cannot make surfaces.
    let headless = Context::new().unwrap();
    let e = Surface::new(&headless, window.clone()).unwrap_err();
    assert!(
        matches!(e, Error::Presentation { .. }) && e.to_string().contains("presenting_to"),
        "{e}"
    );
    drop(headless);

    let ctx = Context::with_desc(
        ContextDesc::default()
            .validation(Validation::Sync)
            .presenting_to(&event_loop)
            .unwrap(),
    )
    .unwrap();
    let log = ctx.validation_log();
    {
        let surface = Surface::new(&ctx, window.clone()).unwrap();
        let mut swapchain = Swapchain::new(&ctx, surface, SwapchainDesc::new(64, 48)).unwrap();
        assert_eq!(swapchain.present_mode(), PresentMode::Fifo);
        assert!(swapchain.image_count() >= 2);
        let mut runner = GraphRunner::new(&ctx).unwrap();

        // A graph that does not render into the frame is refused, and the
        // frame can still be presented.
        let frame = runner.acquire(&mut swapchain).unwrap().expect("a frame");
        let e = runner
            .present(RenderGraph::new(), &frame, &mut swapchain)
            .unwrap_err();
        assert_eq!(
            e.graph_error(),
            Some(&lanterna::GraphError::FrameNotImported),
            "{e}"
        );
        // So is acquiring again before presenting.
        let e = runner.acquire(&mut swapchain).unwrap_err();
        assert!(e.to_string().contains("was not presented"), "{e}");
        runner
            .present(clear(&frame), &frame, &mut swapchain)
            .unwrap();
        // A frame is presented once.
        let e = runner
            .present(clear(&frame), &frame, &mut swapchain)
            .unwrap_err();
        assert!(e.to_string().contains("presented already"), "{e}");

        // Vsync off: recreated at the next acquire, frames go on.
        swapchain.set_vsync(false);
        for _ in 0..6 {
            let frame = runner.acquire(&mut swapchain).unwrap().unwrap();
            runner
                .present(clear(&frame), &frame, &mut swapchain)
                .unwrap();
        }
        assert_ne!(swapchain.present_mode(), PresentMode::Fifo);
        assert_eq!(swapchain.recreations(), 1);
        // A resize recreates it at the next acquire.
        let old = runner.acquire(&mut swapchain).unwrap().unwrap();
        runner.present(clear(&old), &old, &mut swapchain).unwrap();
        swapchain.resize(40, 30);
        let frame = runner.acquire(&mut swapchain).unwrap().unwrap();
        assert_eq!(swapchain.recreations(), 2);
        runner
            .present(clear(&frame), &frame, &mut swapchain)
            .unwrap();
        runner.wait_idle().unwrap();
    }
    assert_eq!(ctx.live_allocations(), 0);
    drop(ctx);
    log.check_clean().unwrap_or_else(|e| panic!("{e}"));
    drop(window);
    drop(x);
}
