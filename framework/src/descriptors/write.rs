//! Writing a [`DescriptorSetBuilder`]'s entries into a descriptor set:
//! buffers, images, samplers and acceleration structures, each with the
//! info its descriptor type takes.

use ash::vk;

use super::{DescriptorSetBuilder, Entry};
use crate::error::Result;
use crate::reflect::DescriptorKind;

impl DescriptorSetBuilder<'_> {
    /// Writes every entry into `raw`, a set of this layout.
    pub(super) fn write(&self, raw: vk::DescriptorSet) -> Result<()> {
        let device = self.ctx.shared.device();
        let mut buffer_infos = Vec::new();
        let mut image_infos = Vec::new();
        for (b, entry) in &self.entries {
            match entry {
                Entry::Acceleration(a) => {
                    let handles = [a.raw()];
                    let mut info = vk::WriteDescriptorSetAccelerationStructureKHR::default()
                        .acceleration_structures(&handles);
                    let write = vk::WriteDescriptorSet::default()
                        .dst_set(raw)
                        .dst_binding(b.binding)
                        .descriptor_type(b.kind.to_vk())
                        .descriptor_count(1)
                        .push_next(&mut info);
                    // SAFETY: the binding is this layout's acceleration
                    // structure; the structure is borrowed for the set's life.
                    unsafe { device.update_descriptor_sets(&[write], &[]) };
                }
                Entry::Buffer(buf) => buffer_infos.push((
                    b,
                    vk::DescriptorBufferInfo {
                        buffer: buf.raw(),
                        offset: 0,
                        range: vk::WHOLE_SIZE,
                    },
                )),
                Entry::Dynamic(buf, range) => buffer_infos.push((
                    b,
                    vk::DescriptorBufferInfo {
                        buffer: buf.raw(),
                        offset: 0,
                        range: *range,
                    },
                )),
                Entry::Image(img) => image_infos.push((
                    b,
                    vk::DescriptorImageInfo {
                        sampler: vk::Sampler::null(),
                        // A storage cubemap is written as a 2D array.
                        image_view: if b.kind == DescriptorKind::StorageImage && img.is_cube() {
                            img.range_view(img.full_range())?
                        } else {
                            img.view()
                        },
                        image_layout: if b.kind == DescriptorKind::StorageImage {
                            vk::ImageLayout::GENERAL
                        } else {
                            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
                        },
                    },
                )),
                Entry::View(view) => image_infos.push((
                    b,
                    vk::DescriptorImageInfo {
                        sampler: vk::Sampler::null(),
                        image_view: *view,
                        image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                    },
                )),
                Entry::StorageView(view) => image_infos.push((
                    b,
                    vk::DescriptorImageInfo {
                        sampler: vk::Sampler::null(),
                        image_view: *view,
                        image_layout: vk::ImageLayout::GENERAL,
                    },
                )),
                Entry::Sampler(s) => image_infos.push((
                    b,
                    vk::DescriptorImageInfo {
                        sampler: s.raw(),
                        image_view: vk::ImageView::null(),
                        image_layout: vk::ImageLayout::UNDEFINED,
                    },
                )),
                Entry::Combined(img, s) => image_infos.push((
                    b,
                    vk::DescriptorImageInfo {
                        sampler: s.raw(),
                        image_view: img.view(),
                        image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                    },
                )),
            }
        }
        let mut writes = Vec::new();
        for (b, info) in &buffer_infos {
            writes.push(
                vk::WriteDescriptorSet::default()
                    .dst_set(raw)
                    .dst_binding(b.binding)
                    .descriptor_type(b.kind.to_vk())
                    .buffer_info(std::slice::from_ref(info)),
            );
        }
        for (b, info) in &image_infos {
            writes.push(
                vk::WriteDescriptorSet::default()
                    .dst_set(raw)
                    .dst_binding(b.binding)
                    .descriptor_type(b.kind.to_vk())
                    .image_info(std::slice::from_ref(info)),
            );
        }
        // SAFETY: every write targets a binding of this set's layout with
        // its declared type; the resources are borrowed for the set's life.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        Ok(())
    }
}
