//! The frame: which passes run, which shader variant each material needs, per-frame
//! uniforms, and the offscreen target.
//!
//! A render follows one fixed sequence of named steps (after Sascha Willems' examples), so a
//! reader always knows where to look:
//!
//! 1. `prepare_variants` — the variant key of every material, its set-1 layout and samplers
//!    ([`pipelines`]);
//! 2. `load_scene` — validate and upload the scene ([`gpu_scene`]);
//! 3. `prepare_pipelines` — compile (or fetch from cache) only the variants drawn, and the sky
//!    pipeline only when the sky pass runs;
//! 4. `update_uniforms` — camera and lights into set 0; the draw list ([`draws`]: culled,
//!    sorted, instanced) and its transforms;
//! 5. per frame: `record_frame` → `submit_frame` (timestamps around the work) ([`frame`]);
//! 6. `readback` — copy the target to host memory, honouring the row pitch.

pub mod draws;
pub mod frame;
pub mod gpu_scene;
pub mod pipelines;
pub mod shaders;
pub mod stats;
pub mod target;
pub mod uniforms;
pub mod variant;

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use ash::vk;

use self::gpu_scene::{GpuScene, UploadContext};
use self::variant::VariantKey;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::vk::descriptor::SamplerDesc;
use crate::vk::pipeline::PipelineCache;
use crate::vk::shader::ShaderCompiler;
use crate::vk::{Context, ContextDesc};

pub use draws::DrawOptions;
pub use stats::RenderStats;
pub use variant::Shading;

/// How to create a [`Renderer`].
#[derive(Clone, Debug, Default)]
pub struct RendererConfig {
    /// Validation layer on/off; `None`: `LAMINA_VALIDATION`, else on in debug builds.
    pub validation: Option<bool>,
    /// Device name substring; `None`: `LAMINA_DEVICE`, else the best device.
    pub device: Option<String>,
    /// Folder for the SPIR-V and pipeline caches; `None`: the default (see
    /// [`crate::vk::shader::default_cache_dir`]).
    pub cache_dir: Option<PathBuf>,
}

/// Per-render options.
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    /// Target width in pixels.
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
    /// Frames to render and time (medians over them); the last one is read back.
    pub frames: u32,
    /// Untimed frames rendered first (warm-up: driver caches, lazy shader compilation).
    pub warmup: u32,
    /// Specialised variants, the uber-shader, the lecture path or the benchmark floor.
    pub shading: Shading,
    /// Culling, sorting and instancing switches.
    pub draw: DrawOptions,
}

impl RenderOptions {
    /// One frame at `width`×`height` with specialised shaders.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, frames: 1, warmup: 0, shading: Shading::Specialized, draw: DrawOptions::default() }
    }
    /// Sets the timed frame count.
    pub fn frames(mut self, n: u32) -> Self {
        self.frames = n;
        self
    }
    /// Sets the warm-up frame count.
    pub fn warmup(mut self, n: u32) -> Self {
        self.warmup = n;
        self
    }
    /// Sets the shader family.
    pub fn shading(mut self, s: Shading) -> Self {
        self.shading = s;
        self
    }
    /// Sets the draw-list switches.
    pub fn draw(mut self, d: DrawOptions) -> Self {
        self.draw = d;
        self
    }
}

/// A rendered, read-back image with its statistics.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// sRGB-encoded RGBA8, rows top to bottom.
    pub rgba8: Vec<u8>,
    /// Linear RGBA f32 (the shader's exact output), rows top to bottom.
    pub linear: Vec<f32>,
    /// What happened.
    pub stats: RenderStats,
}

/// A pipeline and its layout.
pub(crate) struct VariantPipeline {
    pub layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
}

/// The renderer: owns the Vulkan context, shader and pipeline caches, and the pipelines.
pub struct Renderer {
    pub(crate) shaders: ShaderCompiler,
    pub(crate) pipeline_cache: Option<PipelineCache>,
    pub(crate) frame_layout: vk::DescriptorSetLayout,
    pub(crate) material_layouts: HashMap<VariantKey, vk::DescriptorSetLayout>,
    pub(crate) pipelines: HashMap<VariantKey, VariantPipeline>,
    pub(crate) sky: Option<VariantPipeline>,
    pub(crate) samplers: HashMap<SamplerDesc, vk::Sampler>,
    pub(crate) pipelines_created: u32,
    created_at: Instant,
    pub(crate) first_frame_ms: Option<f64>,
    setup_ms: f64,
    // Declared last so it drops after `Drop::drop` destroyed everything above.
    pub(crate) ctx: Context,
}

/// The most frames (and warm-up frames) one render may ask for: timings are kept per frame.
pub const MAX_FRAMES: u32 = 100_000;

pub(crate) fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Renderer {
    /// Creates the Vulkan context and the caches.
    pub fn new(config: &RendererConfig) -> Result<Self> {
        let created_at = Instant::now();
        let ctx = Context::new(&ContextDesc { validation: config.validation, device: config.device.clone() })?;
        let cache_dir = config.cache_dir.clone().or_else(crate::vk::shader::default_cache_dir);
        let shaders = ShaderCompiler::new(shaders::source(), cache_dir.as_ref().map(|d| d.join("spirv")))?;
        let pipeline_cache = PipelineCache::new(&ctx, cache_dir.map(|d| d.join("pipelines.bin")))?;
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let frame_bindings = [
            (0, vk::DescriptorType::UNIFORM_BUFFER, stages),
            (1, vk::DescriptorType::STORAGE_BUFFER, stages),
            (2, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT),
        ];
        let frame_layout = match ctx.create_set_layout("set 0 layout (frame)", &frame_bindings) {
            Ok(l) => l,
            Err(e) => {
                pipeline_cache.save_and_destroy(&ctx);
                return Err(e);
            }
        };
        let mut renderer = Self {
            shaders,
            pipeline_cache: Some(pipeline_cache),
            frame_layout,
            material_layouts: HashMap::new(),
            pipelines: HashMap::new(),
            sky: None,
            samplers: HashMap::new(),
            pipelines_created: 0,
            created_at,
            first_frame_ms: None,
            setup_ms: 0.0,
            ctx,
        };
        renderer.sampler(gpu_scene::CUBE_SAMPLER)?;
        renderer.setup_ms = ms_since(created_at);
        Ok(renderer)
    }

    /// The Vulkan context (device info, validation counters, allocation report).
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// Renders `scene` offscreen (`opts.warmup` untimed frames, then `opts.frames` timed
    /// ones) and reads back the last frame.
    ///
    /// Every GPU resource of the scene is created for this call and destroyed before it
    /// returns, on success and on error alike.
    pub fn render_offscreen(&mut self, scene: &Scene, opts: &RenderOptions) -> Result<Frame> {
        let max = self.ctx.info().max_image_dimension_2d;
        if opts.width == 0 || opts.height == 0 || opts.width > max || opts.height > max {
            return Err(Error::invalid(
                "size",
                format!("{}x{}; width and height must be in 1..={max}", opts.width, opts.height),
            ));
        }
        if opts.frames == 0 || opts.frames > MAX_FRAMES || opts.warmup > MAX_FRAMES {
            return Err(Error::invalid(
                "frames",
                format!(
                    "{} frames and {} warm-up frames; each must be in 1..={MAX_FRAMES} (warm-up may be 0)",
                    opts.frames, opts.warmup
                ),
            ));
        }
        scene.validate()?;
        let t0 = Instant::now();
        // Steps 1 and 2: prepare_variants, load_scene.
        let keys = self.prepare_variants(scene, opts.shading)?;
        let uc = UploadContext {
            shading: opts.shading,
            frame_layout: self.frame_layout,
            material_layouts: &self.material_layouts,
            samplers: &self.samplers,
        };
        let mut gpu = GpuScene::upload(&self.ctx, scene, &keys, &uc)?;
        let upload_ms = ms_since(t0);
        let result = self.render_uploaded(scene, &mut gpu, opts).map(|mut f| {
            f.stats.phases.upload_ms = upload_ms;
            f
        });
        let idle = self.ctx.wait_idle();
        gpu.destroy(&self.ctx);
        let frame = result?;
        idle?;
        Ok(frame)
    }

    fn render_uploaded(&mut self, scene: &Scene, gpu: &mut GpuScene, opts: &RenderOptions) -> Result<Frame> {
        let t0 = Instant::now();
        let shader_ms_before = self.shaders.stats.time_ms();
        // Step 3: prepare_pipelines.
        let aspect = opts.width as f32 / opts.height as f32;
        let view_proj = scene.camera.projection(aspect) * scene.camera.view();
        let list = draws::build(scene, gpu, &view_proj, opts.draw);
        self.prepare_pipelines(scene, gpu, &list)?;
        let phases = stats::Phases {
            setup_ms: self.setup_ms,
            upload_ms: 0.0,
            pipelines_ms: ms_since(t0),
            shaders_ms: self.shaders.stats.time_ms() - shader_ms_before,
        };
        // Step 4: update_uniforms (camera, lights, the drawn objects' transforms).
        gpu.frame_ubo.write(0, &uniforms::frame_uniforms(scene, aspect))?;
        let transforms: Vec<u8> =
            list.order.iter().flat_map(|&i| uniforms::object_transform(&scene.objects[i].transform)).collect();
        if !transforms.is_empty() {
            gpu.transforms.write(0, &transforms)?;
        }
        // Steps 5 and 6.
        let out = self.run_frames(scene, gpu, &list, opts)?;
        let stats = stats::collect(stats::Inputs {
            ctx: &self.ctx,
            scene,
            gpu,
            list: &list,
            opts,
            times: &out.times,
            linear: &out.linear,
            shaders: &self.shaders,
            pipelines_created: self.pipelines_created,
            first_frame_ms: self.first_frame_ms,
            gpu_bytes: out.gpu_bytes,
            phases,
        });
        Ok(Frame { width: opts.width, height: opts.height, rgba8: out.rgba8, linear: out.linear, stats })
    }

    /// Which passes run for `scene`: the sky pass only when something consumes it.
    pub fn passes(scene: &Scene) -> Vec<&'static str> {
        let mut p = vec!["main"];
        if Self::sky_pass(scene) {
            p.push("sky");
        }
        p
    }

    /// Whether the sky pass runs: the scene shows its environment as the background.
    pub fn sky_pass(scene: &Scene) -> bool {
        scene.sky && scene.environment.is_some()
    }

    pub(crate) fn created_at(&self) -> Instant {
        self.created_at
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.ctx.wait_idle();
        // SAFETY: the device is idle; nothing below is used by a pending command buffer.
        unsafe {
            for p in self.pipelines.drain().map(|(_, p)| p).chain(self.sky.take()) {
                self.ctx.device.destroy_pipeline(p.pipeline, None);
                self.ctx.device.destroy_pipeline_layout(p.layout, None);
            }
            for (_, l) in self.material_layouts.drain() {
                self.ctx.device.destroy_descriptor_set_layout(l, None);
            }
            self.ctx.device.destroy_descriptor_set_layout(self.frame_layout, None);
            for (_, s) in self.samplers.drain() {
                self.ctx.device.destroy_sampler(s, None);
            }
        }
        if let Some(cache) = self.pipeline_cache.take() {
            cache.save_and_destroy(&self.ctx);
        }
    }
}
