//! GPU frustum culling as a graph pass (issue 30): a compute pass tests
//! each object's bounding sphere against the six planes of the view and
//! writes the indexed draw commands of the survivors, compacted, with
//! their count. A graphics pass then draws them with one
//! `vkCmdDrawIndexedIndirectCount` ([`Culled::draw`]); the graph places
//! the barrier between the two (`DRAW_INDIRECT`, `INDIRECT_COMMAND_READ`).
//!
//! Each object is a [`CullObject`]: its sphere, its mesh slice (index
//! count, first index, vertex offset: a [`lanterna::MeshSlice`] gives them)
//! and the row of per-object data its draw reads. The command's
//! `firstInstance` is that row, so the vertex shader finds the object's
//! data at `gl_InstanceIndex`.
//!
//! ```
//! use lanterna::glam::Mat4;
//! use lanterna::graph::RenderGraph;
//! use lanterna_passes::culling::{CullObject, FrustumCulling};
//! # fn main() -> lanterna::Result<()> {
//! # let ctx = lanterna::Context::new()?;
//! let culling = FrustumCulling::new(&ctx)?;
//! let objects = [
//!     CullObject::new([0.0, 0.0, 0.5], 0.1, (36, 0, 0), 0), // in view
//!     CullObject::new([5.0, 0.0, 0.5], 0.1, (36, 0, 0), 1), // far outside
//! ];
//! let mut g = RenderGraph::new();
//! let rows = g.upload("objects", bytemuck::cast_slice(&objects[..]));
//! let culled = culling.add(&mut g, rows, objects.len() as u32, Mat4::IDENTITY);
//! // A pass that reads `culled.commands` and `culled.count` as indirect
//! // data draws the survivors: see `Culled::draw`.
//! # let _ = culled;
//! # Ok(())
//! # }
//! ```

use bytemuck::{Pod, Zeroable};
use lanterna::glam::{Mat4, Vec4};
use lanterna::graph::{BufferHandle, Dispatch, PassBuilder, PassContext, RenderGraph};
use lanterna::{ComputePipeline, Context, Result, ShaderModule};

/// Bytes of one `VkDrawIndexedIndirectCommand`, the stride of
/// [`Culled::commands`].
pub const COMMAND_BYTES: u32 = 20;

/// One object the culling pass tests: 32 bytes, as
/// `frustum_cull.comp.wgsl` reads them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct CullObject {
    /// The bounding sphere: world-space centre (xyz) and radius (w).
    pub sphere: [f32; 4],
    /// The mesh slice's index count.
    pub index_count: u32,
    /// Its first index in the shared index buffer.
    pub first_index: u32,
    /// Added to each index (the slice's first vertex).
    pub vertex_offset: i32,
    /// The row of per-object data the draw reads (`firstInstance`).
    pub row: u32,
}

impl CullObject {
    /// An object of centre `centre` and radius `radius`, drawing the
    /// slice `(index_count, first_index, vertex_offset)` with row `row`.
    pub fn new(centre: [f32; 3], radius: f32, slice: (u32, u32, i32), row: u32) -> Self {
        CullObject {
            sphere: [centre[0], centre[1], centre[2], radius],
            index_count: slice.0,
            first_index: slice.1,
            vertex_offset: slice.2,
            row,
        }
    }
}

/// Bytes of the culling pass's push constants the shader reads: six planes
/// and the count (the struct's tail padding is not pushed).
pub const PUSH_BYTES: usize = 100;

/// The push constants of the culling pass: six planes and the count.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct CullPush {
    planes: [[f32; 4]; 6],
    count: u32,
    _pad: [u32; 3],
}

/// The six inward-facing planes of the view volume of `view_proj`
/// (Vulkan clip space: −w ≤ x, y ≤ w, 0 ≤ z ≤ w), each normalized so that
/// `dot(plane.xyz, p) + plane.w` is the signed distance of world point `p`
/// (positive inside). Left, right, bottom, top, near, far.
pub fn frustum_planes(view_proj: Mat4) -> [Vec4; 6] {
    let (r0, r1, r2, r3) = (
        view_proj.row(0),
        view_proj.row(1),
        view_proj.row(2),
        view_proj.row(3),
    );
    [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2].map(|p| {
        let len = p.truncate().length();
        if len > 0.0 && len.is_finite() {
            p / len
        } else {
            p
        }
    })
}

/// [`frustum_planes`] of a column-major matrix, as plain arrays (for
/// code without glam, such as the raw-ash twin).
pub fn frustum_planes_of(view_proj: &[f32; 16]) -> [[f32; 4]; 6] {
    frustum_planes(Mat4::from_cols_array(view_proj)).map(|p| p.to_array())
}

/// Whether the sphere of `object` is at least partly inside `planes`: what
/// the culling pass computes, on the CPU (the tests' reference).
pub fn sphere_visible(planes: &[Vec4; 6], object: &CullObject) -> bool {
    let [x, y, z, r] = object.sphere;
    let c = Vec4::new(x, y, z, 1.0);
    planes.iter().all(|p| p.dot(c) >= -r)
}

/// The culling pass's output: the surviving commands, compacted, and their
/// count, for an indirect-count draw of at most `max` commands.
#[derive(Debug, Clone, Copy)]
pub struct Culled {
    /// `max` slots of [`COMMAND_BYTES`]: the first `count` hold commands.
    pub commands: BufferHandle,
    /// One `u32`: how many objects survived.
    pub count: BufferHandle,
    /// How many objects were tested.
    pub max: u32,
}

impl Culled {
    /// Declares that `pass` reads the commands and the count as indirect
    /// data (so the graph orders it after the culling pass).
    pub fn read_by<'g, 'a>(&self, pass: PassBuilder<'g, 'a>) -> PassBuilder<'g, 'a> {
        pass.indirect_read(self.commands).indirect_read(self.count)
    }

    /// Records the indexed indirect-count draw of the survivors, inside a
    /// pass that declared them ([`Culled::read_by`]), with the pipeline,
    /// sets and the shared vertex and index buffers bound.
    pub fn draw(&self, cx: &mut PassContext<'_, '_, '_>) -> Result<()> {
        let (commands, count) = (cx.buffer(self.commands)?, cx.buffer(self.count)?);
        cx.rendering()?.draw_indexed_indirect_count(
            (commands, 0),
            (count, 0),
            self.max,
            COMMAND_BYTES,
        )
    }
}

/// The culling pass's pipeline, made once.
#[derive(Debug)]
pub struct FrustumCulling {
    pipeline: ComputePipeline,
    _shader: ShaderModule,
}

impl FrustumCulling {
    /// Builds the culling pipeline (`frustum_cull.comp.wgsl`).
    pub fn new(ctx: &Context) -> Result<Self> {
        let shader = ShaderModule::new(
            ctx,
            "frustum_cull.comp.wgsl",
            lanterna_shaders::FRUSTUM_CULL_COMP_WGSL,
        )?;
        let pipeline = ComputePipeline::new(ctx, "frustum cull", &shader)?;
        Ok(FrustumCulling {
            pipeline,
            _shader: shader,
        })
    }

    /// Adds the culling pass to `g`: it tests the first `count`
    /// [`CullObject`]s of `objects` against the view of `view_proj` and
    /// writes the survivors' commands (into a transient buffer) and their
    /// count (into an upload that starts at zero).
    pub fn add<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        objects: BufferHandle,
        count: u32,
        view_proj: Mat4,
    ) -> Culled {
        let max = count.max(1);
        let commands = g.buffer("culled commands", u64::from(max) * u64::from(COMMAND_BYTES));
        let drawn = g.upload("culled count", vec![0u8; 4]);
        let push = CullPush {
            planes: frustum_planes(view_proj).map(|p| p.to_array()),
            count,
            _pad: [0; 3],
        };
        g.add_compute_pass("frustum cull").dispatch(
            Dispatch::new(&self.pipeline)
                .buffer("objects", objects)
                .storage_buffer("commands", commands)
                .storage_buffer_read_write("drawn", drawn)
                .push_constants(&bytemuck::bytes_of(&push)[..PUSH_BYTES])
                .groups_for(max, 1),
        );
        Culled {
            commands,
            count: drawn,
            max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_planes_of_the_identity_bound_the_clip_box() {
        let planes = frustum_planes(Mat4::IDENTITY);
        let at = |c: [f32; 3], r: f32| CullObject::new(c, r, (0, 0, 0), 0);
        assert!(sphere_visible(&planes, &at([0.0, 0.0, 0.5], 0.1)));
        assert!(
            sphere_visible(&planes, &at([1.05, 0.0, 0.5], 0.1)),
            "touching"
        );
        assert!(!sphere_visible(&planes, &at([1.2, 0.0, 0.5], 0.1)));
        assert!(!sphere_visible(&planes, &at([0.0, -1.2, 0.5], 0.1)));
        assert!(
            !sphere_visible(&planes, &at([0.0, 0.0, -0.2], 0.1)),
            "behind the near plane"
        );
        assert!(
            !sphere_visible(&planes, &at([0.0, 0.0, 1.2], 0.1)),
            "past the far plane"
        );
        assert_eq!(std::mem::size_of::<CullObject>(), 32);
        assert_eq!(std::mem::size_of::<CullPush>(), 112);
    }
}
