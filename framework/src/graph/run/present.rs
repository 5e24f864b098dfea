//! Frames that go to a window: acquiring a swapchain image for the next
//! frame slot, and presenting the frame that renders into it.

use crate::error::{Error, GraphError, Result, VkContext};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::pass_context::FrameOutput;
use crate::graph::run::execute::{GraphRunner, Imported};
use crate::graph::run::frame_slot::PresentSync;
use crate::present::{Swapchain, SwapchainFrame};
use std::sync::Arc;

use ash::vk;

impl GraphRunner {
    /// Acquires the next image of `swapchain` for the frame this runner
    /// runs next, after waiting for the frame that last used its slot. A
    /// swapchain that was resized, or that the driver reported out of date
    /// or suboptimal, is first recreated (after every frame in flight has
    /// finished). `None`: the window has no area (minimized); skip the frame.
    ///
    /// The frame must be handed to [`GraphRunner::present`] before the next
    /// acquire (an acquire before that is an error); a present that failed
    /// may be retried with the same frame.
    pub fn acquire(&mut self, swapchain: &mut Swapchain) -> Result<Option<SwapchainFrame>> {
        if self.outstanding {
            return Err(Error::Presentation {
                reason: "the frame acquired before was not presented: present it (again, \
                         after an error) before acquiring the next"
                    .to_string(),
            });
        }
        self.wait_next_slot()?;
        let device = self.shared.device().clone();
        let index = self.next_slot();
        if self.slots[index].acquired == vk::Semaphore::null() {
            // SAFETY: plain semaphore creation.
            self.slots[index].acquired =
                unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                    .vk("vkCreateSemaphore")?;
        }
        // Out of date twice in a row (a window being dragged) is possible;
        // a third time is reported.
        for _ in 0..3 {
            if swapchain.is_stale() {
                self.wait_idle()?;
                swapchain.rebuild()?;
            }
            if !swapchain.has_images() {
                return Ok(None);
            }
            if let Some(frame) = swapchain.acquire_raw(self.slots[index].acquired)? {
                self.outstanding = true;
                return Ok(Some(frame));
            }
        }
        Err(Error::Presentation {
            reason: "the swapchain stayed out of date after being recreated three times"
                .to_string(),
        })
    }

    /// Executes `graph`, which renders into `frame` (imported with
    /// [`RenderGraph::import_swapchain`]), and presents it. A present that
    /// finds the swapchain out of date or suboptimal marks it to be
    /// recreated at the next [`GraphRunner::acquire`].
    pub fn present<'a>(
        &mut self,
        graph: RenderGraph<'a>,
        frame: &SwapchainFrame,
        swapchain: &mut Swapchain,
    ) -> Result<FrameOutput> {
        if frame.presented.get() {
            return Err(Error::Presentation {
                reason: "this frame was presented already: acquire the next one".to_string(),
            });
        }
        if frame.swapchain != swapchain.raw() {
            return Err(Error::Presentation {
                reason: "the frame was acquired from another swapchain, or before it was \
                         recreated"
                    .to_string(),
            });
        }
        let imports_frame = graph.imported.iter().any(|i| match i {
            Some(Imported::Swapchain(image)) => Arc::ptr_eq(image, &frame.image),
            _ => false,
        });
        if !imports_frame {
            return Err(GraphError::FrameNotImported.into());
        }
        let sync = PresentSync {
            wait: frame.acquired,
            signal: frame.render_done,
        };
        let output = self.run_edited(graph, |_| {}, Some(sync))?;
        // Submitted: the acquire semaphore will be waited for, whatever the
        // present below says.
        frame.presented.set(true);
        self.outstanding = false;
        swapchain.present_raw(frame)?;
        Ok(output)
    }
}
