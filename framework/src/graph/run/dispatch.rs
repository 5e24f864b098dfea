//! Recording a declared dispatch: its sets written (or found in the
//! runner's cache) from its bindings, then bind, push and dispatch (or
//! trace rays).

use crate::commands::Recorder;
use crate::context::Context;
use crate::error::Result;
use crate::graph::declare::bound::Named;
use crate::graph::declare::dispatch::{Dispatch, Dispatched};
use crate::graph::declare::pass_context::Physical;
use crate::graph::run::bind::cached_sets;
use crate::graph::run::descriptor_cache::DescriptorCache;

impl Dispatch<'_> {
    /// Push constants given are all of the block
    /// ([`ResourceLayout::whole_push`](crate::pipeline::ResourceLayout)).
    fn check_push(&self, pass: &str) -> Result<()> {
        if self.push.is_empty() {
            return Ok(());
        }
        let layout = self.pipeline.layout();
        layout
            .resources()
            .whole_push(
                self.push.len(),
                || format!("the dispatch in pass '{pass}'"),
                layout.pipeline_name(),
            )
            .map(|_| ())
    }

    /// Binds the pipeline, writes and binds the sets, pushes, dispatches.
    pub(crate) fn record(
        &self,
        ctx: &Context,
        rec: &mut Recorder<'_>,
        pass: &str,
        physical: &[Physical<'_>],
        graph: u64,
        (descriptors, frame): (&mut DescriptorCache, u64),
    ) -> Result<()> {
        self.check_push(pass)?;
        let bindings: Vec<Named<'_>> = self
            .bindings
            .iter()
            .map(|b| (b.name.as_str().into(), b.bound))
            .collect();
        let sets = cached_sets(
            ctx,
            descriptors,
            frame,
            self.pipeline.layout(),
            pass,
            &bindings,
            physical,
            graph,
        )?;
        let [x, y, z] = self.group_counts();
        match self.pipeline {
            Dispatched::Compute(p) => {
                let mut c = rec.compute(p);
                for set in &sets {
                    c.bind_descriptor_set(set)?;
                }
                if !self.push.is_empty() {
                    c.push_constants(0, &self.push)?;
                }
                c.dispatch(x, y, z);
            }
            Dispatched::Rays(p) => {
                let mut t = rec.ray_tracing(p);
                for set in &sets {
                    t.bind_descriptor_set(set)?;
                }
                if !self.push.is_empty() {
                    t.push_constants(0, &self.push)?;
                }
                t.trace_rays(x, y, z)?;
            }
        }
        Ok(())
    }
}
