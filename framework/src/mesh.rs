//! Meshes: [`Mesh`] (geometry on the device, drawn by a graph's
//! [`Draw`](crate::graph::Draw) or a [`Rendering`](crate::Rendering)'s
//! `draw_mesh`), topology, index formats, list/strip conversion and memory
//! accounting. Uploading a mesh (`Mesh::new`, `Context::upload_indices`)
//! lives with the other uploads, in `commands/transfer.rs`.

use crate::error::{Error, Result};
use crate::memory::Buffer;
use crate::vertex::VertexBinding;

/// An index buffer on the device: the buffer, its index type and count
/// ([`Context::upload_indices`](crate::Context::upload_indices)).
#[derive(Debug)]
pub struct IndexBuffer {
    /// The buffer (`INDEX_BUFFER` usage).
    pub buffer: Buffer,
    /// `UINT16` or `UINT32`.
    pub index_type: ash::vk::IndexType,
    /// How many indices it holds.
    pub count: u32,
}

/// Geometry on the device: vertex buffers with their Rust types, optional
/// indices, and the topology. Made by `Mesh::new` (uploads), drawn in a
/// render graph by [`Draw`](crate::graph::Draw) or inside a
/// [`Rendering`](crate::Rendering) by `draw_mesh`, which checks it against
/// the bound pipeline.
#[derive(Debug)]
pub struct Mesh {
    pub(crate) name: String,
    pub(crate) buffers: Vec<Buffer>,
    pub(crate) bindings: Vec<VertexBinding>,
    pub(crate) indices: Option<IndexBuffer>,
    pub(crate) vertex_count: u32,
    pub(crate) instance_count: u32,
    pub(crate) topology: Topology,
}

impl Mesh {
    /// Whether `other` feeds a pipeline exactly as this mesh does: the
    /// same topology and vertex bindings (stride, rate and fields).
    pub(crate) fn same_layout(&self, other: &Mesh) -> bool {
        self.topology == other.topology
            && self.bindings.len() == other.bindings.len()
            && self.bindings.iter().zip(&other.bindings).all(|(a, b)| {
                a.binding == b.binding
                    && a.stride == b.stride
                    && a.input_rate == b.input_rate
                    && a.fields == b.fields
            })
    }

    /// A mesh of buffers already on the device: `vertices` for binding 0 as
    /// `binding` describes it, `vertex_count` of them, and `indices`.
    pub fn from_buffers(
        name: &str,
        vertices: Buffer,
        binding: VertexBinding,
        vertex_count: u32,
        indices: Option<IndexBuffer>,
        topology: Topology,
    ) -> Self {
        Mesh {
            name: name.to_string(),
            buffers: vec![vertices],
            bindings: vec![binding],
            indices,
            vertex_count,
            instance_count: 1,
            topology,
        }
    }

    /// A mesh without vertex buffers: the vertex shader makes `count`
    /// vertices from `gl_VertexIndex` (a fullscreen triangle, say).
    pub fn procedural(count: u32, topology: Topology) -> Self {
        Mesh {
            name: "procedural".to_string(),
            buffers: Vec::new(),
            bindings: Vec::new(),
            indices: None,
            vertex_count: count,
            instance_count: 1,
            topology,
        }
    }

    /// Its name, for messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its topology.
    pub fn topology(&self) -> Topology {
        self.topology
    }

    /// Its vertex buffer bindings (binding 0 per vertex, then instances).
    pub fn bindings(&self) -> &[VertexBinding] {
        &self.bindings
    }

    /// The buffer feeding vertex binding `binding`, if there is one: a
    /// host-visible one may be rewritten between frames (an animated
    /// mesh, one buffer per frame in flight) with `Buffer::update`.
    pub fn vertex_buffer(&self, binding: u32) -> Option<&Buffer> {
        self.bindings
            .iter()
            .position(|b| b.binding == binding)
            .and_then(|k| self.buffers.get(k))
    }

    /// Vertices (per-vertex elements) it holds.
    pub fn vertex_count(&self) -> u32 {
        self.vertex_count
    }

    /// Instances a draw of it makes by default (1, or the per-instance
    /// elements).
    pub fn instance_count(&self) -> u32 {
        self.instance_count
    }

    /// Its index buffer, when it is indexed.
    pub fn indices(&self) -> Option<&IndexBuffer> {
        self.indices.as_ref()
    }

    /// Bytes of vertex and index data on the device.
    pub fn bytes(&self) -> u64 {
        self.buffers.iter().map(|b| b.size()).sum::<u64>()
            + self.indices.as_ref().map_or(0, |i| i.buffer.size())
    }
}

/// The kind of primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// Independent triangles, three vertices each.
    TriangleList,
    /// A strip: each vertex after the second makes a triangle.
    TriangleStrip,
    /// Independent lines, two vertices each.
    LineList,
    /// A line strip.
    LineStrip,
    /// Points.
    PointList,
}

impl Primitive {
    /// Whether this is a strip (where restart is core Vulkan).
    pub fn is_strip(self) -> bool {
        matches!(self, Primitive::TriangleStrip | Primitive::LineStrip)
    }
}

/// A mesh's topology: its primitive and whether an all-ones index restarts
/// the strip (`0xFFFF` for u16 indices, `0xFFFFFFFF` for u32).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Topology {
    /// The primitive.
    pub primitive: Primitive,
    /// Primitive restart, for strips drawn indexed.
    pub restart: bool,
}

impl Topology {
    /// A triangle list.
    pub const TRIANGLE_LIST: Topology = Topology {
        primitive: Primitive::TriangleList,
        restart: false,
    };
    /// A triangle strip without restart.
    pub const TRIANGLE_STRIP: Topology = Topology {
        primitive: Primitive::TriangleStrip,
        restart: false,
    };
    /// A triangle strip where the all-ones index starts a new strip.
    pub const TRIANGLE_STRIP_RESTART: Topology = Topology {
        primitive: Primitive::TriangleStrip,
        restart: true,
    };

    /// The Vulkan topology and `primitiveRestartEnable`. Restart on a list
    /// is an error unless the device has `primitiveTopologyListRestart`
    /// ([`Feature::ListRestart`](crate::Feature::ListRestart) in [`Context::features`](crate::Context::features)).
    pub fn to_vk(self, list_restart: bool) -> Result<(ash::vk::PrimitiveTopology, bool)> {
        use ash::vk::PrimitiveTopology as T;
        if self.restart && !self.primitive.is_strip() && !list_restart {
            return Err(Error::InvalidInput {
                what: format!("topology {:?} with restart", self.primitive),
                why: "primitive restart on a list needs the primitiveTopologyListRestart \
                      feature (VK_EXT_primitive_topology_list_restart), which this device does \
                      not offer; use a strip, or draw the list without restart"
                    .to_string(),
            });
        }
        let t = match self.primitive {
            Primitive::TriangleList => T::TRIANGLE_LIST,
            Primitive::TriangleStrip => T::TRIANGLE_STRIP,
            Primitive::LineList => T::LINE_LIST,
            Primitive::LineStrip => T::LINE_STRIP,
            Primitive::PointList => T::POINT_LIST,
        };
        Ok((t, self.restart))
    }
}

/// Index data of either width.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Indices {
    /// 16-bit indices; `0xFFFF` restarts a strip.
    U16(Vec<u16>),
    /// 32-bit indices; `0xFFFFFFFF` restarts a strip.
    U32(Vec<u32>),
}

/// The restart index of 16-bit indices.
pub const RESTART_U16: u16 = 0xFFFF;
/// The restart index of 32-bit indices.
pub const RESTART_U32: u32 = 0xFFFF_FFFF;

impl Indices {
    /// Number of indices.
    pub fn len(&self) -> usize {
        match self {
            Indices::U16(v) => v.len(),
            Indices::U32(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes the indices take.
    pub fn bytes(&self) -> usize {
        match self {
            Indices::U16(v) => v.len() * 2,
            Indices::U32(v) => v.len() * 4,
        }
    }

    /// The raw bytes, for upload.
    pub fn as_bytes(&self) -> Vec<u8> {
        match self {
            Indices::U16(v) => v.iter().flat_map(|i| i.to_le_bytes()).collect(),
            Indices::U32(v) => v.iter().flat_map(|i| i.to_le_bytes()).collect(),
        }
    }

    /// The Vulkan index type.
    pub fn index_type(&self) -> ash::vk::IndexType {
        match self {
            Indices::U16(_) => ash::vk::IndexType::UINT16,
            Indices::U32(_) => ash::vk::IndexType::UINT32,
        }
    }

    /// As 32-bit values, restart indices mapped to `None`.
    fn values(&self) -> Vec<Option<u32>> {
        match self {
            Indices::U16(v) => v
                .iter()
                .map(|&i| (i != RESTART_U16).then_some(i as u32))
                .collect(),
            Indices::U32(v) => v.iter().map(|&i| (i != RESTART_U32).then_some(i)).collect(),
        }
    }
}

/// The triangles of a strip (restart indices split it) as a list, keeping
/// every triangle's winding (odd triangles of a strip swap two vertices).
/// Degenerate triangles (two equal indices) are dropped.
pub fn strip_to_list(strip: &Indices) -> Indices {
    let mut list = Vec::new();
    for run in strip.values().split(|i| i.is_none()) {
        let run: Vec<u32> = run.iter().map(|i| i.unwrap_or_default()).collect();
        for k in 2..run.len() {
            let (a, b, c) = if k % 2 == 0 {
                (run[k - 2], run[k - 1], run[k])
            } else {
                (run[k - 1], run[k - 2], run[k])
            };
            if a != b && b != c && a != c {
                list.extend([a, b, c]);
            }
        }
    }
    narrow_like(strip, list)
}

/// Strips covering a triangle list, joined with restart indices: each
/// triangle extends the current strip when it shares the strip's last edge
/// with the winding the strip needs, and starts a new strip otherwise.
pub fn list_to_strip(list: &Indices) -> Result<Indices> {
    let values = list.values();
    if !values.len().is_multiple_of(3) || values.iter().any(|v| v.is_none()) {
        return Err(Error::InvalidInput {
            what: "triangle list".to_string(),
            why: format!(
                "{} indices: a list has three per triangle and no restart index",
                values.len()
            ),
        });
    }
    let tris: Vec<[u32; 3]> = values
        .chunks_exact(3)
        .map(|t| [t[0].unwrap_or(0), t[1].unwrap_or(0), t[2].unwrap_or(0)])
        .collect();
    let mut strips: Vec<Vec<u32>> = Vec::new();
    for t in tris {
        if let Some(strip) = strips.last_mut() {
            let n = strip.len();
            let (p, q) = (strip[n - 2], strip[n - 1]);
            // Appending x makes strip triangle k = n - 2, wound (p, q, x)
            // when k is even and (q, p, x) when odd; t must be a rotation of it.
            let k = n - 2;
            let want = |a: u32, b: u32, c: u32| {
                (0..3).any(|r| t[r] == a && t[(r + 1) % 3] == b && t[(r + 2) % 3] == c)
            };
            let third = t.iter().copied().find(|&v| v != p && v != q);
            if let Some(x) = third {
                let fits = if k % 2 == 0 {
                    want(p, q, x)
                } else {
                    want(q, p, x)
                };
                if fits {
                    strip.push(x);
                    continue;
                }
            }
        }
        strips.push(t.to_vec());
    }
    Ok(join_strips_like(list, &strips))
}

/// Strips joined into one index array with restart indices between them.
pub fn join_strips(strips: &[Indices]) -> Indices {
    let wide = strips.iter().any(|s| matches!(s, Indices::U32(_)));
    let runs: Vec<Vec<u32>> = strips
        .iter()
        .map(|s| s.values().into_iter().flatten().collect())
        .collect();
    let template = if wide {
        Indices::U32(Vec::new())
    } else {
        Indices::U16(Vec::new())
    };
    join_strips_like(&template, &runs)
}

fn join_strips_like(template: &Indices, runs: &[Vec<u32>]) -> Indices {
    match template {
        Indices::U16(_) => {
            let mut out = Vec::new();
            for (i, r) in runs.iter().enumerate() {
                if i > 0 {
                    out.push(RESTART_U16);
                }
                out.extend(r.iter().map(|&v| v as u16));
            }
            Indices::U16(out)
        }
        Indices::U32(_) => {
            let mut out = Vec::new();
            for (i, r) in runs.iter().enumerate() {
                if i > 0 {
                    out.push(RESTART_U32);
                }
                out.extend(r);
            }
            Indices::U32(out)
        }
    }
}

fn narrow_like(template: &Indices, values: Vec<u32>) -> Indices {
    match template {
        Indices::U16(_) => Indices::U16(values.into_iter().map(|v| v as u16).collect()),
        Indices::U32(_) => Indices::U32(values),
    }
}

/// Non-indexed strip vertices as a list of vertices: the seed's example of
/// what a strip saves.
pub fn strip_vertices_to_list<V: Copy>(strip: &[V]) -> Vec<V> {
    let mut list = Vec::with_capacity(strip.len().saturating_sub(2) * 3);
    for k in 2..strip.len() {
        if k % 2 == 0 {
            list.extend([strip[k - 2], strip[k - 1], strip[k]]);
        } else {
            list.extend([strip[k - 1], strip[k - 2], strip[k]]);
        }
    }
    list
}

/// Vertex and index memory of a mesh, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshMemory {
    /// Bytes of vertex data.
    pub vertex_bytes: usize,
    /// Bytes of index data.
    pub index_bytes: usize,
}

impl MeshMemory {
    /// The memory of `vertex_count` vertices of `V` and `indices`.
    pub fn of<V>(vertex_count: usize, indices: Option<&Indices>) -> Self {
        MeshMemory {
            vertex_bytes: vertex_count * std::mem::size_of::<V>(),
            index_bytes: indices.map_or(0, Indices::bytes),
        }
    }

    /// Vertex plus index bytes.
    pub fn total(&self) -> usize {
        self.vertex_bytes + self.index_bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed's example: the same four triangles, 12 bytes a vertex.
    #[test]
    fn the_seeds_strip_takes_72_bytes_and_its_list_144() {
        let strip: [[f32; 3]; 6] = [
            [0.0, 0.0, 0.0],
            [1.0, 2.0, 0.0],
            [4.0, 0.0, 0.0],
            [3.0, 2.0, 0.0],
            [7.0, 2.0, 0.0],
            [5.0, 3.0, 0.0],
        ];
        let list = strip_vertices_to_list(&strip);
        assert_eq!(list.len(), 12);
        assert_eq!(MeshMemory::of::<[f32; 3]>(strip.len(), None).total(), 72);
        assert_eq!(MeshMemory::of::<[f32; 3]>(list.len(), None).total(), 144);
        // The list's second triangle keeps the strip's winding: (2, 1, 3).
        assert_eq!(&list[3..6], &[strip[2], strip[1], strip[3]]);
    }

    #[test]
    fn strips_and_lists_convert_both_ways() {
        let strip = Indices::U16(vec![0, 1, 2, 3, 4, 5]);
        let list = strip_to_list(&strip);
        assert_eq!(list, Indices::U16(vec![0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5]));
        let back = list_to_strip(&list).unwrap();
        assert_eq!(back, strip);
        assert_eq!(strip_to_list(&back), list);
    }

    #[test]
    fn restart_splits_and_joins_strips() {
        let a = Indices::U32(vec![0, 1, 2, 3]);
        let b = Indices::U32(vec![4, 5, 6]);
        let joined = join_strips(&[a, b]);
        assert_eq!(joined, Indices::U32(vec![0, 1, 2, 3, RESTART_U32, 4, 5, 6]));
        assert_eq!(
            strip_to_list(&joined),
            Indices::U32(vec![0, 1, 2, 2, 1, 3, 4, 5, 6])
        );
        let disjoint = Indices::U16(vec![0, 1, 2, 7, 8, 9]);
        assert_eq!(
            list_to_strip(&disjoint).unwrap(),
            Indices::U16(vec![0, 1, 2, RESTART_U16, 7, 8, 9])
        );
    }

    #[test]
    fn restart_is_for_strips_only() {
        let list_restart = Topology {
            primitive: Primitive::TriangleList,
            restart: true,
        };
        let err = list_restart.to_vk(false).unwrap_err().to_string();
        assert!(err.contains("primitiveTopologyListRestart"), "{err}");
        assert_eq!(
            list_restart.to_vk(true).unwrap(),
            (ash::vk::PrimitiveTopology::TRIANGLE_LIST, true)
        );
        assert_eq!(
            Topology::TRIANGLE_STRIP_RESTART.to_vk(false).unwrap(),
            (ash::vk::PrimitiveTopology::TRIANGLE_STRIP, true)
        );
        assert!(list_to_strip(&Indices::U16(vec![0, 1])).is_err());
    }
}
