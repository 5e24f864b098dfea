//! Retained draw sets (issue 30): the rows and bounds of many objects that
//! live on the device across frames, updated per changed object. A frame
//! in which nothing changed costs the CPU the same whatever the number of
//! objects: the set imports its two buffers into the graph, and the
//! culling pass ([`crate::culling`]) and an indirect-count draw read them.
//!
//! - Each object has a row of `row_bytes` (what its vertex shader reads at
//!   `gl_InstanceIndex`) and a [`CullObject`] (its sphere and mesh slice).
//! - [`DrawSet::push`] and [`DrawSet::set`] record the change; the next
//!   [`DrawSet::prepare`] uploads the changed rows and objects with the
//!   frame ([`RenderGraph::upload`]) and copies them into place in a
//!   transfer pass the graph orders before the readers (and after the
//!   frames before, which read the same buffers).
//! - [`DrawSet::hide`] keeps the object's slot but culls it always.
//! - The capacity is fixed when the set is made; a push past it is an
//!   error that says so.

use bytemuck::Zeroable;
use lanterna::graph::{BufferHandle, RenderGraph};
use lanterna::{vk, Buffer, BufferDesc, Context, Error, MemoryLocation, ResourceState, Result};

use crate::culling::CullObject;

/// No pending update for this object.
const NONE: u32 = u32::MAX;

/// The set's two buffers in a frame's graph.
#[derive(Debug, Clone, Copy)]
pub struct DrawSetHandles {
    /// The rows, `row_bytes` each (a storage buffer).
    pub rows: BufferHandle,
    /// The [`CullObject`]s, one an object.
    pub objects: BufferHandle,
    /// How many objects the set holds.
    pub len: u32,
}

/// Objects whose rows and bounds stay on the device across frames.
#[derive(Debug)]
pub struct DrawSet {
    name: String,
    row_bytes: usize,
    rows: Buffer,
    objects: Buffer,
    len: u32,
    capacity: u32,
    /// Per object: its slot among the pending updates, or `NONE`.
    pending_slot: Vec<u32>,
    /// The pending updates' objects (in slot order), rows and bounds.
    pending: Vec<u32>,
    pending_rows: Vec<u8>,
    pending_objects: Vec<CullObject>,
    /// Objects written to the device so far (for reports).
    uploaded: u64,
}

impl DrawSet {
    /// An empty set of at most `capacity` objects with rows of
    /// `row_bytes` (a multiple of 16, as std430 arrays of structs of
    /// vectors are laid out).
    pub fn new(ctx: &Context, name: &str, row_bytes: usize, capacity: u32) -> Result<Self> {
        if row_bytes == 0 || !row_bytes.is_multiple_of(16) || capacity == 0 {
            return Err(Error::InvalidInput {
                what: format!("draw set '{name}'"),
                why: format!(
                    "rows of {row_bytes} bytes, {capacity} objects: rows are a non-zero multiple \
                     of 16 bytes, and a set holds at least one object"
                ),
            });
        }
        let buffer = |what: &str, bytes: u64| {
            Buffer::new(
                ctx,
                &BufferDesc {
                    name: &format!("{name} {what}"),
                    size: bytes,
                    usage: vk::BufferUsageFlags::STORAGE_BUFFER
                        | vk::BufferUsageFlags::TRANSFER_DST,
                    location: MemoryLocation::GpuOnly,
                },
            )
        };
        let cap = u64::from(capacity);
        Ok(DrawSet {
            name: name.to_string(),
            row_bytes,
            rows: buffer("rows", cap * row_bytes as u64)?,
            objects: buffer("objects", cap * std::mem::size_of::<CullObject>() as u64)?,
            len: 0,
            capacity,
            pending_slot: Vec::new(),
            pending: Vec::new(),
            pending_rows: Vec::new(),
            pending_objects: Vec::new(),
            uploaded: 0,
        })
    }

    /// How many objects the set holds.
    pub fn len(&self) -> u32 {
        self.len
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Updates waiting for the next [`DrawSet::prepare`].
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Objects copied to the device so far (each update counted once).
    pub fn uploaded(&self) -> u64 {
        self.uploaded
    }

    /// Adds an object: its row and its bounds and slice (`object.row` is
    /// set to its index). Returns the index.
    pub fn push(&mut self, row: &[u8], object: CullObject) -> Result<u32> {
        if self.len == self.capacity {
            return Err(Error::InvalidInput {
                what: format!("an object pushed into draw set '{}'", self.name),
                why: format!(
                    "the set is full ({} objects): make it with a bigger capacity",
                    self.capacity
                ),
            });
        }
        self.len += 1;
        self.set(self.len - 1, row, object)?;
        Ok(self.len - 1)
    }

    /// Replaces object `index`'s row and bounds (a moved or changed
    /// object); only changed objects are uploaded.
    pub fn set(&mut self, index: u32, row: &[u8], mut object: CullObject) -> Result<()> {
        let what = || format!("object {index} of draw set '{}'", self.name);
        if index >= self.len {
            return Err(Error::InvalidInput {
                what: what(),
                why: format!("the set holds {} objects", self.len),
            });
        }
        if row.len() != self.row_bytes {
            return Err(Error::SizeMismatch {
                what: format!("the row of {}", what()),
                given: row.len() as u64,
                expected: self.row_bytes as u64,
            });
        }
        if object.sphere.iter().any(|v| v.is_nan()) {
            return Err(Error::InvalidInput {
                what: what(),
                why: "its bounding sphere has a NaN".into(),
            });
        }
        object.row = index;
        if self.pending_slot.len() < self.len as usize {
            self.pending_slot.resize(self.len as usize, NONE);
        }
        match self.pending_slot[index as usize] {
            NONE => {
                self.pending_slot[index as usize] = self.pending.len() as u32;
                self.pending.push(index);
                self.pending_rows.extend_from_slice(row);
                self.pending_objects.push(object);
            }
            slot => {
                let s = slot as usize;
                self.pending_rows[s * self.row_bytes..(s + 1) * self.row_bytes]
                    .copy_from_slice(row);
                self.pending_objects[s] = object;
            }
        }
        Ok(())
    }

    /// Stops drawing object `index` (its slot stays; [`DrawSet::set`]
    /// shows it again): its sphere becomes one no view contains.
    pub fn hide(&mut self, index: u32) -> Result<()> {
        let mut hidden = CullObject::zeroed();
        hidden.sphere = [0.0, 0.0, 0.0, f32::NEG_INFINITY];
        let row = vec![0u8; self.row_bytes];
        self.set(index, &row, hidden)
    }

    /// Imports the set into `g` as it stands on the device, through `&self`
    /// (a window scene declares its frames so): updates not yet prepared
    /// are not in it. [`DrawSet::prepare`] is this and the updates.
    pub fn import<'a>(&'a self, g: &mut RenderGraph<'a>) -> DrawSetHandles {
        // Frames before this one read both buffers in these stages.
        let read = ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::COMPUTE_SHADER | vk::PipelineStageFlags2::VERTEX_SHADER,
            access: vk::AccessFlags2::SHADER_STORAGE_READ,
        };
        DrawSetHandles {
            rows: g.import_buffer(&format!("{} rows", self.name), &self.rows, read),
            objects: g.import_buffer(&format!("{} objects", self.name), &self.objects, read),
            len: self.len,
        }
    }

    /// Imports the set into `g` and, when objects changed, adds the
    /// transfer pass that copies them into place. Passes that read the
    /// returned handles (the culling pass, the draw) come after it.
    pub fn prepare<'a>(&'a mut self, g: &mut RenderGraph<'a>) -> DrawSetHandles {
        if self.pending.is_empty() {
            return self.import(g);
        }

        let n = self.pending.len();
        self.uploaded += n as u64;
        // Regions: runs of consecutive objects whose updates are
        // consecutive too (a fresh set's pushes are one run).
        let (rb, ob) = (
            self.row_bytes as u64,
            std::mem::size_of::<CullObject>() as u64,
        );
        let mut row_regions = Vec::new();
        let mut object_regions = Vec::new();
        let mut start = 0;
        for k in 1..=n {
            if k < n && self.pending[k] == self.pending[k - 1] + 1 {
                continue;
            }
            let (first, count) = (u64::from(self.pending[start]), (k - start) as u64);
            row_regions.push((start as u64 * rb, first * rb, count * rb));
            object_regions.push((start as u64 * ob, first * ob, count * ob));
            start = k;
        }
        for &i in &self.pending {
            self.pending_slot[i as usize] = NONE;
        }
        self.pending.clear();
        let row_bytes = std::mem::take(&mut self.pending_rows);
        let object_bytes: Vec<u8> =
            bytemuck::cast_slice(&std::mem::take(&mut self.pending_objects)).to_vec();
        let handles = self.import(g);
        let (rows, objects) = (handles.rows, handles.objects);
        let new_rows = g.upload(&format!("{} row updates", self.name), row_bytes);
        let new_objects = g.upload(&format!("{} object updates", self.name), object_bytes);
        g.add_transfer_pass(&format!("{} updates", self.name))
            .copy_src(new_rows)
            .copy_src(new_objects)
            .copy_dst(rows)
            .copy_dst(objects)
            .record(move |cx| {
                let (src_rows, src_objects) = (cx.buffer(new_rows)?, cx.buffer(new_objects)?);
                let (dst_rows, dst_objects) = (cx.buffer(rows)?, cx.buffer(objects)?);
                let rec = cx.commands()?;
                rec.copy_regions(src_rows, dst_rows, &row_regions)?;
                rec.copy_regions(src_objects, dst_objects, &object_regions)
            });
        handles
    }
}
