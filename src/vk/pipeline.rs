//! Graphics pipelines for dynamic rendering, and a `VkPipelineCache` persisted on disk.
//!
//! Reversed Z is baked in: depth is cleared to 0 and compared with `GREATER`, matching the
//! projection in `scene::Camera::projection`. Viewport, scissor and front face are dynamic:
//! the front face flips per draw for mirrored objects.

use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;

use super::Context;
use super::context::{Garbage, Shared};
use super::descriptor::SetLayout;
use crate::error::{Error, Result, vk_err};

/// One vertex stream: a separate buffer per attribute (position, normal, uv, tangent), so a
/// variant that does not read an attribute simply does not bind its stream.
///
/// A stream may also advance per instance and feed consecutive locations (`columns` of them,
/// 16 bytes apart): the per-object matrices arrive that way, because a vertex fetch of an
/// instance-rate attribute is one load broadcast to the whole batch of vertices, where a
/// storage-buffer read indexed by `gl_InstanceIndex` is a gather per vertex (on lavapipe, a
/// scalar loop with a bounds check per lane).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct VertexStream {
    /// Vertex-buffer binding number.
    pub binding: u32,
    /// Shader `location` of the first column.
    pub location: u32,
    /// Attribute format of each column.
    pub format: vk::Format,
    /// Byte offset of the first column in an element of the stream.
    pub offset: u32,
    /// Consecutive locations read (a `mat4` is 4 columns of `R32G32B32A32_SFLOAT`).
    pub columns: u32,
    /// Bytes per element (vertex or instance).
    pub stride: u32,
    /// Per vertex or per instance.
    pub rate: vk::VertexInputRate,
}

impl VertexStream {
    /// A per-vertex stream of one attribute whose binding number is its location.
    pub const fn per_vertex(location: u32, format: vk::Format, stride: u32) -> Self {
        Self { binding: location, location, format, offset: 0, columns: 1, stride, rate: vk::VertexInputRate::VERTEX }
    }

    /// Bytes between two columns (only 16-byte vec4 columns are multi-column).
    const COLUMN_BYTES: u32 = 16;
}

/// Fixed-function state of a pipeline beyond its shaders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct RasterState {
    /// Back-face culling or none.
    pub cull: vk::CullModeFlags,
    /// Depth writes (off for blended and sky draws).
    pub depth_write: bool,
    /// Depth comparison (GREATER for geometry with reversed Z; GREATER_OR_EQUAL for the sky
    /// at depth 0).
    pub depth_compare: vk::CompareOp,
    /// "Over" blending on every colour attachment: `src·α + dst·(1 − α)`.
    pub blend: bool,
    /// With `blend`, the last colour attachment blends by MAX instead: it holds a flag,
    /// which a blended fragment can set but never clear.
    pub max_blend_last: bool,
    /// Clamp depth to [0, 1] instead of clipping at the near and far planes (shadow passes:
    /// a caster between the light and the map's near plane still writes depth 0). Ignored
    /// where the device lacks the feature.
    pub depth_clamp: bool,
    /// Rasterisation samples: the attachments' sample count.
    pub samples: u32,
    /// Alpha-to-coverage: location 0's alpha decides which samples a fragment covers (with
    /// alpha-to-one where the device has it, so the stored alpha stays 1). Only for
    /// multisampled, unblended pipelines.
    pub alpha_to_coverage: bool,
    /// Sample shading at rate 1 (`minSampleShading` 1.0): the fragment shader runs once per
    /// sample, at the sample's position, so a multisampled target supersamples everything
    /// (textures, alpha tests, highlights), not only the edges of triangles. Needs the
    /// device's `sampleRateShading`; nothing with one sample.
    pub sample_shading: bool,
}

/// What to create a graphics pipeline with.
pub(crate) struct GraphicsPipelineDesc<'a> {
    /// Debug name.
    pub name: &'a str,
    /// Vertex shader SPIR-V.
    pub vertex: &'a [u32],
    /// Fragment shader SPIR-V; none for a depth-only pass.
    pub fragment: Option<&'a [u32]>,
    /// Tessellation control and evaluation shader SPIR-V: the pipeline then draws triangle
    /// patches (3 control points).
    pub tessellation: Option<(&'a [u32], &'a [u32])>,
    /// Streams the vertex shader reads.
    pub streams: &'a [VertexStream],
    /// Formats of the colour attachments, in location order.
    pub color_formats: &'a [vk::Format],
    /// Depth attachment format.
    pub depth_format: vk::Format,
    /// Culling, depth and blending.
    pub raster: RasterState,
    /// The layout: one set layout per set number.
    pub layout: &'a PipelineLayout,
}

struct PipelineLayoutInner {
    shared: Arc<Shared>,
    raw: vk::PipelineLayout,
    sets: Vec<vk::DescriptorSetLayout>,
    /// The push-constant range: stages and bytes.
    push: Option<(vk::ShaderStageFlags, u32)>,
    /// Held so the set-layout handles above stay unique while sets are checked against them,
    /// and shaders against their bindings.
    set_layouts: Vec<SetLayout>,
}

impl PipelineLayout {
    /// An error unless every descriptor the `stage` shader `spirv` uses is a binding of this
    /// layout of the same kind, given to that stage ([`super::reflect`]): a shader that reads
    /// a binding the layout lacks is a validation error and may crash the driver.
    fn check_shader(&self, name: &str, stage: vk::ShaderStageFlags, spirv: &[u32]) -> Result<()> {
        let Some(used) = super::reflect::descriptors(spirv) else {
            return Err(Error::invalid("shader", format!("`{name}` is not well-formed SPIR-V")));
        };
        for u in used {
            let found = self
                .inner
                .set_layouts
                .get(u.set as usize)
                .and_then(|l| l.bindings().iter().find(|b| b.binding == u.binding));
            let fault = match found {
                None => "which the pipeline layout does not have".to_string(),
                Some(b) if b.kind != u.kind => format!("which the pipeline layout has as {:?}", b.kind),
                Some(b) if !b.stages.contains(stage) => {
                    format!("which the pipeline layout gives only to {:?}", b.stages)
                }
                Some(_) => continue,
            };
            let msg = format!(
                "`{name}` reads set {} binding {} ({:?}), {fault}: an edited shader's bindings must match bindings.glsl",
                u.set, u.binding, u.kind
            );
            return Err(Error::invalid("shader", msg));
        }
        Ok(())
    }
}

impl Drop for PipelineLayoutInner {
    fn drop(&mut self) {
        self.shared.retire(Garbage::PipelineLayout(self.raw));
    }
}

/// A pipeline layout: set layouts by set number, and at most one push-constant range (at
/// offset 0). Clones share it.
#[derive(Clone)]
pub(crate) struct PipelineLayout {
    inner: Arc<PipelineLayoutInner>,
}

impl PipelineLayout {
    pub(super) fn raw(&self) -> vk::PipelineLayout {
        self.inner.raw
    }

    /// The set layout of set `index`.
    pub(super) fn set_layout(&self, index: u32) -> Option<vk::DescriptorSetLayout> {
        self.inner.sets.get(index as usize).copied()
    }

    /// Number of sets.
    pub(super) fn set_count(&self) -> u32 {
        self.inner.sets.len() as u32
    }

    /// The push-constant range, if any.
    pub(super) fn push_range(&self) -> Option<(vk::ShaderStageFlags, u32)> {
        self.inner.push
    }
}

/// A graphics pipeline, its layout and the vertex streams it reads.
pub(crate) struct Pipeline {
    shared: Arc<Shared>,
    raw: vk::Pipeline,
    layout: PipelineLayout,
    streams: Vec<VertexStream>,
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        self.shared.retire(Garbage::Pipeline(self.raw));
    }
}

impl Pipeline {
    pub(super) fn raw(&self) -> vk::Pipeline {
        self.raw
    }

    /// Its layout.
    pub(super) fn layout(&self) -> &PipelineLayout {
        &self.layout
    }

    /// The streams its vertex shader reads.
    pub fn streams(&self) -> &[VertexStream] {
        &self.streams
    }
}

/// A `VkPipelineCache` loaded from a file and written back (atomically) when dropped, if a
/// pipeline was created through it.
pub(crate) struct PipelineCache {
    shared: Arc<Shared>,
    raw: vk::PipelineCache,
    path: Option<PathBuf>,
    /// Whether a pipeline was created since loading (otherwise the file is already current).
    used: std::sync::atomic::AtomicBool,
    /// The hash of the file's contents when loaded: a cache that learned nothing new is not
    /// written again.
    loaded: u64,
}

impl PipelineCache {
    /// Loads `path` if it exists. A blob from another driver or device is ignored by the
    /// driver (the header carries vendor, device and cache UUID); a truncated or damaged one
    /// is ignored here (the file is sealed with a checksum, `cache::write_sealed`), since
    /// what follows the header is the driver's own data, which it may trust.
    pub fn new(ctx: &Context, path: Option<PathBuf>) -> Result<Self> {
        let data = path.as_ref().and_then(|p| crate::cache::read_sealed(p)).unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        let d = ctx.device();
        // SAFETY: initial data is either empty or a blob the driver validates by its header.
        let raw = match unsafe { d.create_pipeline_cache(&info, None) } {
            Ok(c) => c,
            // SAFETY: an empty cache.
            Err(_) => unsafe { d.create_pipeline_cache(&vk::PipelineCacheCreateInfo::default(), None) }
                .map_err(vk_err("vkCreatePipelineCache"))?,
        };
        ctx.set_name(raw, "lamina pipeline cache");
        let loaded = crate::cache::ContentHash::default().add(&data).finish();
        Ok(Self { shared: ctx.shared.clone(), raw, path, used: Default::default(), loaded })
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        let d = &self.shared.device;
        let used = self.used.load(std::sync::atomic::Ordering::Relaxed);
        if let Some(path) = self.path.as_ref().filter(|_| used) {
            // SAFETY: the cache is live; `&mut self` means no pipeline creation uses it now.
            let data = unsafe { d.get_pipeline_cache_data(self.raw) }
                .ok()
                .filter(|data| crate::cache::ContentHash::default().add(data).finish() != self.loaded);
            if let Some(data) = data {
                crate::cache::write_sealed(path, &data);
            }
        }
        // SAFETY: pipeline caches are used only during pipeline creation, never by the GPU.
        unsafe { d.destroy_pipeline_cache(self.raw, None) };
    }
}

/// A shader module destroyed when it goes out of scope (right after pipeline creation).
struct ShaderModule<'a> {
    device: &'a ash::Device,
    raw: vk::ShaderModule,
}

impl Drop for ShaderModule<'_> {
    fn drop(&mut self) {
        // SAFETY: modules are needed only while the pipeline is created.
        unsafe { self.device.destroy_shader_module(self.raw, None) };
    }
}

impl Context {
    fn shader_module(&self, name: &str, spirv: &[u32]) -> Result<ShaderModule<'_>> {
        if spirv.first() != Some(&0x0723_0203) {
            return Err(Error::invalid("shader", format!("`{name}` is not SPIR-V")));
        }
        let info = vk::ShaderModuleCreateInfo::default().code(spirv);
        // SAFETY: `spirv` starts with the SPIR-V magic; it is shaderc output for Vulkan 1.3.
        let raw = unsafe { self.device().create_shader_module(&info, None) }.map_err(vk_err("vkCreateShaderModule"))?;
        self.set_name(raw, name);
        Ok(ShaderModule { device: self.device(), raw })
    }

    /// Creates a pipeline layout from set layouts (set `i` = `sets[i]`).
    pub fn create_pipeline_layout(&self, name: &str, sets: &[&SetLayout]) -> Result<PipelineLayout> {
        self.create_pipeline_layout_with_push(name, sets, None)
    }

    /// Creates a pipeline layout from set layouts and a push-constant range of `bytes` bytes
    /// read by `stages` (at most 128 bytes: the minimum every device offers).
    pub fn create_pipeline_layout_with_push(
        &self,
        name: &str,
        sets: &[&SetLayout],
        push: Option<(vk::ShaderStageFlags, u32)>,
    ) -> Result<PipelineLayout> {
        let raws: Vec<_> = sets.iter().map(|s| s.raw()).collect();
        if let Some((_, bytes)) = push {
            assert!(bytes > 0 && bytes <= 128 && bytes % 4 == 0, "push-constant range of {bytes} bytes");
        }
        let ranges: Vec<_> =
            push.iter().map(|&(stages, size)| vk::PushConstantRange { stage_flags: stages, offset: 0, size }).collect();
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&raws).push_constant_ranges(&ranges);
        // SAFETY: the set layouts are live.
        let raw =
            unsafe { self.device().create_pipeline_layout(&info, None) }.map_err(vk_err("vkCreatePipelineLayout"))?;
        self.set_name(raw, name);
        let inner = PipelineLayoutInner {
            shared: self.shared.clone(),
            raw,
            sets: raws,
            push,
            set_layouts: sets.iter().map(|s| (*s).clone()).collect(),
        };
        Ok(PipelineLayout { inner: Arc::new(inner) })
    }

    /// Creates a graphics pipeline for dynamic rendering with reversed-Z depth testing.
    pub fn create_graphics_pipeline(&self, cache: &PipelineCache, desc: &GraphicsPipelineDesc<'_>) -> Result<Pipeline> {
        let checked = [
            Some((vk::ShaderStageFlags::VERTEX, "vs", desc.vertex)),
            desc.tessellation.map(|(c, _)| (vk::ShaderStageFlags::TESSELLATION_CONTROL, "tcs", c)),
            desc.tessellation.map(|(_, e)| (vk::ShaderStageFlags::TESSELLATION_EVALUATION, "tes", e)),
            desc.fragment.map(|f| (vk::ShaderStageFlags::FRAGMENT, "fs", f)),
        ];
        for (stage, what, spirv) in checked.into_iter().flatten() {
            desc.layout.check_shader(&format!("{} {what}", desc.name), stage, spirv)?;
        }
        if let Some(fs) = desc.fragment {
            let (what, before) = match desc.tessellation {
                Some((_, tes)) => ("tes", tes),
                None => ("vs", desc.vertex),
            };
            let (Some(before), Some(inputs)) = (super::reflect::interface(before), super::reflect::interface(fs))
            else {
                return Err(Error::invalid("shader", format!("`{}` is not well-formed SPIR-V", desc.name)));
            };
            if let Some(l) = super::reflect::unwritten_input(&before, &inputs) {
                let msg = format!(
                    "`{} fs` reads input location {l}, which its {what} does not write: an edited shader's inputs \
                     must match the outputs of the stage before it",
                    desc.name
                );
                return Err(Error::invalid("shader", msg));
            }
        }
        let mut modules =
            vec![(vk::ShaderStageFlags::VERTEX, self.shader_module(&format!("{} vs", desc.name), desc.vertex)?)];
        if let Some((tcs, tes)) = desc.tessellation {
            let (c, e) = (vk::ShaderStageFlags::TESSELLATION_CONTROL, vk::ShaderStageFlags::TESSELLATION_EVALUATION);
            modules.push((c, self.shader_module(&format!("{} tcs", desc.name), tcs)?));
            modules.push((e, self.shader_module(&format!("{} tes", desc.name), tes)?));
        }
        if let Some(fs) = desc.fragment {
            modules.push((vk::ShaderStageFlags::FRAGMENT, self.shader_module(&format!("{} fs", desc.name), fs)?));
        }
        let stages: Vec<_> = modules
            .iter()
            .map(|(stage, m)| vk::PipelineShaderStageCreateInfo::default().stage(*stage).module(m.raw).name(c"main"))
            .collect();
        let mut bindings: Vec<vk::VertexInputBindingDescription> = Vec::new();
        let mut attributes = Vec::new();
        for st in desc.streams {
            assert!(
                st.columns == 1 || st.offset + st.columns * VertexStream::COLUMN_BYTES <= st.stride,
                "stream at location {} reads past its element",
                st.location
            );
            match bindings.iter().find(|b| b.binding == st.binding) {
                Some(b) => assert!(
                    b.stride == st.stride && b.input_rate == st.rate,
                    "streams sharing binding {} disagree on stride or rate",
                    st.binding
                ),
                None => bindings.push(
                    vk::VertexInputBindingDescription::default()
                        .binding(st.binding)
                        .stride(st.stride)
                        .input_rate(st.rate),
                ),
            }
            for c in 0..st.columns {
                attributes.push(
                    vk::VertexInputAttributeDescription::default()
                        .location(st.location + c)
                        .binding(st.binding)
                        .format(st.format)
                        .offset(st.offset + c * VertexStream::COLUMN_BYTES),
                );
            }
        }
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let topology = if desc.tessellation.is_some() {
            vk::PrimitiveTopology::PATCH_LIST
        } else {
            vk::PrimitiveTopology::TRIANGLE_LIST
        };
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(topology);
        let tessellation = vk::PipelineTessellationStateCreateInfo::default().patch_control_points(3);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let r = desc.raster;
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(r.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .depth_clamp_enable(r.depth_clamp && self.info().depth_clamp)
            .line_width(1.0);
        let a2c = r.alpha_to_coverage && r.samples > 1 && !r.blend;
        let per_sample = r.sample_shading && r.samples > 1 && self.info().sample_rate_shading;
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::from_raw(r.samples.max(1)))
            .sample_shading_enable(per_sample)
            .min_sample_shading(if per_sample { 1.0 } else { 0.0 })
            .alpha_to_coverage_enable(a2c)
            .alpha_to_one_enable(a2c && self.info().alpha_to_one);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(r.depth_write)
            .depth_compare_op(r.depth_compare);
        let over = vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)
            .blend_enable(r.blend)
            .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD);
        let max = over.color_blend_op(vk::BlendOp::MAX).alpha_blend_op(vk::BlendOp::MAX);
        let last = desc.color_formats.len().saturating_sub(1);
        let blend_attachments: Vec<_> = (0..desc.color_formats.len())
            .map(|i| if r.max_blend_last && i == last && i > 0 { max } else { over })
            .collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR, vk::DynamicState::FRONT_FACE];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(desc.color_formats)
            .depth_attachment_format(desc.depth_format);
        if desc.tessellation.is_some() && !self.info().tessellation {
            return Err(Error::invalid(
                "pipeline",
                format!("`{}` needs tessellation shaders, which the device lacks", desc.name),
            ));
        }
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout.raw())
            .push_next(&mut rendering);
        if desc.tessellation.is_some() {
            info = info.tessellation_state(&tessellation);
        }
        cache.used.store(true, std::sync::atomic::Ordering::Relaxed);
        // SAFETY: every referenced struct lives across the call; modules and layout are live.
        let raw = unsafe { self.device().create_graphics_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, r)| Error::Vk { call: "vkCreateGraphicsPipelines", result: r })?[0];
        self.set_name(raw, desc.name);
        Ok(Pipeline { shared: self.shared.clone(), raw, layout: desc.layout.clone(), streams: desc.streams.to_vec() })
    }
}

/// A compute pipeline and its layout.
pub(crate) struct ComputePipeline {
    shared: Arc<Shared>,
    raw: vk::Pipeline,
    layout: PipelineLayout,
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        self.shared.retire(Garbage::Pipeline(self.raw));
    }
}

impl ComputePipeline {
    pub(super) fn raw(&self) -> vk::Pipeline {
        self.raw
    }

    /// Its layout.
    pub(super) fn layout(&self) -> &PipelineLayout {
        &self.layout
    }
}

impl Context {
    /// Creates a compute pipeline from one compute shader (entry point `main`).
    pub fn create_compute_pipeline(
        &self,
        cache: &PipelineCache,
        name: &str,
        spirv: &[u32],
        layout: &PipelineLayout,
    ) -> Result<ComputePipeline> {
        layout.check_shader(&format!("{name} cs"), vk::ShaderStageFlags::COMPUTE, spirv)?;
        let module = self.shader_module(&format!("{name} cs"), spirv)?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.raw)
            .name(c"main");
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw());
        cache.used.store(true, std::sync::atomic::Ordering::Relaxed);
        // SAFETY: the module and layout are live across the call.
        let raw = unsafe { self.device().create_compute_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, r)| Error::Vk { call: "vkCreateComputePipelines", result: r })?[0];
        self.set_name(raw, name);
        Ok(ComputePipeline { shared: self.shared.clone(), raw, layout: layout.clone() })
    }
}
