//! Declared draws allocate nothing per draw in a steady state: a counting
//! global allocator (this binary's own) counts the allocations of a frame
//! of 1,000 and of 10,000 declared draws, each naming a buffer and pushing
//! 80 bytes, after the runner has warmed up on them. A frame may allocate a
//! few times (its graph, its passes), never once a draw.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use lanterna::graph::GraphRunner;
use lanterna::Validation;
use lanterna_passes::many_draws::{Feed, ManyDraws};
use lanterna_tests::try_with_context;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        System.dealloc(p, layout)
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.realloc(p, layout, size)
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations (and reallocations) of the last of `frames` frames of `n`
/// declared draws in one pass, declared and run.
fn allocations_of_a_frame(n: usize, feed: Feed) -> usize {
    try_with_context(Validation::Off, |ctx| {
        let scene = ManyDraws::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        runner.set_recording_threads(1);
        let mut last = 0;
        for f in 0..4 {
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            let (g, _) = scene.frame(n, 1, f, feed, false);
            runner.run(g)?;
            last = ALLOCATIONS.load(Ordering::Relaxed) - before;
        }
        runner.wait_idle()?;
        Ok(last)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn declared_draws_naming_a_buffer_allocate_nothing_per_draw() {
    let small = allocations_of_a_frame(1_000, Feed::Named);
    let large = allocations_of_a_frame(10_000, Feed::Named);
    eprintln!("allocations a frame: {small} at 1,000 draws, {large} at 10,000");
    // 9,000 more draws: the same allocations. The frame's lists (the
    // declared draws', the compiled commands', the push bytes') are kept
    // from one frame to the next, so none grows in a steady state (58 and
    // 58 when this was written; 67 and 71 before the declared draws' lists
    // were kept).
    assert!(
        large <= small + 2,
        "{large} allocations at 10,000 draws against {small} at 1,000: something allocates a draw, or a list grows each frame"
    );
    assert!(large < 200, "{large} allocations a frame");
}
