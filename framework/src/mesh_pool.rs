//! The mesh allocator (issue 30): meshes of one vertex type packed into one
//! shared vertex buffer and one shared index buffer, each a [`MeshSlice`]
//! (vertex offset, first index, index count). Draws of different meshes
//! then bind the same buffers once, so one indirect call can draw them
//! all; [`MeshSlice::command`] is a slice's indirect command.
//!
//! - A freed slice's ranges are reused only once the frames submitted
//!   before it was freed have finished (the context's frame serials).
//! - The buffers grow (doubling) when a mesh does not fit: the contents are
//!   copied on the device into the bigger buffers, so the slices already
//!   handed out stay valid; the old buffers live until the frames that
//!   used them have finished.
//!
//! ```
//! use lanterna::{Context, MeshPool, Topology};
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let mut pool = MeshPool::new::<[f32; 3]>(&ctx, "shapes", Topology::TRIANGLE_LIST)?;
//! let tri: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
//! let quad: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
//! let triangle = pool.add(&ctx, &tri, &[0, 1, 2])?;
//! let quad = pool.add(&ctx, &quad, &[0, 1, 2, 0, 2, 3])?;
//! assert_eq!((quad.first_index, quad.vertex_offset), (3, 3));
//! pool.remove(triangle)?;
//! assert_eq!(pool.live(), 1);
//! # Ok(())
//! # }
//! ```

use std::any::TypeId;
use std::ops::Range;

use ash::vk;

use crate::context::Context;
use crate::error::{Error, Result};
use crate::memory::{Buffer, BufferDesc, MemoryLocation};
use crate::mesh::{IndexBuffer, Mesh, Topology};
use crate::vertex::{vertex_bytes, Vertex, VertexBinding};

/// The most vertices, and the most indices, a pool holds (2³⁰: a slice's
/// vertex offset is an `i32`, and a buffer of them stays addressable).
pub const MAX_POOL_ELEMENTS: u64 = 1 << 30;

/// Vertices and indices a new pool has room for before it first grows.
const FIRST_CAPACITY: u32 = 1024;

/// One mesh in a [`MeshPool`]: where its indices and vertices lie in the
/// shared buffers. Plain data: copy it into draw commands and culling rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MeshSlice {
    /// How many indices it draws.
    pub index_count: u32,
    /// Its first index in the pool's index buffer.
    pub first_index: u32,
    /// Its first vertex in the pool's vertex buffer (added to each index).
    pub vertex_offset: i32,
    /// How many vertices it has.
    pub vertex_count: u32,
    pool: u64,
    id: u32,
    generation: u32,
}

impl MeshSlice {
    /// The slice's `VkDrawIndexedIndirectCommand`: `instance_count`
    /// instances from `first_instance` (the row a shader reads at
    /// `gl_InstanceIndex`).
    pub fn command(
        &self,
        instance_count: u32,
        first_instance: u32,
    ) -> vk::DrawIndexedIndirectCommand {
        vk::DrawIndexedIndirectCommand {
            index_count: self.index_count,
            instance_count,
            first_index: self.first_index,
            vertex_offset: self.vertex_offset,
            first_instance,
        }
    }
}

/// Free ranges of a buffer's elements, first fit, merged when freed.
#[derive(Debug, Default)]
struct Ranges {
    capacity: u32,
    /// Sorted by start, never touching each other.
    free: Vec<Range<u32>>,
}

impl Ranges {
    fn alloc(&mut self, n: u32) -> Option<u32> {
        let i = self.free.iter().position(|r| r.len() as u32 >= n)?;
        let start = self.free[i].start;
        self.free[i].start += n;
        if self.free[i].is_empty() {
            self.free.remove(i);
        }
        Some(start)
    }

    fn release(&mut self, r: Range<u32>) {
        if r.is_empty() {
            return;
        }
        let i = self.free.partition_point(|f| f.start < r.start);
        self.free.insert(i, r);
        // Merge with the next, then with the previous.
        if i + 1 < self.free.len() && self.free[i].end == self.free[i + 1].start {
            self.free[i].end = self.free.remove(i + 1).end;
        }
        if i > 0 && self.free[i - 1].end == self.free[i].start {
            self.free[i - 1].end = self.free.remove(i).end;
        }
    }

    fn grow_to(&mut self, capacity: u32) {
        let old = std::mem::replace(&mut self.capacity, capacity);
        self.release(old..capacity);
    }

    /// The end of the last range in use (what a copy into a bigger buffer
    /// must carry).
    fn used_end(&self) -> u32 {
        match self.free.last() {
            Some(r) if r.end == self.capacity => r.start,
            _ => self.capacity,
        }
    }
}

/// A live or retired slice's ranges.
type SliceRanges = (Range<u32>, Range<u32>);

/// Meshes of one vertex type and topology in shared vertex and index
/// buffers (device-local; written through staging copies). See the module
/// documentation.
#[derive(Debug)]
pub struct MeshPool {
    mesh: Mesh,
    vertex_type: TypeId,
    uid: u64,
    vertices: Ranges,
    indices: Ranges,
    /// Per slice id: its ranges while live, and its generation.
    slices: Vec<(Option<SliceRanges>, u32)>,
    free_ids: Vec<u32>,
    /// Freed ranges and the newest frame serial that may still read them.
    retired: Vec<(u64, SliceRanges)>,
    grown: u32,
}

fn pool_uid() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl MeshPool {
    /// An empty pool for meshes of vertex type `V` drawn as `topology`
    /// (room for 1024 vertices and indices; it grows as meshes are added).
    pub fn new<V: Vertex>(ctx: &Context, name: &str, topology: Topology) -> Result<Self> {
        let binding = VertexBinding::per_vertex::<V>(0);
        let vertices = pool_buffer(ctx, name, "vertices", binding.stride, FIRST_CAPACITY)?;
        let indices = pool_buffer(ctx, name, "indices", 4, FIRST_CAPACITY)?;
        let index_buffer = IndexBuffer {
            buffer: indices,
            index_type: vk::IndexType::UINT32,
            count: 0,
        };
        let mesh = Mesh::from_buffers(name, vertices, binding, 0, Some(index_buffer), topology);
        let mut pool = MeshPool {
            mesh,
            vertex_type: TypeId::of::<V>(),
            uid: pool_uid(),
            vertices: Ranges::default(),
            indices: Ranges::default(),
            slices: Vec::new(),
            free_ids: Vec::new(),
            retired: Vec::new(),
            grown: 0,
        };
        pool.vertices.grow_to(FIRST_CAPACITY);
        pool.indices.grow_to(FIRST_CAPACITY);
        Ok(pool)
    }

    /// The shared buffers as a [`Mesh`], to bind with
    /// [`Rendering::bind_mesh`](crate::Rendering::bind_mesh) before
    /// [`Rendering::draw_slice`](crate::Rendering::draw_slice) or an indexed
    /// indirect draw. Its own index count is 0: `draw_mesh` of it draws
    /// nothing.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// How many slices are live.
    pub fn live(&self) -> usize {
        self.slices.iter().filter(|s| s.0.is_some()).count()
    }

    /// How many times the buffers grew.
    pub fn times_grown(&self) -> u32 {
        self.grown
    }

    /// Room in the shared buffers: (vertices, indices).
    pub fn capacity(&self) -> (u32, u32) {
        (self.vertices.capacity, self.indices.capacity)
    }

    /// Adds a mesh: uploads `vertices` and `indices` (each index below
    /// `vertices.len()`) into free ranges, growing the buffers when none
    /// fits. Errors: another vertex type than the pool's, an empty mesh,
    /// an index out of range, or more than [`MAX_POOL_ELEMENTS`].
    pub fn add<V: Vertex>(
        &mut self,
        ctx: &Context,
        vertices: &[V],
        indices: &[u32],
    ) -> Result<MeshSlice> {
        let invalid = |why: String| Error::InvalidInput {
            what: format!("a mesh added to mesh pool '{}'", self.mesh.name()),
            why,
        };
        if TypeId::of::<V>() != self.vertex_type {
            return Err(invalid(format!(
                "its vertices are {}, the pool's are of another type: one pool a vertex type",
                std::any::type_name::<V>()
            )));
        }
        if vertices.is_empty() || indices.is_empty() {
            return Err(invalid("it has no vertices or no indices".into()));
        }
        if let Some((at, i)) = indices
            .iter()
            .enumerate()
            .find(|(_, &i)| i as usize >= vertices.len())
        {
            return Err(invalid(format!(
                "index {at} is {i}, past its {} vertices",
                vertices.len()
            )));
        }
        let (nv, ni) = (vertices.len() as u64, indices.len() as u64);
        if nv > MAX_POOL_ELEMENTS || ni > MAX_POOL_ELEMENTS {
            return Err(invalid(format!(
                "{nv} vertices and {ni} indices: a pool holds at most {MAX_POOL_ELEMENTS} of each"
            )));
        }
        self.reclaim(ctx);
        let (nv, ni) = (nv as u32, ni as u32);
        let v = self.place(ctx, true, nv)?;
        let i = match self.place(ctx, false, ni) {
            Ok(i) => i,
            Err(e) => {
                self.vertices.release(v..v + nv);
                return Err(e);
            }
        };
        let vbytes = vertex_bytes(vertices);
        let stride = u64::from(self.mesh.bindings[0].stride);
        let ibytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        self.upload(
            ctx,
            (&vbytes, u64::from(v) * stride),
            (&ibytes, u64::from(i) * 4),
        )?;
        let id = self.free_ids.pop().unwrap_or_else(|| {
            self.slices.push((None, 0));
            self.slices.len() as u32 - 1
        });
        let entry = &mut self.slices[id as usize];
        entry.0 = Some((v..v + nv, i..i + ni));
        Ok(MeshSlice {
            index_count: ni,
            first_index: i,
            vertex_offset: v as i32,
            vertex_count: nv,
            pool: self.uid,
            id,
            generation: entry.1,
        })
    }

    /// A bottom-level acceleration structure of `slice`'s triangles, read
    /// in place from the pool's buffers (the build copies them: the pool
    /// may grow or free the slice after), built now. The pool's vertex
    /// type must start with its position as three `f32`s, and the pool
    /// draw triangle lists. Errors: another pool's slice, another layout
    /// or topology, a device without acceleration structures.
    pub fn bottom_level(
        &self,
        ctx: &Context,
        name: &str,
        slice: &MeshSlice,
        opaque: bool,
    ) -> Result<std::sync::Arc<crate::memory::AccelerationStructure>> {
        let input = self.triangle_input(slice)?;
        crate::commands::acceleration_build::build_triangles(
            ctx,
            name,
            crate::commands::acceleration_build::Triangles {
                vertices: input.vertices.device_address() + input.vertex_offset,
                stride: input.stride,
                max_vertex: input.vertex_count.saturating_sub(1),
                indices: input.indices.device_address() + input.index_offset,
                count: input.triangle_count,
            },
            opaque,
        )
    }

    /// Where `slice`'s triangles are in the pool's buffers, for a build
    /// recorded in a graph pass
    /// ([`RenderGraph::import_triangles`](crate::graph::RenderGraph::import_triangles)).
    /// Errors as [`MeshPool::bottom_level`]'s.
    pub fn triangle_input(&self, slice: &MeshSlice) -> Result<crate::commands::TriangleInput<'_>> {
        let fail = |why: String| Error::InvalidInput {
            what: format!("a bottom level of mesh pool '{}'", self.mesh.name()),
            why,
        };
        if slice.pool != self.uid {
            return Err(fail("the slice is another pool's".into()));
        }
        if self.mesh.topology != Topology::TRIANGLE_LIST || !slice.index_count.is_multiple_of(3) {
            return Err(fail(format!(
                "it draws {:?} ({} indices): bottom levels are of triangle lists",
                self.mesh.topology.primitive, slice.index_count
            )));
        }
        let binding = &self.mesh.bindings[0];
        let position = binding.fields.first().filter(|f| {
            f.scalar.kind == crate::reflect::ScalarKind::Float
                && f.scalar.bits == 32
                && f.components == 3
                && f.columns == 1
        });
        let Some(position) = position else {
            return Err(fail(format!(
                "its vertex type {} does not start with a position of three f32s",
                binding.type_name
            )));
        };
        let Some(indices) = self.mesh.indices.as_ref() else {
            return Err(fail("it has no index buffer".into()));
        };
        let stride = u64::from(binding.stride);
        let first_vertex = u64::try_from(slice.vertex_offset).unwrap_or(0);
        Ok(crate::commands::TriangleInput {
            vertices: &self.mesh.buffers[0],
            vertex_offset: first_vertex * stride + u64::from(position.offset),
            stride: binding.stride,
            vertex_count: slice.vertex_count,
            indices: &indices.buffer,
            index_offset: u64::from(slice.first_index) * 4,
            triangle_count: slice.index_count / 3,
        })
    }

    /// Frees `slice`. Its ranges are reused once the frames submitted so
    /// far (which may draw it) have finished. A slice of another pool, or
    /// one already freed, is an error.
    pub fn remove(&mut self, slice: MeshSlice) -> Result<()> {
        let entry = self
            .slices
            .get_mut(slice.id as usize)
            .filter(|e| slice.pool == self.uid && e.1 == slice.generation && e.0.is_some());
        let Some(entry) = entry else {
            return Err(Error::InvalidInput {
                what: format!("a slice removed from mesh pool '{}'", self.mesh.name()),
                why: "it is not live in this pool (freed already, or another pool's)".into(),
            });
        };
        let ranges = entry.0.take().expect("checked live above");
        entry.1 = entry.1.wrapping_add(1);
        self.free_ids.push(slice.id);
        let serial = self.mesh.buffers[0].born_now();
        self.retired.push((serial, ranges));
        Ok(())
    }

    /// Returns to the free lists the retired ranges no frame can still read.
    fn reclaim(&mut self, ctx: &Context) {
        if self.retired.is_empty() {
            return;
        }
        let done = ctx.shared.completed();
        let (vertices, indices) = (&mut self.vertices, &mut self.indices);
        self.retired.retain(|(serial, (v, i))| {
            let free = *serial <= done;
            if free {
                vertices.release(v.clone());
                indices.release(i.clone());
            }
            !free
        });
    }

    /// A free range of `n` vertices (`vertex`) or indices, growing that
    /// buffer until one fits.
    fn place(&mut self, ctx: &Context, vertex: bool, n: u32) -> Result<u32> {
        loop {
            let ranges = if vertex {
                &mut self.vertices
            } else {
                &mut self.indices
            };
            if let Some(at) = ranges.alloc(n) {
                return Ok(at);
            }
            let capacity = u64::from(ranges.capacity) * 2;
            if capacity > MAX_POOL_ELEMENTS {
                return Err(Error::InvalidInput {
                    what: format!("mesh pool '{}'", self.mesh.name()),
                    why: format!(
                        "it would grow past {MAX_POOL_ELEMENTS} elements: use another pool"
                    ),
                });
            }
            self.grow(ctx, vertex, capacity as u32)?;
        }
    }

    /// Replaces the vertex (or index) buffer with one of `capacity`
    /// elements holding the old one's contents.
    fn grow(&mut self, ctx: &Context, vertex: bool, capacity: u32) -> Result<()> {
        let (stride, what) = if vertex {
            (self.mesh.bindings[0].stride, "vertices")
        } else {
            (4, "indices")
        };
        let bigger = pool_buffer(ctx, self.mesh.name(), what, stride, capacity)?;
        let ranges = if vertex {
            &mut self.vertices
        } else {
            &mut self.indices
        };
        let used = u64::from(ranges.used_end()) * u64::from(stride);
        let slot = if vertex {
            &mut self.mesh.buffers[0]
        } else {
            &mut self
                .mesh
                .indices
                .as_mut()
                .expect("a pool has indices")
                .buffer
        };
        if used > 0 {
            let old = &*slot;
            ctx.submit(|rec| {
                rec.copy_region(old, &bigger, (0, 0, used))?;
                rec.memory_barrier(
                    vk::PipelineStageFlags2::COPY,
                    vk::AccessFlags2::TRANSFER_WRITE,
                    vk::PipelineStageFlags2::ALL_COMMANDS,
                    vk::AccessFlags2::MEMORY_READ | vk::AccessFlags2::MEMORY_WRITE,
                );
                Ok(())
            })?;
        }
        // The old buffer's drop waits for the frames that may read it.
        *slot = bigger;
        ranges.grow_to(capacity);
        self.grown += 1;
        Ok(())
    }

    /// Copies the vertex and index bytes to their offsets through one
    /// staging buffer.
    fn upload(&self, ctx: &Context, vertices: (&[u8], u64), indices: (&[u8], u64)) -> Result<()> {
        let (vlen, ilen) = (vertices.0.len() as u64, indices.0.len() as u64);
        let mut staging = Buffer::new(
            ctx,
            &BufferDesc {
                name: "mesh pool staging",
                size: vlen + ilen,
                usage: vk::BufferUsageFlags::TRANSFER_SRC,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        staging.write(0, vertices.0)?;
        staging.write(vlen, indices.0)?;
        let index_buffer = &self
            .mesh
            .indices
            .as_ref()
            .expect("a pool has indices")
            .buffer;
        ctx.submit(|rec| {
            rec.copy_region(&staging, &self.mesh.buffers[0], (0, vertices.1, vlen))?;
            rec.copy_region(&staging, index_buffer, (vlen, indices.1, ilen))?;
            rec.memory_barrier(
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                vk::AccessFlags2::MEMORY_READ,
            );
            Ok(())
        })
    }
}

/// A device-local buffer of `capacity` elements of `stride` bytes.
fn pool_buffer(
    ctx: &Context,
    pool: &str,
    what: &str,
    stride: u32,
    capacity: u32,
) -> Result<Buffer> {
    // Where the device builds acceleration structures, a slice's
    // triangles are read in place by one (MeshPool::bottom_level).
    let traced = if ctx
        .features()
        .contains(crate::context::Feature::AccelerationStructure)
    {
        vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR
            | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS
    } else {
        vk::BufferUsageFlags::empty()
    };
    let usage = traced
        | vk::BufferUsageFlags::TRANSFER_SRC
        | vk::BufferUsageFlags::TRANSFER_DST
        | vk::BufferUsageFlags::STORAGE_BUFFER
        | if what == "indices" {
            vk::BufferUsageFlags::INDEX_BUFFER
        } else {
            vk::BufferUsageFlags::VERTEX_BUFFER
        };
    Buffer::new(
        ctx,
        &BufferDesc {
            name: &format!("{pool} {what}"),
            size: u64::from(stride.max(1)) * u64::from(capacity),
            usage,
            location: MemoryLocation::GpuOnly,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::Ranges;

    #[test]
    fn ranges_fit_first_and_merge_when_freed() {
        let mut r = Ranges::default();
        r.grow_to(10);
        assert_eq!(
            (r.alloc(4), r.alloc(4), r.alloc(4)),
            (Some(0), Some(4), None)
        );
        r.release(0..4);
        assert_eq!(r.alloc(3), Some(0));
        r.release(4..8);
        r.release(0..3);
        assert_eq!(r.free, vec![0..10], "merged with both neighbours");
        assert_eq!(r.used_end(), 0);
        let _ = r.alloc(9);
        assert_eq!(r.used_end(), 9);
        r.grow_to(20);
        assert_eq!(r.free, vec![9..20]);
    }
}
