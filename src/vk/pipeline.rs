//! Graphics pipelines for dynamic rendering, and a `VkPipelineCache` persisted on disk.
//!
//! Reversed Z is baked in: depth is cleared to 0 and compared with `GREATER`, matching the
//! projection in `scene::Camera::projection`.

use std::path::PathBuf;

use ash::vk;

use super::Context;
use crate::error::{Result, vk_err};

/// One vertex stream: a separate buffer per attribute (position, normal, uv, tangent), so a
/// variant that does not read an attribute simply does not bind its stream.
#[derive(Clone, Copy, Debug)]
pub struct VertexStream {
    /// Shader `location` and vertex-buffer binding number (the same, by convention).
    pub location: u32,
    /// Attribute format.
    pub format: vk::Format,
    /// Bytes per vertex.
    pub stride: u32,
}

/// What to create a graphics pipeline with.
pub struct GraphicsPipelineDesc<'a> {
    /// Debug name.
    pub name: &'a str,
    /// Vertex shader SPIR-V.
    pub vertex: &'a [u32],
    /// Fragment shader SPIR-V.
    pub fragment: &'a [u32],
    /// Streams the vertex shader reads.
    pub streams: &'a [VertexStream],
    /// Formats of the colour attachments, in location order.
    pub color_formats: &'a [vk::Format],
    /// Depth attachment format.
    pub depth_format: vk::Format,
    /// Back-face culling or none.
    pub cull: vk::CullModeFlags,
    /// Depth writes (off for blended and sky draws).
    pub depth_write: bool,
    /// Depth comparison (GREATER for geometry with reversed Z; GREATER_OR_EQUAL for the sky
    /// at depth 0).
    pub depth_compare: vk::CompareOp,
    /// Premultiplied-free "over" blending: `src·α + dst·(1 − α)` on every colour attachment.
    pub blend: bool,
    /// Layout (sets + push constants).
    pub layout: vk::PipelineLayout,
}

/// A `VkPipelineCache` loaded from and saved to a file.
pub struct PipelineCache {
    /// The Vulkan handle.
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
}

impl PipelineCache {
    /// Loads `path` if it exists. A blob from another driver or device is ignored by the
    /// driver (the header carries vendor, device and cache UUID), so loading is always safe.
    pub fn new(ctx: &Context, path: Option<PathBuf>) -> Result<Self> {
        let data = path.as_ref().and_then(|p| std::fs::read(p).ok()).unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        // SAFETY: initial data is either empty or a blob the driver validates by its header.
        let raw = match unsafe { ctx.device.create_pipeline_cache(&info, None) } {
            Ok(c) => c,
            Err(_) => {
                // SAFETY: an empty cache.
                unsafe { ctx.device.create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None) }
                    .map_err(vk_err("vkCreatePipelineCache"))?
            }
        };
        ctx.set_name(raw, "lamina pipeline cache");
        Ok(Self { raw, path })
    }

    /// Writes the cache to its file (atomically) and destroys it.
    pub fn save_and_destroy(self, ctx: &Context) {
        if let Some(path) = &self.path {
            // SAFETY: the cache is live and externally synchronised by `&mut Renderer`.
            if let Ok(data) = unsafe { ctx.device.get_pipeline_cache_data(self.raw) } {
                let tmp = path.with_extension(format!("tmp{}", std::process::id()));
                let ok = path
                    .parent()
                    .map_or(Ok(()), std::fs::create_dir_all)
                    .and_then(|_| std::fs::write(&tmp, &data))
                    .and_then(|_| std::fs::rename(&tmp, path));
                if let Err(e) = ok {
                    log::warn!("could not save pipeline cache {}: {e}", path.display());
                }
            }
        }
        // SAFETY: no pipeline creation is in flight.
        unsafe { ctx.device.destroy_pipeline_cache(self.raw, None) };
    }
}

impl Context {
    /// Creates a shader module; destroy it after pipeline creation.
    pub fn create_shader_module(&self, name: &str, spirv: &[u32]) -> Result<vk::ShaderModule> {
        let info = vk::ShaderModuleCreateInfo::default().code(spirv);
        // SAFETY: `spirv` is shaderc output for Vulkan 1.3.
        let module =
            unsafe { self.device.create_shader_module(&info, None) }.map_err(vk_err("vkCreateShaderModule"))?;
        self.set_name(module, name);
        Ok(module)
    }

    /// Creates a pipeline layout from set layouts and one push-constant range of `push_bytes`.
    pub fn create_pipeline_layout(
        &self,
        name: &str,
        sets: &[vk::DescriptorSetLayout],
        push_bytes: u32,
    ) -> Result<vk::PipelineLayout> {
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(push_bytes)];
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(sets).push_constant_ranges(if push_bytes > 0 {
            &ranges
        } else {
            &[]
        });
        // SAFETY: the set layouts are live.
        let layout =
            unsafe { self.device.create_pipeline_layout(&info, None) }.map_err(vk_err("vkCreatePipelineLayout"))?;
        self.set_name(layout, name);
        Ok(layout)
    }

    /// Creates a graphics pipeline for dynamic rendering with reversed-Z depth testing.
    pub fn create_graphics_pipeline(
        &self,
        cache: &PipelineCache,
        desc: &GraphicsPipelineDesc<'_>,
    ) -> Result<vk::Pipeline> {
        let vs = self.create_shader_module(&format!("{} vs", desc.name), desc.vertex)?;
        let fs = match self.create_shader_module(&format!("{} fs", desc.name), desc.fragment) {
            Ok(m) => m,
            Err(e) => {
                // SAFETY: unused module.
                unsafe { self.device.destroy_shader_module(vs, None) };
                return Err(e);
            }
        };
        let result = self.build_pipeline(cache, desc, vs, fs);
        // SAFETY: modules may be destroyed once the pipeline exists (or failed).
        unsafe {
            self.device.destroy_shader_module(vs, None);
            self.device.destroy_shader_module(fs, None);
        }
        let pipeline = result?;
        self.set_name(pipeline, desc.name);
        Ok(pipeline)
    }

    fn build_pipeline(
        &self,
        cache: &PipelineCache,
        desc: &GraphicsPipelineDesc<'_>,
        vs: vk::ShaderModule,
        fs: vk::ShaderModule,
    ) -> Result<vk::Pipeline> {
        let stages = [
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vs).name(c"main"),
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(fs).name(c"main"),
        ];
        let bindings: Vec<_> = desc
            .streams
            .iter()
            .map(|s| vk::VertexInputBindingDescription::default().binding(s.location).stride(s.stride))
            .collect();
        let attributes: Vec<_> = desc
            .streams
            .iter()
            .map(|s| {
                vk::VertexInputAttributeDescription::default().location(s.location).binding(s.location).format(s.format)
            })
            .collect();
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(desc.depth_write)
            .depth_compare_op(desc.depth_compare);
        let over = vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)
            .blend_enable(desc.blend)
            .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD);
        let blend_attachments: Vec<_> = desc.color_formats.iter().map(|_| over).collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        // Front face is dynamic (core in 1.3) so mirrored objects flip it per draw.
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR, vk::DynamicState::FRONT_FACE];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(desc.color_formats)
            .depth_attachment_format(desc.depth_format);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout)
            .push_next(&mut rendering);
        // SAFETY: every referenced struct lives across the call; modules and layout are live.
        let pipelines = unsafe { self.device.create_graphics_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, r)| crate::Error::Vk { call: "vkCreateGraphicsPipelines", result: r })?;
        Ok(pipelines[0])
    }
}
