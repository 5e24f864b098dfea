//! The runner's plans: compiled by shape (and order and queue settings),
//! cached, verified under strict mode, with the pipelines a plan's draws
//! need created ahead; the queues plans are compiled for and the lanes'
//! timeline semaphores.

use std::sync::Arc;

use ash::vk;

use crate::error::{Result, VkContext};
use crate::graph::compile::compiler::compile_with;
use crate::graph::compile::plan::{shape_hash, Plan};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{GraphDesc, ResourceId, ResourceKind};
use crate::graph::run::execute::GraphRunner;
use crate::graph::run::history;
use crate::graph::run::record::prepare_pipelines;
use crate::graph::run::transients::requirements;

/// A function every newly compiled plan is shown to, with its graph.
#[cfg(feature = "testing")]
pub(crate) type PlanObserver = fn(&GraphDesc, &Plan);

/// The observer set by [`set_plan_observer`], if any.
#[cfg(feature = "testing")]
static PLAN_OBSERVER: std::sync::RwLock<Option<PlanObserver>> = std::sync::RwLock::new(None);

/// Shows every plan any runner of this process compiles from now on to
/// `observer` (`None`: to nobody). The `testing` module's plan capture
/// sets it; the graph knows nothing of what the observer does.
#[cfg(feature = "testing")]
pub(crate) fn set_plan_observer(observer: Option<PlanObserver>) {
    *PLAN_OBSERVER.write().unwrap_or_else(|p| p.into_inner()) = observer;
}

#[cfg(feature = "testing")]
fn observe_plan(desc: &GraphDesc, plan: &Plan) {
    let observer = *PLAN_OBSERVER.read().unwrap_or_else(|p| p.into_inner());
    if let Some(observe) = observer {
        observe(desc, plan);
    }
}

impl GraphRunner {
    /// Compiles `graph` (or reuses the plan of a graph of the same shape)
    /// and returns the plan without running it.
    pub fn plan<'a>(&mut self, graph: &mut RenderGraph<'a>) -> Result<Arc<Plan>> {
        graph.finish_declaration()?;
        self.plan_for(&graph.desc)
    }

    pub(in crate::graph) fn plan_for(&mut self, desc: &GraphDesc) -> Result<Arc<Plan>> {
        self.plan_of_shape(desc, self.shape_of(desc))
    }

    /// The key of a graph's plan and transients: its shape, and the order
    /// setting it was compiled under.
    pub(in crate::graph) fn shape_of(&self, desc: &GraphDesc) -> u64 {
        let shape = match self.order {
            crate::graph::compile::order::Order::Declaration => shape_hash(desc),
            crate::graph::compile::order::Order::MemorySaving => {
                shape_hash(desc).rotate_left(1) ^ 0x9e37_79b9
            }
        };
        if self.async_lane {
            shape.rotate_left(7) ^ 0x85eb_ca6b
        } else {
            shape
        }
    }

    /// The queues plans are compiled for: the async lane on the context's
    /// dedicated compute family, or as a second submission to the main
    /// queue where it has none.
    pub(in crate::graph) fn queues(&self) -> crate::graph::compile::queues::Queues {
        let main_family = self.shared.queue_family;
        crate::graph::compile::queues::Queues {
            main_family,
            async_family: self.async_lane.then(|| {
                self.shared
                    .async_queue
                    .as_ref()
                    .map_or(main_family, |q| q.family)
            }),
        }
    }

    /// The lanes' timeline semaphores, made on first use.
    pub(in crate::graph) fn timelines(
        &mut self,
        device: &ash::Device,
    ) -> Result<[vk::Semaphore; 2]> {
        if let Some(t) = self.timelines {
            return Ok(t);
        }
        let mut made = [vk::Semaphore::null(); 2];
        for m in &mut made {
            let mut kind = vk::SemaphoreTypeCreateInfo::default()
                .semaphore_type(vk::SemaphoreType::TIMELINE)
                .initial_value(0);
            let info = vk::SemaphoreCreateInfo::default().push_next(&mut kind);
            // SAFETY: a valid create info; timelineSemaphore is enabled on
            // every context.
            match unsafe { device.create_semaphore(&info, None) } {
                Ok(s) => *m = s,
                Err(e) => {
                    for s in made.iter().filter(|s| **s != vk::Semaphore::null()) {
                        // SAFETY: made just now, never used.
                        unsafe { device.destroy_semaphore(*s, None) };
                    }
                    return Err(e).vk("vkCreateSemaphore");
                }
            }
        }
        self.timelines = Some(made);
        Ok(made)
    }

    pub(in crate::graph) fn plan_of_shape(
        &mut self,
        desc: &GraphDesc,
        shape: u64,
    ) -> Result<Arc<Plan>> {
        if let Some(p) = self.plans.get(&shape) {
            self.plan_hits += 1;
            return Ok(p.clone());
        }
        self.plan_misses += 1;
        crate::graph::run::transients::check_samples(&self.shared.info.limits, desc)?;
        let device = self.shared.device();
        let need = |r: ResourceId| requirements(device, desc, r);
        let options = crate::graph::compile::compiler::CompileOptions {
            order: self.order,
            queues: self.queues(),
        };
        let plan = Arc::new(compile_with(desc, &need, options)?);
        #[cfg(feature = "testing")]
        observe_plan(desc, &plan);
        if self.shared.strict && !cfg!(debug_assertions) {
            // Debug builds verified it in compile_with already.
            plan.verify(desc)?;
        }
        self.plans.insert(shape, plan.clone());
        Ok(plan)
    }

    /// Compiles `graph`'s plan (or finds it) and creates, in one
    /// `vkCreateGraphicsPipelines` call, every pipeline its declared draws
    /// need that the cache does not hold: what the first frame would
    /// otherwise do while recording. Returns how many were created; the
    /// graph can then be run.
    pub fn prepare<'a>(&mut self, graph: &mut RenderGraph<'a>) -> Result<usize> {
        graph.finish_declaration()?;
        let plan = self.plan_for(&graph.desc)?;
        let desc = &graph.desc;
        let passes: Vec<_> = plan.order.iter().map(|&p| &desc.passes[p]).collect();
        let pass_draws: Vec<&[crate::graph::declare::draw::Draw<'_>]> = plan
            .order
            .iter()
            .map(|&p| graph.draws[p].as_slice())
            .collect();
        let format_of = |r: ResourceId| match desc.resources[r].kind {
            ResourceKind::Image(info) => Some((info.format, info.samples)),
            ResourceKind::Buffer(_) => None,
        };
        prepare_pipelines(&self.pipelines, &passes, &pass_draws, &format_of)
    }
}

impl GraphRunner {
    /// The frame's plan: `graph` declared to the end, its plan found by
    /// shape or compiled, then `edit`ed (tests); with the shape and whether
    /// this runner runs a frame of it for the first time (a warm-up).
    pub(in crate::graph) fn frame_plan(
        &mut self,
        graph: &mut RenderGraph<'_>,
        edit: impl FnOnce(&mut Plan),
    ) -> Result<(Arc<Plan>, u64, bool)> {
        graph.finish_declaration()?;
        let shape = self.shape_of(&graph.desc);
        let mut plan = self.plan_of_shape(&graph.desc, shape)?;
        // The first frame of a shape is a warm-up (pass times marked so).
        // Bounded: a program of ever new shapes forgets them.
        if self.warm.len() >= 4096 {
            self.warm.clear();
        }
        let new_plan = self.warm.insert(shape);
        let mut edited = (*plan).clone();
        edit(&mut edited);
        if edited != *plan {
            plan = Arc::new(edited);
        }
        Ok((plan, shape, new_plan))
    }

    /// The history images `desc` names (made again when their
    /// descriptions changed, after the frames that use the old ones), and
    /// the lanes' timeline semaphores when the plan has several
    /// submissions.
    pub(in crate::graph) fn prepare_histories_and_lanes(
        &mut self,
        device: &ash::Device,
        desc: &GraphDesc,
        plan: &Plan,
    ) -> Result<()> {
        if history::stale(&self.histories, desc) {
            // Frames in flight may still use the images being replaced.
            self.wait_idle()?;
        }
        history::ensure(&self.ctx, &mut self.histories, desc)?;
        if plan.submissions.len() > 1 {
            self.timelines(device)?;
        }
        Ok(())
    }
}
