//! The frame: which passes run, which shader variant each material needs, per-frame
//! uniforms, frames in flight and the offscreen target.
//!
//! A render follows one fixed sequence of named steps (after Sascha Willems' examples); each
//! is a function of [`Renderer`], called in this order by [`Renderer::render_offscreen`], so a
//! reader can step through them:
//!
//! 1. [`prepare_variants`](Renderer::prepare_variants) — the variant key of every material,
//!    its set-1 layout and samplers ([`pipelines`]);
//! 2. [`load_scene`](Renderer::load_scene) — upload the scene in one submission
//!    ([`gpu_scene`]);
//! 3. [`prepare_pipelines`](Renderer::prepare_pipelines) — the draw list ([`draws`]: culled,
//!    sorted, instanced) and the shadow plan, then compile (or fetch from cache) only the
//!    variants it draws, the shadow passes' pipelines and the sky pipeline only when those
//!    passes run, creating the pipelines in parallel;
//! 4. per frame, [`run_frames`](Renderer::run_frames) ([`frame`]): `update_uniforms` (camera,
//!    lights and the drawn objects' transforms into the frame's own buffers) →
//!    `record_frame` (timestamps around the main pass) → `submit_frame`, two frames in flight;
//! 5. `readback` — recorded after the last frame, copied out honouring the row pitch
//!    ([`target`]).
//!
//! Every resource is owned by a value ([`gpu_scene::GpuScene`], [`frame::FrameRing`],
//! [`target::OffscreenTarget`]) and freed when it drops, after the GPU is done with it; there
//! is no clean-up code to get wrong on an error path.

pub(crate) mod constants;
pub(crate) mod draws;
pub(crate) mod frame;
pub(crate) mod gpu_scene;
pub(crate) mod packing;
pub(crate) mod pipelines;
pub(crate) mod prepared;
pub(crate) mod present;
pub(crate) mod shaders;
pub(crate) mod shadow;
pub(crate) mod stats;
pub(crate) mod target;
pub(crate) mod uniforms;
pub(crate) mod variant;
pub(crate) mod vertex_order;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use self::constants::set0;
use self::draws::DrawList;
use self::gpu_scene::{GpuScene, UploadContext};
use self::target::{Aux, OffscreenTarget, Outputs, Readback};
use self::variant::VariantKey;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::vk::descriptor::{Binding, BindingKind, Sampler, SamplerDesc, SetLayout};
use crate::vk::pipeline::{Pipeline, PipelineCache};
use crate::vk::shader::ShaderCompiler;
use crate::vk::{Context, ContextDesc, DeviceInfo, ValidationCounters};

pub use draws::DrawOptions;
pub use frame::FRAMES_IN_FLIGHT;
pub use prepared::PreparedScene;
pub use present::{Presented, Screenshot, WindowTarget};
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
    /// [`crate::default_cache_dir`]).
    pub cache_dir: Option<PathBuf>,
    /// Enable the surface and swapchain extensions, for
    /// [`Renderer::create_window_target`]. Off, lamina needs no window system at all.
    pub presentation: bool,
    /// Optional device capabilities not to use, as if the device lacked them: a lesser
    /// device's fallbacks, reproduced on this one (`DeviceInfo::restricted` reports them).
    pub restrictions: crate::DeviceRestrictions,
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
    /// Test hook: every fragment of an unblended pipeline (opaque and masked materials, the
    /// sky) in the 4 leftmost pixel columns writes NaN, so a test can prove that
    /// `nonfinite_pixels` counts what the shaders produce. Blended fragments stay finite:
    /// drawn over a NaN, they show that it survives the blend, as it does in the float copy.
    pub debug_inject_nan: bool,
    /// Test hook: the colour of every general-path fragment is the base uv its maps were
    /// read at (after parallax) and the parallax hit's depth below the surface, written
    /// exactly to the float image (`Frame::linear`), to measure parallax against the exact
    /// ray–height-field hit.
    pub debug_parallax_uv: bool,
    /// Test hook: the colour of every general-path fragment is its shading normal (eye
    /// space, after every normal, bump and parallax map), written exactly to the float
    /// image, to measure normal-map encodings on the GPU path.
    pub debug_shading_normal: bool,
    /// Samples per pixel (MSAA): 1 (off) or a count the device offers
    /// (`DeviceInfo::msaa_samples`; lavapipe 1 and 4). Multisampled, alpha-masked
    /// materials use alpha-to-coverage instead of a hard test.
    pub msaa: u32,
    /// Supersampling: with `msaa` > 1, the fragment shader runs once per sample at the
    /// sample's position (sample shading), so textures, alpha tests and highlights are
    /// sampled `msaa` times a pixel, not only the triangles' edges; alpha-masked materials
    /// test each sample's alpha (no alpha-to-coverage). `msaa` times the fragment work.
    /// Needs the device's `sampleRateShading` (`DeviceInfo::sample_rate_shading`); with one
    /// sample it changes nothing.
    pub sample_shading: bool,
    /// Reads the shader's exact linear output back into `Frame::linear` (for an EXR, or a
    /// test of the values). Off, the frame that is read back writes a one-byte flag a pixel
    /// in its place, which is all `nonfinite_pixels` needs: the float copy costs 16 bytes a
    /// pixel to write and to read back. The parallax and shading-normal test hooks turn it
    /// on, since their output is the float image.
    pub float_output: bool,
    /// Supersampling by render scale: 1 (off), 2 or 4. The scene is drawn at this many
    /// times `width` and `height` (with `msaa` samples each drawn pixel, shaded per sample or
    /// not), in linear float, and every `supersample`×`supersample` block of drawn pixels is
    /// averaged into one pixel (exact box filters: blits that halve) before the one rounding
    /// to sRGB8. So a pixel takes `msaa`·`supersample`² samples, beyond the most MSAA the
    /// device offers (lavapipe's 4), for `supersample`² times the fragment work. Maps are
    /// read at the drawn pixels' footprints, so the box filter averages finer mip levels, as
    /// a supersampled reference averages the unfiltered maps. The float copy and the
    /// non-finite flag are averaged the same way (a flagged pixel stays flagged). Needs
    /// linear-filtered blits of the float formats (`DeviceInfo::supersample_blits`).
    pub supersample: u32,
}

impl RenderOptions {
    /// One frame at `width`×`height` with specialised shaders.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            frames: 1,
            warmup: 0,
            shading: Shading::Specialized,
            draw: DrawOptions::default(),
            debug_inject_nan: false,
            debug_parallax_uv: false,
            debug_shading_normal: false,
            msaa: 1,
            sample_shading: false,
            float_output: false,
            supersample: 1,
        }
    }
    /// Sets the supersampling factor (1, 2 or 4).
    pub fn supersample(mut self, factor: u32) -> Self {
        self.supersample = factor;
        self
    }
    /// Sets whether the float image is read back (`Frame::linear`).
    pub fn float_output(mut self, on: bool) -> Self {
        self.float_output = on;
        self
    }
    /// The second output of the frame that is read back: the float copy where the caller
    /// reads it, else the non-finite flag — on a device that lets the flag blend on its own
    /// (`DeviceInfo::independent_blend`), else the float copy, which counts the same.
    pub(crate) fn read_back_aux(&self, info: &crate::vk::DeviceInfo) -> Aux {
        let float = self.float_output || self.debug_parallax_uv || self.debug_shading_normal;
        if float || !info.independent_blend { Aux::Linear } else { Aux::Flag }
    }
    /// Sets the samples per pixel.
    pub fn msaa(mut self, samples: u32) -> Self {
        self.msaa = samples;
        self
    }
    /// Sets whether the fragment shader runs per sample (supersampling, with `msaa` > 1).
    pub fn sample_shading(mut self, on: bool) -> Self {
        self.sample_shading = on;
        self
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
    /// Linear RGBA f32 (the shader's exact output), rows top to bottom. Filled with
    /// `RenderOptions::float_output` (and the test hooks that write the float image); else
    /// empty, except on a device without `independentBlend`, which writes it in place of
    /// the non-finite flag.
    pub linear: Vec<f32>,
    /// What happened.
    pub stats: RenderStats,
}

/// The renderer: owns the Vulkan context, shader and pipeline caches, and the pipelines.
pub struct Renderer {
    pub(crate) shaders: ShaderCompiler,
    pub(crate) pipeline_cache: PipelineCache,
    pub(crate) frame_layout: SetLayout,
    /// Set-1 layouts by the maps they bind (light counts and modes do not change a layout).
    pub(crate) material_layouts: HashMap<u16, SetLayout>,
    pub(crate) pipelines: HashMap<(VariantKey, Outputs), Pipeline>,
    pub(crate) sky: HashMap<Outputs, Pipeline>,
    /// Set-2 layouts by the light slots whose shadow maps they bind.
    pub(crate) shadow_layouts: HashMap<u8, SetLayout>,
    /// Shadow-pass pipelines: opaque casters (`None`) and alpha-tested ones by variant.
    pub(crate) shadow_pipelines: HashMap<Option<VariantKey>, Pipeline>,
    pub(crate) samplers: HashMap<SamplerDesc, Sampler>,
    pub(crate) pipelines_created: u32,
    created_at: Instant,
    pub(crate) first_frame_ms: Option<f64>,
    setup_ms: f64,
    pub(crate) ctx: Context,
}

/// The most frames (and warm-up frames) one render may ask for: timings are kept per frame.
pub const MAX_FRAMES: u32 = 100_000;

pub(crate) fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Set 0, once per frame: the frame uniforms, the object transforms, the environment. With
/// `tessellation` (the device has it) the uniforms are visible to its stages too (displacement).
fn frame_bindings(tessellation: bool) -> [Binding; 2] {
    let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    if tessellation {
        stages |= vk::ShaderStageFlags::TESSELLATION_CONTROL | vk::ShaderStageFlags::TESSELLATION_EVALUATION;
    }
    [
        Binding { binding: set0::FRAME_UNIFORMS, kind: BindingKind::Uniform, stages },
        Binding { binding: set0::ENVIRONMENT, kind: BindingKind::Texture, stages: vk::ShaderStageFlags::FRAGMENT },
    ]
}

impl Renderer {
    /// Creates the Vulkan context and the caches.
    pub fn new(config: &RendererConfig) -> Result<Self> {
        let created_at = Instant::now();
        let ctx = Context::new(&ContextDesc {
            validation: config.validation,
            device: config.device.clone(),
            presentation: config.presentation,
            restrictions: config.restrictions,
        })?;
        let cache_dir = config.cache_dir.clone().or_else(crate::cache::default_cache_dir);
        let shaders = ShaderCompiler::new(shaders::source(), cache_dir.as_ref().map(|d| d.join("spirv")))?;
        // Sealed (`cache::write_sealed`), under a name builds from before the seal do not read.
        let pipeline_cache = PipelineCache::new(&ctx, cache_dir.map(|d| d.join("pipelines.sealed.bin")))?;
        let frame_layout = ctx.create_set_layout("set 0 layout (frame)", &frame_bindings(ctx.info().tessellation))?;
        let mut renderer = Self {
            shaders,
            pipeline_cache,
            frame_layout,
            material_layouts: HashMap::new(),
            pipelines: HashMap::new(),
            sky: HashMap::new(),
            shadow_layouts: HashMap::new(),
            shadow_pipelines: HashMap::new(),
            samplers: HashMap::new(),
            pipelines_created: 0,
            created_at,
            first_frame_ms: None,
            setup_ms: 0.0,
            ctx,
        };
        renderer.sampler(gpu_scene::CUBE_SAMPLER)?;
        renderer.sampler(shadow::SHADOW_SAMPLER)?;
        renderer.setup_ms = ms_since(created_at);
        Ok(renderer)
    }

    /// The chosen device: name, kind, driver, limits.
    pub fn device_info(&self) -> &DeviceInfo {
        self.ctx.info()
    }

    /// Whether the validation layer is on.
    pub fn validation_enabled(&self) -> bool {
        self.ctx.validation_enabled()
    }

    /// The validation layer's message counters since this renderer was created. They are
    /// shared: keep the `Arc` to read what the layer reports while the renderer is torn down
    /// (every Vulkan object still alive at that point is reported as an error).
    pub fn validation(&self) -> &Arc<ValidationCounters> {
        self.ctx.validation()
    }

    /// Bytes and number of GPU allocations alive now. Between renders this is `(0, 0)`.
    pub fn allocation_report(&self) -> (u64, usize) {
        self.ctx.allocation_report()
    }

    /// Renders `scene` offscreen (`opts.warmup` untimed frames, then `opts.frames` timed
    /// ones) and reads back the last frame: [`prepare`](Self::prepare), then one
    /// [`render_prepared`](Self::render_prepared).
    ///
    /// Every GPU resource of the scene is created for this call and freed before it returns,
    /// on success and on error alike.
    pub fn render_offscreen(&mut self, scene: &Scene, opts: &RenderOptions) -> Result<Frame> {
        self.check_options(opts)?;
        let result = self.prepare(scene.clone(), opts.shading).and_then(|mut p| self.render_prepared(&mut p, opts));
        // Everything the render created has been dropped; free it now, so the allocation
        // report is empty between renders.
        let idle = self.ctx.wait_idle();
        let frame = result?;
        idle?;
        Ok(frame)
    }

    fn check_options(&self, opts: &RenderOptions) -> Result<()> {
        let [mx, my] = self.ctx.info().max_render_extent();
        if opts.width == 0 || opts.height == 0 || opts.width > mx || opts.height > my {
            let msg =
                format!("{}x{}; the width must be in 1..={mx} and the height in 1..={my}", opts.width, opts.height);
            return Err(Error::invalid("size", msg));
        }
        if opts.frames == 0 || opts.frames > MAX_FRAMES || opts.warmup > MAX_FRAMES {
            let msg = format!(
                "{} frames and {} warm-up frames; each must be in 1..={MAX_FRAMES} (warm-up may be 0)",
                opts.frames, opts.warmup
            );
            return Err(Error::invalid("frames", msg));
        }
        self.check_msaa(opts.msaa)?;
        self.check_sample_shading(opts.sample_shading && opts.msaa > 1)?;
        let float_copy = opts.read_back_aux(self.ctx.info()) == Aux::Linear;
        self.check_supersample(opts.supersample, [opts.width, opts.height], float_copy)
    }

    /// An error unless `factor` is 1, 2 or 4, the drawn size fits the device and, above 1,
    /// the device filters the blits that average the drawn pixels — with `float_copy` (the
    /// frame read back writes the float copy) also the float copy's.
    pub(crate) fn check_supersample(&self, factor: u32, extent: [u32; 2], float_copy: bool) -> Result<()> {
        let info = self.ctx.info();
        if ![1, 2, 4].contains(&factor) {
            let msg = format!(
                "{factor}; the render scale is 1 (off), 2 or 4 (each halving blit averages 2x2 pixels exactly)"
            );
            return Err(Error::invalid("supersample", msg));
        }
        let max = info.max_render_extent();
        if extent.iter().zip(max).any(|(&v, m)| v.saturating_mul(factor) > m) {
            let msg = format!(
                "{}x{} drawn at {factor}x is {}x{}; {} draws at most {}x{} pixels",
                extent[0],
                extent[1],
                extent[0].saturating_mul(factor),
                extent[1].saturating_mul(factor),
                info.name,
                max[0],
                max[1]
            );
            return Err(Error::invalid("supersample", msg));
        }
        if factor > 1 && !info.supersample_blits {
            let msg = if info.restricted.supersample_blits {
                format!("{}: the supersampling blits are withheld (RendererConfig::restrictions)", info.name)
            } else {
                format!("{} cannot blit its colour formats with linear filtering, which the halvings need", info.name)
            };
            return Err(Error::invalid("supersample", msg));
        }
        if factor > 1 && float_copy && !info.float_copy_blits {
            let why = if info.independent_blend {
                "the float image (--float-out) is read back"
            } else {
                "the frame read back writes the float image (the device lacks independentBlend for the non-finite flag)"
            };
            let msg = format!(
                "{} cannot blit R32G32B32A32_SFLOAT with linear filtering, which halving the float image needs, and {why}",
                info.name
            );
            return Err(Error::invalid("supersample", msg));
        }
        Ok(())
    }

    /// An error naming the device if `on` and it lacks `sampleRateShading`.
    pub(crate) fn check_sample_shading(&self, on: bool) -> Result<()> {
        if on && !self.ctx.info().sample_rate_shading {
            let msg = format!("{} lacks sampleRateShading (the fragment shader per sample)", self.ctx.info().name);
            return Err(Error::invalid("sample shading", msg));
        }
        Ok(())
    }

    /// An error unless the device offers `samples` samples per pixel.
    pub(crate) fn check_msaa(&self, samples: u32) -> Result<()> {
        let offered = &self.ctx.info().msaa_samples;
        if offered.contains(&samples) {
            return Ok(());
        }
        let list: Vec<String> = offered.iter().map(u32::to_string).collect();
        let msg = format!("{samples} samples per pixel; {} offers {}", self.ctx.info().name, list.join(", "));
        Err(Error::invalid("msaa", msg))
    }

    /// Renders a prepared scene as it stands: `opts.warmup` untimed and `opts.frames` timed
    /// frames, the last one read back. The steps of the module docs from step 3 on (steps 1
    /// and 2 ran in `prepare`; the variants are refreshed here, since lights may have changed).
    pub fn render_prepared(&mut self, prepared: &mut PreparedScene, opts: &RenderOptions) -> Result<Frame> {
        self.check_owner(prepared)?;
        self.check_options(opts)?;
        if opts.shading != prepared.shading {
            let msg = format!("the scene was prepared for {:?} shading, not {:?}", prepared.shading, opts.shading);
            return Err(Error::invalid("shading", msg));
        }
        self.refresh_variants(prepared)?;
        let t1 = Instant::now();
        let shader_ms_before = self.shaders.stats.time_ms();
        // Timed frames write the colour target only; the frame read back also the non-finite
        // flag or the float copy.
        let (nan, parallax_uv, shading_normal) =
            (opts.debug_inject_nan, opts.debug_parallax_uv, opts.debug_shading_normal);
        let samples = opts.msaa;
        let aux = opts.read_back_aux(self.ctx.info());
        let (sample_shading, supersample) = (opts.sample_shading, opts.supersample);
        let read_back =
            Outputs { aux, inject_nan: nan, parallax_uv, shading_normal, samples, sample_shading, supersample };
        let timed = Outputs { aux: Aux::None, ..read_back };
        let outputs: &[Outputs] = if opts.frames + opts.warmup > 1 { &[timed, read_back] } else { &[read_back] };
        let (list, plan) = self.prepare_frame(prepared, [opts.width, opts.height], opts.draw, outputs)?;
        let phases = stats::Phases {
            setup_ms: self.setup_ms,
            upload_ms: prepared.upload_ms,
            pipelines_ms: ms_since(t1),
            shaders_ms: self.shaders.stats.time_ms() - shader_ms_before,
        };
        let scene = &prepared.scene;
        let extent = [opts.width, opts.height];
        if prepared.readback.as_ref().is_none_or(|r| r.extent() != extent || r.aux() != aux) {
            prepared.readback = Some(Readback::new(&self.ctx, extent, aux)?);
        }
        let (Some(target), Some(readback)) = (prepared.target.as_ref(), prepared.readback.as_ref()) else {
            return Err(Error::invalid("render", "the offscreen target was not created"));
        };
        let gpu_bytes = self.ctx.allocation_report().0;
        let destination = frame::Destination::Readback(readback);
        let inputs = frame::FrameInputs { scene, gpu: &prepared.gpu, list: &list, plan: &plan, target, destination };
        let mut out = self.run_frames(&inputs, &mut prepared.ring, prepared.shadows.as_mut(), opts)?;
        out.shadow_casters = plan.batches.iter().flatten().flatten().map(|b| b.count).sum();
        let pixels = readback.read()?;
        let stats = self.collect_stats(scene, &prepared.gpu, &list, opts, &out, pixels.nonfinite, gpu_bytes, phases);
        Ok(Frame { width: opts.width, height: opts.height, rgba8: pixels.rgba8, linear: pixels.linear, stats })
    }

    /// What every frame of a prepared scene needs before recording, offscreen or presented:
    /// the draw list for the camera, pipelines for `outputs`, the offscreen target at
    /// `extent` with their sample count (kept while both stay), the shadow plan and its maps.
    pub(crate) fn prepare_frame(
        &mut self,
        prepared: &mut PreparedScene,
        extent: [u32; 2],
        draw: DrawOptions,
        outputs: &[Outputs],
    ) -> Result<(draws::DrawList, shadow::ShadowPlan)> {
        let scene = &prepared.scene;
        let aspect = extent[0] as f32 / extent[1] as f32;
        let view_proj = scene.camera.projection(aspect) * uniforms::view_rotation(scene);
        let list = draws::build(scene, &prepared.gpu, &view_proj, draw);
        let (samples, scale) = outputs.first().map_or((1, 1), |o| (o.samples, o.supersample));
        // At the drawn size: displaced casters tessellate for the pixels the pass draws, so a
        // shadow map kept from a frame at another render scale holds other triangles.
        let plan = shadow::ShadowPlan::new(scene, &prepared.gpu, &list, extent.map(|v| v * scale));
        self.prepare_pipelines(scene, &prepared.gpu, &list, outputs, &plan)?;
        if prepared.outputs != outputs {
            prepared.outputs = outputs.to_vec();
        }
        // The second output the frames need; a target holding another one serves frames
        // that write none (presented ones) as it is.
        let aux = outputs.iter().map(|o| o.aux).max().unwrap_or_default();
        let stale = |t: &OffscreenTarget| {
            t.extent() != extent
                || t.samples() != samples
                || t.supersample() != scale
                || (aux != Aux::None && t.aux() != aux)
        };
        if prepared.target.as_ref().is_none_or(stale) {
            prepared.target = Some(OffscreenTarget::new(&self.ctx, extent, (samples, scale), aux)?);
        }
        if plan.fits.is_empty() {
            prepared.shadows = None;
        } else if prepared.shadows.as_ref().is_none_or(|m| !m.matches(&plan.fits)) {
            let layout = self.shadow_layout(shadow::slot_mask(&plan.fits))?;
            let sampler = &self.samplers[&shadow::SHADOW_SAMPLER];
            prepared.shadows = Some(shadow::ShadowMaps::new(&self.ctx, &plan.fits, &layout, sampler)?);
        }
        Ok((list, plan))
    }

    /// Step 2: validates nothing more (the scene was validated) and uploads it.
    pub(crate) fn load_scene(&self, scene: &Scene, keys: &[VariantKey], shading: Shading) -> Result<GpuScene> {
        let uc = UploadContext { shading, material_layouts: &self.material_layouts, samplers: &self.samplers };
        GpuScene::upload(&self.ctx, scene, keys, &uc)
    }

    #[allow(clippy::too_many_arguments)]
    fn collect_stats(
        &self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        opts: &RenderOptions,
        out: &frame::FramesOut,
        nonfinite: u64,
        gpu_bytes: u64,
        phases: stats::Phases,
    ) -> RenderStats {
        stats::collect(stats::Inputs {
            ctx: &self.ctx,
            scene,
            gpu,
            list,
            opts,
            times: &out.times,
            passes: &out.passes,
            pass_times: &out.pass_times,
            shadow_maps: out.shadow_maps,
            shadow_casters: out.shadow_casters,
            nonfinite,
            shaders: &self.shaders,
            pipelines_created: self.pipelines_created,
            first_frame_ms: self.first_frame_ms,
            gpu_bytes,
            phases,
        })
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
        // Let the GPU finish before the pipelines and caches are retired; the device itself
        // goes when the last object holding it does.
        let _ = self.ctx.wait_idle();
    }
}
