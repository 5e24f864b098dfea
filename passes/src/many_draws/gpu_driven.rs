//! The many-draws scene's GPU-driven feeds (issue 30): every object's data
//! a row of a storage buffer, the cube a slice of a mesh pool, drawn by
//! indirect commands: all of them ([`Feed::Indirect`]), those a frustum
//! culling pass keeps ([`Feed::IndirectFrustum`], [`Feed::Retained`] from a
//! set that stays on the device), or two-phase occlusion culling's
//! ([`Feed::IndirectOccluded`]).

use lanterna::graph::{
    Access, BufferHandle, DepthLoad, ImageHandle, ImageInfo, LoadOp, Output, PassBuilder,
    RenderGraph, ShaderUse,
};
use lanterna::{Result, COLOR_FORMAT, DEPTH_FORMAT};

use super::{bounds_in, object_in, total, Feed, ManyDraws, Object, SIZE};
use crate::culling::{CullObject, Culled};
use crate::draw_set::DrawSet;
use crate::occlusion::OcclusionState;

/// The clear colour of every feed.
const CLEAR: [f32; 4] = [0.05, 0.05, 0.08, 1.0];

/// How a draw pass reads its commands.
#[derive(Clone, Copy)]
enum Commands {
    /// `count` commands written on the CPU.
    All(BufferHandle, u32),
    /// What a culling pass kept.
    Culled(Culled),
}

impl ManyDraws {
    /// The rows of the scene's objects in frame `frame` (and the wall's),
    /// written straight into the frame's upload.
    fn rows(&self, g: &mut RenderGraph<'_>, n: usize, frame: u64) -> BufferHandle {
        let (view, size) = (self.view, std::mem::size_of::<Object>());
        let len = (total(view, n) * size) as u64;
        g.upload_with("rows", len, move |bytes| {
            for (i, row) in bytes.chunks_exact_mut(size).enumerate() {
                row.copy_from_slice(bytemuck::bytes_of(&object_in(view, i, n, frame)));
            }
        })
    }

    /// The culling rows of the scene's objects, uploaded.
    fn cull_objects(&self, g: &mut RenderGraph<'_>, n: usize) -> BufferHandle {
        let slice = (
            self.cube.index_count,
            self.cube.first_index,
            self.cube.vertex_offset,
        );
        let (view, size) = (self.view, std::mem::size_of::<CullObject>());
        let len = (total(view, n) * size) as u64;
        g.upload_with("cull objects", len, move |bytes| {
            for (i, row) in bytes.chunks_exact_mut(size).enumerate() {
                let (centre, radius) = bounds_in(view, i, n);
                let o = CullObject::new(centre, radius, slice, i as u32);
                row.copy_from_slice(bytemuck::bytes_of(&o));
            }
        })
    }

    /// What the draw passes borrow.
    fn parts(&self) -> Parts<'_> {
        Parts {
            pipeline: &self.rows_pipeline,
            camera: &self.camera,
            pool: &self.pool,
            ctx: &self.ctx,
        }
    }

    /// [`Feed::Indirect`] and [`Feed::IndirectFrustum`]: the rows (and the
    /// culling rows) uploaded, then one indirect draw of all N commands
    /// (written here), or of those the culling pass keeps.
    pub(super) fn indirect_pass<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        (color, depth): (ImageHandle, ImageHandle),
        n: usize,
        frame: u64,
        feed: Feed,
    ) {
        let count = total(self.view, n) as u32;
        let rows = self.rows(g, n, frame);
        let target = ("cubes", color, depth, true);
        if feed == Feed::IndirectFrustum {
            let objects = self.cull_objects(g, n);
            let culled = self.culling.add(g, objects, count, self.view.view_proj());
            draw_pass(self.parts(), g, target, rows, Commands::Culled(culled));
            return;
        }
        let cube = self.cube;
        let commands = g.upload_with("commands", u64::from(count) * 20, move |bytes| {
            for (i, out) in bytes.chunks_exact_mut(20).enumerate() {
                let c = cube.command(1, i as u32);
                let words = [
                    c.index_count,
                    c.instance_count,
                    c.first_index,
                    c.vertex_offset as u32,
                    c.first_instance,
                ];
                out.copy_from_slice(bytemuck::cast_slice(&words));
            }
        });
        draw_pass(
            self.parts(),
            g,
            target,
            rows,
            Commands::All(commands, count),
        );
    }

    /// [`ManyDraws::frame`] for any feed: [`Feed::Retained`] and
    /// [`Feed::IndirectOccluded`] need the scene mutable (the retained set
    /// is made, posed as frame 0, on the first frame of `n` objects and
    /// uploaded then only; occlusion culling keeps what was visible).
    pub fn frame_mut(
        &mut self,
        n: usize,
        passes: usize,
        frame: u64,
        feed: Feed,
        readback: bool,
    ) -> Result<(RenderGraph<'_>, ImageHandle)> {
        match feed {
            Feed::Retained => self.retained_frame(n, readback),
            Feed::IndirectOccluded => self.occluded_frame(n, frame, readback),
            _ => Ok(self.frame(n, passes, frame, feed, readback)),
        }
    }

    fn targets(g: &mut RenderGraph<'_>) -> (ImageHandle, ImageHandle) {
        let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, SIZE, SIZE));
        let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, SIZE, SIZE));
        (color, depth)
    }

    fn retained_frame(
        &mut self,
        n: usize,
        readback: bool,
    ) -> Result<(RenderGraph<'_>, ImageHandle)> {
        let count = total(self.view, n) as u32;
        if self.retained.as_ref().map(DrawSet::len) != Some(count) {
            let mut set = DrawSet::new(
                &self.ctx,
                "objects",
                std::mem::size_of::<Object>(),
                count.max(1),
            )?;
            let slice = (
                self.cube.index_count,
                self.cube.first_index,
                self.cube.vertex_offset,
            );
            for i in 0..count as usize {
                let (centre, radius) = bounds_in(self.view, i, n);
                let row = object_in(self.view, i, n, 0);
                set.push(
                    bytemuck::bytes_of(&row),
                    CullObject::new(centre, radius, slice, 0),
                )?;
            }
            self.retained = Some(set);
        }
        let mut g = RenderGraph::new();
        let (color, depth) = Self::targets(&mut g);
        let view_proj = self.view.view_proj();
        let set = self.retained.as_mut().expect("made above").prepare(&mut g);
        let culled = self.culling.add(&mut g, set.objects, set.len, view_proj);
        let parts = Parts {
            pipeline: &self.rows_pipeline,
            camera: &self.camera,
            pool: &self.pool,
            ctx: &self.ctx,
        };
        let target = ("cubes", color, depth, true);
        draw_pass(parts, &mut g, target, set.rows, Commands::Culled(culled));
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        Ok((g, color))
    }

    fn occluded_frame(
        &mut self,
        n: usize,
        frame: u64,
        readback: bool,
    ) -> Result<(RenderGraph<'_>, ImageHandle)> {
        let count = total(self.view, n) as u32;
        if self.occlusion_state.as_ref().map(OcclusionState::capacity) != Some(count.max(1)) {
            self.occlusion_state = Some(OcclusionState::new(&self.ctx, count)?);
        }
        let this: &ManyDraws = self;
        let mut g = RenderGraph::new();
        let (color, depth) = Self::targets(&mut g);
        let rows = this.rows(&mut g, n, frame);
        let objects = this.cull_objects(&mut g, n);
        let state = this.occlusion_state.as_ref().expect("made above");
        let early = this.occlusion.early(
            &mut g,
            state,
            (objects, count),
            this.view.view_proj(),
            (SIZE, SIZE),
        );
        draw_pass(
            this.parts(),
            &mut g,
            ("cubes early", color, depth, true),
            rows,
            Commands::Culled(early.culled),
        );
        let late = this.occlusion.late(&mut g, &early, depth);
        draw_pass(
            this.parts(),
            &mut g,
            ("cubes late", color, depth, false),
            rows,
            Commands::Culled(late),
        );
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        Ok((g, color))
    }

    /// What the occluded feed's last frame saw, once a frame of it ran.
    pub fn occlusion_state(&self) -> Option<&OcclusionState> {
        self.occlusion_state.as_ref()
    }

    /// The retained feed's set, once a frame of it was made.
    pub fn retained_set(&self) -> Option<&DrawSet> {
        self.retained.as_ref()
    }

    /// The retained feed's set, to move or hide its objects.
    pub fn retained_set_mut(&mut self) -> Option<&mut DrawSet> {
        self.retained.as_mut()
    }
}

/// What a draw pass borrows (apart from the retained set, which the
/// retained feed borrows mutably beside it).
struct Parts<'a> {
    pipeline: &'a lanterna::GraphicsPipeline,
    camera: &'a lanterna::Buffer,
    pool: &'a lanterna::MeshPool,
    ctx: &'a lanterna::Context,
}

/// A pass drawing `commands` with the rows pipeline into colour and
/// depth (cleared, or loaded after an earlier pass).
fn draw_pass<'a>(
    parts: Parts<'a>,
    g: &mut RenderGraph<'a>,
    (name, color, depth, clear): (&str, ImageHandle, ImageHandle, bool),
    rows: BufferHandle,
    commands: Commands,
) {
    let (load, depth_load) = if clear {
        (LoadOp::Clear(CLEAR), DepthLoad::Clear(1.0))
    } else {
        (LoadOp::Load, DepthLoad::Load)
    };
    let pass: PassBuilder<'_, 'a> = g
        .add_pass(name)
        .write_color(color, load)
        .depth(depth, depth_load)
        .access(rows, Access::StorageRead(ShaderUse::Vertex), None);
    let pass = match commands {
        Commands::All(b, _) => pass.indirect_read(b),
        Commands::Culled(c) => c.read_by(pass),
    };
    let Parts {
        pipeline,
        camera,
        pool,
        ctx,
    } = parts;
    pass.record(move |cx| {
        let set = pipeline
            .descriptor_set(ctx, 0)
            .buffer("camera", camera)?
            .buffer("Rows", cx.buffer(rows)?)?
            .build()?;
        let set = cx.retain(set);
        let all = match commands {
            Commands::All(b, count) => Some((cx.buffer(b)?, count)),
            Commands::Culled(_) => None,
        };
        let r = cx.rendering()?;
        r.bind_pipeline(pipeline)?;
        r.bind_descriptor_set(&set)?;
        r.bind_mesh(pool.mesh())?;
        match (all, commands) {
            (Some((b, count)), _) => r.draw_indexed_indirect(b, 0, count, 20),
            (None, Commands::Culled(c)) => c.draw(cx),
            (None, Commands::All(..)) => unreachable!("fetched above"),
        }
    });
}
