//! The frame: which passes run, which shader variant each material needs, per-frame
//! uniforms, and the offscreen target.
//!
//! A render follows one fixed sequence of named steps (after Sascha Willems' examples), so a
//! reader always knows where to look:
//!
//! 1. `load_scene` — validate and upload the scene ([`gpu_scene`]);
//! 2. `prepare_pipelines` — compile (or fetch from cache) only the variants the scene uses;
//! 3. `update_uniforms` — camera and lights into set 0;
//! 4. per frame: `record_frame` → `submit_frame` (timestamps around the work);
//! 5. `readback` — copy the target to host memory, honouring the row pitch.

pub mod gpu_scene;
pub mod shaders;
pub mod stats;
pub mod target;
pub mod uniforms;
pub mod variant;

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use ash::vk;

use self::gpu_scene::GpuScene;
use self::target::{OffscreenTarget, Readback};
use self::variant::VariantKey;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::vk::command::Timestamps;
use crate::vk::descriptor::SamplerDesc;
use crate::vk::pipeline::{GraphicsPipelineDesc, PipelineCache};
use crate::vk::shader::{ShaderCompiler, ShaderDesc};
use crate::vk::{Context, ContextDesc};

pub use stats::RenderStats;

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
    /// Frames to render (timings are medians over them); the last one is read back.
    pub frames: u32,
}

impl RenderOptions {
    /// One frame at `width`×`height`.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height, frames: 1 }
    }
    /// Sets the frame count.
    pub fn frames(mut self, n: u32) -> Self {
        self.frames = n;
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

struct VariantPipeline {
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

/// The renderer: owns the Vulkan context, shader and pipeline caches, and the pipelines.
pub struct Renderer {
    shaders: ShaderCompiler,
    pipeline_cache: Option<PipelineCache>,
    frame_layout: vk::DescriptorSetLayout,
    material_layouts: HashMap<VariantKey, vk::DescriptorSetLayout>,
    pipelines: HashMap<VariantKey, VariantPipeline>,
    sampler: vk::Sampler,
    pipelines_created: u32,
    created_at: Instant,
    first_frame_ms: Option<f64>,
    setup_ms: f64,
    // Declared last so it drops after `Drop::drop` destroyed everything above.
    ctx: Context,
}

impl Renderer {
    /// Creates the Vulkan context and the caches.
    pub fn new(config: &RendererConfig) -> Result<Self> {
        let created_at = Instant::now();
        let ctx = Context::new(&ContextDesc { validation: config.validation, device: config.device.clone() })?;
        let cache_dir = config.cache_dir.clone().or_else(crate::vk::shader::default_cache_dir);
        let shaders = ShaderCompiler::new(shaders::source(), cache_dir.as_ref().map(|d| d.join("spirv")))?;
        let pipeline_cache = PipelineCache::new(&ctx, cache_dir.map(|d| d.join("pipelines.bin")))?;
        let frame_layout = match ctx.create_set_layout(
            "set 0 layout (frame)",
            &[(0, vk::DescriptorType::UNIFORM_BUFFER, vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)],
        ) {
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
            sampler: vk::Sampler::null(),
            pipelines_created: 0,
            created_at,
            first_frame_ms: None,
            setup_ms: 0.0,
            ctx,
        };
        let desc = SamplerDesc { anisotropy: 4, ..Default::default() };
        renderer.sampler = renderer.ctx.create_sampler("default sampler (repeat, trilinear)", &desc)?;
        renderer.setup_ms = ms_since(created_at);
        Ok(renderer)
    }

    /// The Vulkan context (device info, validation counters, allocation report).
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// Renders `scene` offscreen `opts.frames` times and reads back the last frame.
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
        if opts.frames == 0 {
            return Err(Error::invalid("frames", "must be at least 1"));
        }
        // Step 1: load_scene (and the set-1 layouts its variants need).
        let t0 = Instant::now();
        let keys = self.prepare_layouts(scene)?;
        let mut gpu = GpuScene::upload(&self.ctx, scene, self.frame_layout, &self.material_layouts, self.sampler)?;
        let upload_ms = ms_since(t0);
        let result = self.render_uploaded(scene, &mut gpu, &keys, opts).map(|mut f| {
            f.stats.phases.upload_ms = upload_ms;
            f
        });
        let idle = self.ctx.wait_idle();
        gpu.destroy(&self.ctx);
        let frame = result?;
        idle?;
        Ok(frame)
    }

    fn prepare_layouts(&mut self, scene: &Scene) -> Result<Vec<VariantKey>> {
        let mut keys: Vec<VariantKey> =
            scene.materials.iter().map(|m| VariantKey::for_material(m, scene.lights.len())).collect();
        keys.sort();
        keys.dedup();
        for key in &keys {
            if !self.material_layouts.contains_key(key) {
                let layout =
                    self.ctx.create_set_layout(&format!("set 1 layout ({})", key.name()), &key.material_bindings())?;
                self.material_layouts.insert(*key, layout);
            }
        }
        Ok(keys)
    }

    /// Step 2: prepare_pipelines — only for the variants drawn.
    fn prepare_pipelines(&mut self, gpu: &GpuScene) -> Result<()> {
        let mut used: Vec<VariantKey> = gpu.draws.iter().map(|d| gpu.materials[d.material].key).collect();
        used.dedup();
        for key in used {
            if self.pipelines.contains_key(&key) {
                continue;
            }
            let defines = key.defines();
            let vs = self.shaders.compile(&ShaderDesc { file: "main.vert", defines: &defines })?;
            let fs = self.shaders.compile(&ShaderDesc { file: "main.frag", defines: &defines })?;
            let sets = [self.frame_layout, self.material_layouts[&key]];
            let layout = self.ctx.create_pipeline_layout(
                &format!("layout {}", key.name()),
                &sets,
                uniforms::DRAW_CONSTANTS_SIZE as u32,
            )?;
            let cache =
                self.pipeline_cache.as_ref().unwrap_or_else(|| unreachable!("pipeline cache exists until drop"));
            let pipeline = self.ctx.create_graphics_pipeline(
                cache,
                &GraphicsPipelineDesc {
                    name: &key.name(),
                    vertex: &vs,
                    fragment: &fs,
                    streams: &key.streams(),
                    color_formats: &[target::COLOR_FORMAT, target::LINEAR_FORMAT],
                    depth_format: target::DEPTH_FORMAT,
                    cull: vk::CullModeFlags::BACK,
                    layout,
                },
            );
            match pipeline {
                Ok(pipeline) => {
                    self.pipelines_created += 1;
                    self.pipelines.insert(key, VariantPipeline { layout, pipeline });
                }
                Err(e) => {
                    // SAFETY: the layout is unused.
                    unsafe { self.ctx.device.destroy_pipeline_layout(layout, None) };
                    return Err(e);
                }
            }
        }
        Ok(())
    }

    fn render_uploaded(
        &mut self,
        scene: &Scene,
        gpu: &mut GpuScene,
        keys: &[VariantKey],
        opts: &RenderOptions,
    ) -> Result<Frame> {
        let t0 = Instant::now();
        let shader_ms_before = self.shaders.stats.time_ms();
        self.prepare_pipelines(gpu)?;
        let phases = stats::Phases {
            setup_ms: self.setup_ms,
            upload_ms: 0.0,
            pipelines_ms: ms_since(t0),
            shaders_ms: self.shaders.stats.time_ms() - shader_ms_before,
        };
        // Step 3: update_uniforms.
        let aspect = opts.width as f32 / opts.height as f32;
        gpu.frame_ubo.write(0, &uniforms::frame_uniforms(scene, aspect))?;
        let extent = [opts.width, opts.height];
        let target = OffscreenTarget::new(&self.ctx, extent)?;
        let resources = Readback::new(&self.ctx, extent).and_then(|rb| match Timestamps::new(&self.ctx, opts.frames) {
            Ok(ts) => Ok((rb, ts)),
            Err(e) => {
                rb.destroy(&self.ctx);
                Err(e)
            }
        });
        let (readback, timestamps) = match resources {
            Ok(r) => r,
            Err(e) => {
                target.destroy(&self.ctx);
                return Err(e);
            }
        };
        let gpu_bytes = self.ctx.allocation_report().0;
        let result = self.run_frames(scene, gpu, &target, &readback, &timestamps, opts);
        let pixels = result.and_then(|times| readback.read().map(|p| (p, times)));
        let _ = self.ctx.wait_idle();
        timestamps.destroy(&self.ctx);
        readback.destroy(&self.ctx);
        target.destroy(&self.ctx);
        let ((rgba8, linear), times) = pixels?;
        let stats = stats::collect(stats::Inputs {
            ctx: &self.ctx,
            scene,
            gpu,
            keys,
            opts,
            times: &times,
            linear: &linear,
            shaders: &self.shaders,
            pipelines_created: self.pipelines_created,
            first_frame_ms: self.first_frame_ms,
            gpu_bytes,
            phases,
        });
        Ok(Frame { width: opts.width, height: opts.height, rgba8, linear, stats })
    }

    /// Step 4: per frame, record_frame → submit_frame; returns (gpu_ms, cpu_ms) per frame.
    fn run_frames(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        target: &OffscreenTarget,
        readback: &Readback,
        timestamps: &Timestamps,
        opts: &RenderOptions,
    ) -> Result<Vec<(f64, f64)>> {
        let cmd = self.ctx.allocate_command_buffer("frame")?;
        let mut times = Vec::with_capacity(opts.frames as usize);
        let mut result = Ok(());
        for i in 0..opts.frames {
            let t0 = Instant::now();
            result = self.ctx.begin(cmd).and_then(|_| {
                timestamps.begin(&self.ctx, cmd, i);
                self.record_frame(cmd, scene, gpu, target);
                timestamps.end(&self.ctx, cmd, i);
                if i + 1 == opts.frames {
                    // Step 5: readback, recorded after the timed work.
                    readback.record(&self.ctx, cmd, target);
                }
                self.ctx.end_submit_wait(cmd)
            });
            let cpu_ms = t0.elapsed().as_secs_f64() * 1e3;
            if result.is_err() {
                break;
            }
            self.first_frame_ms.get_or_insert_with(|| ms_since(self.created_at));
            match timestamps.read_ms(&self.ctx, i) {
                Ok(gpu_ms) => times.push((gpu_ms, cpu_ms)),
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        if result.is_err() {
            let _ = self.ctx.wait_idle();
        }
        self.ctx.free_command_buffer(cmd);
        result.map(|_| times)
    }

    /// Records the main pass: clear, then every draw, sorted so binds change least.
    fn record_frame(&self, cmd: vk::CommandBuffer, scene: &Scene, gpu: &GpuScene, target: &OffscreenTarget) {
        let d = &self.ctx.device;
        target.begin(&self.ctx, cmd);
        let [w, h] = target.extent;
        let bg = scene.background;
        let (colors, depth) = target.attachments([bg.x, bg.y, bg.z, 1.0]);
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width: w, height: h } };
        let info = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth);
        // Negative viewport height flips Y so +Y is up on screen, as in the lecture's GL
        // convention, keeping counter-clockwise front faces.
        let viewport =
            vk::Viewport { x: 0.0, y: h as f32, width: w as f32, height: -(h as f32), min_depth: 0.0, max_depth: 1.0 };
        // SAFETY: `cmd` is recording; attachments are in attachment layouts (target.begin).
        unsafe {
            d.cmd_begin_rendering(cmd, &info);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[area]);
        }
        let mut bound: (Option<VariantKey>, Option<usize>, Option<usize>) = (None, None, None);
        for draw in &gpu.draws {
            let material = &gpu.materials[draw.material];
            let vp = &self.pipelines[&material.key];
            // SAFETY: all handles are live; sets match the pipeline layout; buffers hold the
            // streams the variant reads.
            unsafe {
                if bound.0 != Some(material.key) {
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, vp.pipeline);
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        vp.layout,
                        0,
                        &[gpu.frame_set],
                        &[],
                    );
                    bound = (Some(material.key), None, None);
                }
                if bound.1 != Some(draw.material) {
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        vp.layout,
                        1,
                        &[material.set],
                        &[],
                    );
                    bound.1 = Some(draw.material);
                }
                let mesh = &gpu.meshes[draw.mesh];
                if bound.2 != Some(draw.mesh) {
                    for s in material.key.streams() {
                        let buf = mesh.streams[s.location as usize].as_ref().map_or(vk::Buffer::null(), |b| b.raw);
                        d.cmd_bind_vertex_buffers(cmd, s.location, &[buf], &[0]);
                    }
                    d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                    bound.2 = Some(draw.mesh);
                }
                let push = uniforms::draw_constants(&draw.transform);
                d.cmd_push_constants(
                    cmd,
                    vp.layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    &push,
                );
                d.cmd_draw_indexed(cmd, mesh.index_count, 1, 0, 0, 0);
            }
        }
        // SAFETY: matches cmd_begin_rendering above.
        unsafe { d.cmd_end_rendering(cmd) };
    }
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.ctx.wait_idle();
        // SAFETY: the device is idle; nothing below is used by a pending command buffer.
        unsafe {
            for (_, p) in self.pipelines.drain() {
                self.ctx.device.destroy_pipeline(p.pipeline, None);
                self.ctx.device.destroy_pipeline_layout(p.layout, None);
            }
            for (_, l) in self.material_layouts.drain() {
                self.ctx.device.destroy_descriptor_set_layout(l, None);
            }
            self.ctx.device.destroy_descriptor_set_layout(self.frame_layout, None);
            self.ctx.device.destroy_sampler(self.sampler, None);
        }
        if let Some(cache) = self.pipeline_cache.take() {
            cache.save_and_destroy(&self.ctx);
        }
    }
}
