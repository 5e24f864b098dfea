//! The runner's history images: two images a pair, kept across frames by
//! name, created (and made as the declaration says) on first use or when
//! their description changes, swapped after every frame.

use std::collections::HashMap;

use ash::vk;

use crate::commands::Recorder;
use crate::context::Context;
use crate::error::Result;
use crate::graph::compile::barriers::WRITE_BITS;
use crate::graph::declare::desc::{GraphDesc, HistoryInit, ImageInfo, ResourceState};
use crate::graph::run::transients::image_usage;
use crate::memory::{aspect_of, Image, ImageDesc};

/// The images of one history pair.
pub(in crate::graph) struct HistoryImages {
    pub(in crate::graph) images: [Image; 2],
    info: ImageInfo,
    usage: vk::ImageUsageFlags,
    /// The state both images are in (the last plan's boundary state), or
    /// `None` when they are new (`UNDEFINED`, made as declared by the next
    /// frame's prologue).
    state: Option<ResourceState>,
    /// Whether `previous` holds defined contents this frame.
    pub(in crate::graph) valid: bool,
    /// Which of `images` is this frame's `current`.
    pub(in crate::graph) current: usize,
}

impl HistoryImages {
    /// This frame's image and last frame's.
    pub(in crate::graph) fn pair(&self) -> (&Image, &Image) {
        (&self.images[self.current], &self.images[1 - self.current])
    }
}

/// What `desc`'s histories need before their images can be used: whether
/// a pair must be (re)created, so the caller can wait for frames in flight
/// that may still use the old images.
pub(in crate::graph) fn stale(
    histories: &HashMap<String, HistoryImages>,
    desc: &GraphDesc,
) -> bool {
    desc.histories.iter().any(|h| match histories.get(&h.name) {
        Some(have) => !fits(have, desc, h.current, h.previous),
        None => false,
    })
}

fn needed_usage(desc: &GraphDesc, current: usize, previous: usize) -> vk::ImageUsageFlags {
    image_usage(desc, current) | image_usage(desc, previous) | vk::ImageUsageFlags::TRANSFER_DST
}

fn fits(have: &HistoryImages, desc: &GraphDesc, current: usize, previous: usize) -> bool {
    let crate::graph::declare::desc::ResourceKind::Image(info) = desc.resources[current].kind
    else {
        return false;
    };
    have.info == info && have.usage.contains(needed_usage(desc, current, previous))
}

/// Creates the images of every history of `desc` that has none that fit
/// (the caller waited for frames in flight if [`stale`] said so).
pub(in crate::graph) fn ensure(
    ctx: &Context,
    histories: &mut HashMap<String, HistoryImages>,
    desc: &GraphDesc,
) -> Result<()> {
    for h in &desc.histories {
        if histories
            .get(&h.name)
            .is_some_and(|have| fits(have, desc, h.current, h.previous))
        {
            continue;
        }
        let crate::graph::declare::desc::ResourceKind::Image(info) = desc.resources[h.current].kind
        else {
            continue;
        };
        let usage = needed_usage(desc, h.current, h.previous);
        let make = |which: &str| {
            Image::new(
                ctx,
                &ImageDesc {
                    name: &format!("{} ({which})", h.name),
                    format: info.format,
                    width: info.width,
                    height: info.height,
                    mip_levels: info.mip_levels,
                    array_layers: info.layers,
                    usage,
                    cube: false,
                    samples: vk::SampleCountFlags::TYPE_1,
                },
            )
        };
        let images = [make("a")?, make("b")?];
        histories.insert(
            h.name.clone(),
            HistoryImages {
                images,
                info,
                usage,
                state: None,
                valid: matches!(h.init, HistoryInit::Clear(_)),
                current: 0,
            },
        );
    }
    Ok(())
}

/// Records, before the frame's passes, what brings each history's images
/// into the plan's boundary state (`states`, per pair): for new images,
/// the declared initial contents; for images a plan of another shape left
/// in another state, the transition.
pub(in crate::graph) fn record_prologue(
    rec: &mut Recorder<'_>,
    histories: &HashMap<String, HistoryImages>,
    desc: &GraphDesc,
    states: &[ResourceState],
) {
    for (h, &state) in desc.histories.iter().zip(states) {
        // Made visible to every later access: the plan starts the images
        // as read in `state`, and its first write waits for those stages
        // only.
        let to = ResourceState {
            layout: state.layout,
            stage: vk::PipelineStageFlags2::ALL_COMMANDS,
            access: vk::AccessFlags2::MEMORY_READ | vk::AccessFlags2::MEMORY_WRITE,
        };
        let Some(have) = histories.get(&h.name) else {
            continue;
        };
        match have.state {
            Some(from) if from == state => {}
            Some(from) => {
                let from = ResourceState {
                    access: from.access & WRITE_BITS,
                    ..from
                };
                for image in &have.images {
                    rec.transition(image, from, to);
                }
            }
            None => {
                let undefined = ResourceState {
                    layout: vk::ImageLayout::UNDEFINED,
                    stage: vk::PipelineStageFlags2::NONE,
                    access: vk::AccessFlags2::NONE,
                };
                match h.init {
                    HistoryInit::Clear(value) => {
                        let cleared = ResourceState {
                            layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                            stage: vk::PipelineStageFlags2::CLEAR,
                            access: vk::AccessFlags2::TRANSFER_WRITE,
                        };
                        let depth = aspect_of(have.info.format).intersects(
                            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL,
                        );
                        for image in &have.images {
                            rec.transition(image, undefined, cleared);
                            if depth {
                                rec.clear_depth_image(image, value[0]);
                            } else {
                                rec.clear_color_image(image, value);
                            }
                            rec.transition(image, cleared, to);
                        }
                    }
                    HistoryInit::Invalid => {
                        for image in &have.images {
                            rec.transition(image, undefined, to);
                        }
                    }
                }
            }
        }
    }
}

/// After a frame was submitted: its histories' images are in the plan's
/// boundary state, hold that frame's writes, and swap roles.
pub(in crate::graph) fn advance(
    histories: &mut HashMap<String, HistoryImages>,
    desc: &GraphDesc,
    states: &[ResourceState],
) {
    for (h, &state) in desc.histories.iter().zip(states) {
        if let Some(have) = histories.get_mut(&h.name) {
            have.state = Some(state);
            have.valid = true;
            have.current = 1 - have.current;
        }
    }
}
