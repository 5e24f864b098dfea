//! Moving data between host and device: uploads through a staging buffer,
//! readback of images into host memory (on `Context`, recorded through a
//! one-shot submission).

use ash::vk;

use super::ResourceState;
use crate::context::Context;
use crate::error::{Error, Result};
use crate::memory::{texel_size, Buffer, BufferDesc, Image, MemoryLocation};
use crate::mesh::{IndexBuffer, Indices, Mesh, Topology};
use crate::vertex::{vertex_bytes, Vertex, VertexBinding};

impl Context {
    /// A device-local buffer holding `data`, copied through a staging buffer.
    /// `usage` gets `TRANSFER_DST` added. When this returns, the copy is
    /// complete and visible to every later command.
    pub fn upload_buffer(
        &self,
        name: &str,
        data: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer> {
        let size = data.len() as u64;
        let staging_name = format!("{name} (staging)");
        let mut staging = Buffer::new(
            self,
            &BufferDesc {
                name: &staging_name,
                size,
                usage: vk::BufferUsageFlags::TRANSFER_SRC,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        staging.write(0, data)?;
        let buffer = Buffer::new(
            self,
            &BufferDesc {
                name,
                size,
                usage: usage | vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuOnly,
            },
        )?;
        self.submit(|rec| {
            let region = vk::BufferCopy {
                src_offset: 0,
                dst_offset: 0,
                size,
            };
            // SAFETY: both buffers are live, `size` fits both, and they are
            // borrowed until the submission has completed.
            unsafe {
                rec.device()
                    .cmd_copy_buffer(rec.raw(), staging.raw(), buffer.raw(), &[region])
            };
            // The copy's writes become visible to whatever reads next.
            let barrier = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
                .dst_access_mask(vk::AccessFlags2::MEMORY_READ | vk::AccessFlags2::MEMORY_WRITE)];
            let dep = vk::DependencyInfo::default().memory_barriers(&barrier);
            // SAFETY: recording outside a render pass.
            unsafe { rec.device().cmd_pipeline_barrier2(rec.raw(), &dep) };
            Ok(())
        })?;
        Ok(buffer)
    }

    /// A device-local vertex buffer holding `vertices` (see
    /// [`vertex_bytes`]).
    pub fn upload_vertices<T: Vertex>(&self, name: &str, vertices: &[T]) -> Result<Buffer> {
        self.upload_buffer(
            name,
            &vertex_bytes(vertices),
            vk::BufferUsageFlags::VERTEX_BUFFER,
        )
    }

    /// A device-local index buffer holding `indices` (16- or 32-bit).
    pub fn upload_indices(&self, name: &str, indices: &Indices) -> Result<IndexBuffer> {
        Ok(IndexBuffer {
            buffer: self.upload_buffer(
                name,
                &indices.as_bytes(),
                vk::BufferUsageFlags::INDEX_BUFFER,
            )?,
            index_type: indices.index_type(),
            count: indices.len() as u32,
        })
    }

    /// A sampled `R8G8B8A8_UNORM` image holding `pixels`, uploaded through a
    /// staging buffer and left in `SHADER_READ_ONLY_OPTIMAL`, ready for
    /// fragment shaders ([`ResourceState::SHADER_READ`]).
    pub fn upload_rgba8(&self, name: &str, pixels: &image::RgbaImage) -> Result<Image> {
        self.upload_rgba8_with_usage(name, pixels, vk::ImageUsageFlags::SAMPLED)
    }

    /// Like [`Context::upload_rgba8`], with `usage` besides the transfer
    /// destination the upload needs (`TRANSFER_SRC` to blit from it).
    pub fn upload_rgba8_with_usage(
        &self,
        name: &str,
        pixels: &image::RgbaImage,
        usage: vk::ImageUsageFlags,
    ) -> Result<Image> {
        self.upload(
            name,
            vk::Format::R8G8B8A8_UNORM,
            (pixels.width(), pixels.height()),
            pixels.as_raw(),
            usage,
        )
    }

    /// A sampled image of `format` holding `texels` (level 0, tightly
    /// packed), left in `SHADER_READ_ONLY_OPTIMAL`.
    pub fn upload_texels(
        &self,
        name: &str,
        format: vk::Format,
        width: u32,
        height: u32,
        texels: &[u8],
    ) -> Result<Image> {
        self.upload(
            name,
            format,
            (width, height),
            texels,
            vk::ImageUsageFlags::SAMPLED,
        )
    }

    fn upload(
        &self,
        name: &str,
        format: vk::Format,
        size: (u32, u32),
        texels: &[u8],
        usage: vk::ImageUsageFlags,
    ) -> Result<Image> {
        self.upload_levels(name, format, size, texels, usage, false)
    }

    /// The texels of level 0, layer 0 of `image`, tightly packed row by row.
    /// `state` is where the image stands now; it is back in that layout when
    /// this returns.
    pub fn read_image_bytes(&self, image: &Image, state: ResourceState) -> Result<Vec<u8>> {
        self.read_image_layer_bytes(image, state, 0)
    }

    /// Like [`Context::read_image_bytes`], for array layer `layer` (a cube
    /// face, say).
    pub fn read_image_layer_bytes(
        &self,
        image: &Image,
        state: ResourceState,
        layer: u32,
    ) -> Result<Vec<u8>> {
        self.read_image_level_bytes(image, state, layer, 0)
    }

    /// Like [`Context::read_image_layer_bytes`], for mip level `level` (its
    /// size halved `level` times, at least 1).
    pub fn read_image_level_bytes(
        &self,
        image: &Image,
        state: ResourceState,
        layer: u32,
        level: u32,
    ) -> Result<Vec<u8>> {
        if level >= image.mip_levels() {
            return Err(Error::InvalidInput {
                what: format!("readback of image '{}' level {level}", image.name()),
                why: format!("it has {} level(s)", image.mip_levels()),
            });
        }
        if layer >= image.full_range().layer_count {
            return Err(Error::InvalidInput {
                what: format!("readback of image '{}' layer {layer}", image.name()),
                why: format!("it has {} layer(s)", image.full_range().layer_count),
            });
        }
        let texel = texel_size(image.format()).ok_or_else(|| Error::InvalidInput {
            what: format!("readback of image '{}'", image.name()),
            why: format!("format {:?} cannot be read back", image.format()),
        })?;
        if state.layout == vk::ImageLayout::UNDEFINED {
            return Err(Error::InvalidInput {
                what: format!("readback of image '{}'", image.name()),
                why: "its contents are undefined (nothing has written it)".to_string(),
            });
        }
        let full = image.extent_2d();
        let extent = vk::Extent2D {
            width: (full.width >> level).max(1),
            height: (full.height >> level).max(1),
        };
        let size = extent.width as u64 * extent.height as u64 * texel as u64;
        let name = format!("{} (readback)", image.name());
        let readback = Buffer::new(
            self,
            &BufferDesc {
                name: &name,
                size,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        self.submit(|rec| {
            rec.transition(image, state, ResourceState::TRANSFER_SRC);
            let region = vk::BufferImageCopy {
                buffer_offset: 0,
                buffer_row_length: 0,
                buffer_image_height: 0,
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: image.full_range().aspect_mask,
                    mip_level: level,
                    base_array_layer: layer,
                    layer_count: 1,
                },
                image_offset: vk::Offset3D::default(),
                image_extent: vk::Extent3D {
                    width: extent.width,
                    height: extent.height,
                    depth: 1,
                },
            };
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL and the buffer
            // holds exactly one layer of the level; both outlive the
            // submission.
            unsafe {
                rec.device().cmd_copy_image_to_buffer(
                    rec.raw(),
                    image.raw(),
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    readback.raw(),
                    &[region],
                )
            };
            let to_host = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ)];
            let dep = vk::DependencyInfo::default().memory_barriers(&to_host);
            // SAFETY: recording outside a render pass.
            unsafe { rec.device().cmd_pipeline_barrier2(rec.raw(), &dep) };
            rec.transition(image, ResourceState::TRANSFER_SRC, state);
            Ok(())
        })?;
        readback.read()
    }

    /// Level 0 of an `R8G8B8A8` (or `B8G8R8A8`) image as an
    /// [`image::RgbaImage`]. See [`Context::read_image_bytes`] for `state`.
    pub fn read_rgba8(&self, image: &Image, state: ResourceState) -> Result<image::RgbaImage> {
        let swap_rb = match image.format() {
            vk::Format::R8G8B8A8_UNORM | vk::Format::R8G8B8A8_SRGB => false,
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB => true,
            other => {
                return Err(Error::InvalidInput {
                    what: format!("readback of image '{}' as RGBA8", image.name()),
                    why: format!(
                        "its format is {other:?}; use read_image_bytes for non-8-bit formats"
                    ),
                })
            }
        };
        let mut bytes = self.read_image_bytes(image, state)?;
        if swap_rb {
            for px in bytes.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        let extent = image.extent_2d();
        let expected = bytes.len() as u64;
        image::RgbaImage::from_raw(extent.width, extent.height, bytes).ok_or_else(|| {
            Error::SizeMismatch {
                what: format!("readback of image '{}'", image.name()),
                given: expected,
                expected: extent.width as u64 * extent.height as u64 * 4,
            }
        })
    }
}

impl Mesh {
    /// Uploads `vertices` (binding 0, per vertex) and `indices`.
    pub fn new<V: Vertex>(
        ctx: &Context,
        name: &str,
        vertices: &[V],
        indices: Option<&Indices>,
        topology: Topology,
    ) -> Result<Self> {
        let buffer = ctx.upload_vertices(&format!("{name} vertices"), vertices)?;
        let indices = match indices {
            Some(i) => Some(ctx.upload_indices(&format!("{name} indices"), i)?),
            None => None,
        };
        Ok(Mesh::from_buffers(
            name,
            buffer,
            VertexBinding::per_vertex::<V>(0),
            vertices.len() as u32,
            indices,
            topology,
        ))
    }

    /// Adds a per-instance binding fed from `instances` (the next binding
    /// number); draws then default to one instance per element.
    pub fn with_instances<I: Vertex>(
        mut self,
        ctx: &Context,
        name: &str,
        instances: &[I],
    ) -> Result<Self> {
        let binding = self.bindings.len() as u32;
        self.buffers
            .push(ctx.upload_vertices(&format!("{name} instances"), instances)?);
        self.bindings
            .push(VertexBinding::per_instance::<I>(binding));
        self.instance_count = instances.len() as u32;
        Ok(self)
    }
}
