//! Descriptor set layouts, pools and writes, plus samplers.
//!
//! The set convention itself (set 0 per frame, set 1 per material) lives in
//! `glsl/bindings.glsl` and `render/`; this module only builds what it is told.

use ash::vk;

use super::Context;
use crate::error::{Result, vk_err};

/// How a texture is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    /// Wrap mode for u and v.
    pub address: vk::SamplerAddressMode,
    /// Linear (true) or nearest magnification/minification.
    pub linear: bool,
    /// Mipmapped (linear between levels) or level 0 only.
    pub mipmaps: bool,
    /// Anisotropy in 1..=16 (1 = off); clamped to the device limit.
    pub anisotropy: u32,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self { address: vk::SamplerAddressMode::REPEAT, linear: true, mipmaps: true, anisotropy: 1 }
    }
}

impl Context {
    /// Creates a descriptor set layout from `(binding, type, stages)` triples.
    pub fn create_set_layout(
        &self,
        name: &str,
        bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> Result<vk::DescriptorSetLayout> {
        let b: Vec<_> = bindings
            .iter()
            .map(|&(binding, ty, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(ty)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&b);
        // SAFETY: valid create info.
        let layout = unsafe { self.device.create_descriptor_set_layout(&info, None) }
            .map_err(vk_err("vkCreateDescriptorSetLayout"))?;
        self.set_name(layout, name);
        Ok(layout)
    }

    /// A pool for `sets` sets holding at most `uniform` uniform buffers, `storage` storage
    /// buffers and `samplers` combined images.
    pub fn create_descriptor_pool(
        &self,
        name: &str,
        sets: u32,
        uniform: u32,
        storage: u32,
        samplers: u32,
    ) -> Result<vk::DescriptorPool> {
        let mut sizes = Vec::new();
        if storage > 0 {
            sizes.push(vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: storage });
        }
        if uniform > 0 {
            sizes.push(vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: uniform });
        }
        if samplers > 0 {
            sizes.push(vk::DescriptorPoolSize {
                ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                descriptor_count: samplers,
            });
        }
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(sets.max(1)).pool_sizes(&sizes);
        // SAFETY: valid create info.
        let pool =
            unsafe { self.device.create_descriptor_pool(&info, None) }.map_err(vk_err("vkCreateDescriptorPool"))?;
        self.set_name(pool, name);
        Ok(pool)
    }

    /// Allocates one set of `layout` from `pool`.
    pub fn allocate_set(
        &self,
        name: &str,
        pool: vk::DescriptorPool,
        layout: vk::DescriptorSetLayout,
    ) -> Result<vk::DescriptorSet> {
        let layouts = [layout];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts);
        // SAFETY: pool sized by the caller for this allocation.
        let set =
            unsafe { self.device.allocate_descriptor_sets(&info) }.map_err(vk_err("vkAllocateDescriptorSets"))?[0];
        self.set_name(set, name);
        Ok(set)
    }

    /// Points `binding` of `set` at the first `range` bytes of a uniform buffer.
    pub fn write_uniform(&self, set: vk::DescriptorSet, binding: u32, buffer: vk::Buffer, range: u64) {
        self.write_buffer(set, binding, vk::DescriptorType::UNIFORM_BUFFER, buffer, range);
    }

    /// Points `binding` of `set` at the first `range` bytes of a storage buffer.
    pub fn write_storage(&self, set: vk::DescriptorSet, binding: u32, buffer: vk::Buffer, range: u64) {
        self.write_buffer(set, binding, vk::DescriptorType::STORAGE_BUFFER, buffer, range);
    }

    fn write_buffer(
        &self,
        set: vk::DescriptorSet,
        binding: u32,
        ty: vk::DescriptorType,
        buffer: vk::Buffer,
        range: u64,
    ) {
        let info = [vk::DescriptorBufferInfo::default().buffer(buffer).range(range)];
        let write =
            vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty).buffer_info(&info);
        // SAFETY: the set is not in use by a pending command buffer.
        unsafe { self.device.update_descriptor_sets(&[write], &[]) };
    }

    /// Points `binding` of `set` at a sampled image in SHADER_READ_ONLY_OPTIMAL.
    pub fn write_image(&self, set: vk::DescriptorSet, binding: u32, view: vk::ImageView, sampler: vk::Sampler) {
        let info = [vk::DescriptorImageInfo::default()
            .image_view(view)
            .sampler(sampler)
            .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
        let write = vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(binding)
            .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
            .image_info(&info);
        // SAFETY: the set is not in use by a pending command buffer.
        unsafe { self.device.update_descriptor_sets(&[write], &[]) };
    }

    /// Creates a sampler; anisotropy is clamped to what the device supports.
    pub fn create_sampler(&self, name: &str, desc: &SamplerDesc) -> Result<vk::Sampler> {
        let filter = if desc.linear { vk::Filter::LINEAR } else { vk::Filter::NEAREST };
        let max_aniso = self.info().max_sampler_anisotropy;
        let aniso = (desc.anisotropy.max(1) as f32).min(max_aniso);
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(if desc.linear { vk::SamplerMipmapMode::LINEAR } else { vk::SamplerMipmapMode::NEAREST })
            .address_mode_u(desc.address)
            .address_mode_v(desc.address)
            .address_mode_w(desc.address)
            .anisotropy_enable(aniso > 1.0)
            .max_anisotropy(aniso)
            .min_lod(0.0)
            .max_lod(if desc.mipmaps { vk::LOD_CLAMP_NONE } else { 0.0 })
            .border_color(vk::BorderColor::FLOAT_OPAQUE_BLACK);
        // SAFETY: valid create info; anisotropy only enabled when the feature was enabled.
        let sampler = unsafe { self.device.create_sampler(&info, None) }.map_err(vk_err("vkCreateSampler"))?;
        self.set_name(sampler, name);
        Ok(sampler)
    }
}
