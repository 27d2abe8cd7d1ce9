//! The stats JSON of a render: a contract that tests and benchmarks read (see
//! `docs/ARCHITECTURE.md` for the keys they rely on).

use serde::Serialize;

use super::draws::DrawList;
use super::gpu_scene::GpuScene;
use super::{FRAMES_IN_FLIGHT, RenderOptions};
use crate::metrics::median;
use crate::scene::Scene;
use crate::vk::Context;
use crate::vk::shader::ShaderCompiler;

/// What one render did and cost.
#[derive(Clone, Debug, Serialize)]
pub struct RenderStats {
    /// Scene name.
    pub scene: String,
    /// Device name.
    pub device: String,
    /// Driver name and version.
    pub driver: String,
    /// Target width.
    pub width: u32,
    /// Target height.
    pub height: u32,
    /// Frames rendered.
    pub frames: u32,
    /// Samples per pixel (MSAA; 1 = off).
    pub msaa: u32,
    /// Whether the fragment shader ran per sample (supersampling: `msaa` > 1 with
    /// `RenderOptions::sample_shading`).
    pub sample_shading: bool,
    /// Supersampling factor across and down (`RenderOptions::supersample`; 1: none).
    pub supersample: u32,
    /// Median GPU time per frame (timestamp queries), ms.
    pub gpu_ms: f64,
    /// Median CPU time per frame (waiting for the frame's resources, update, record,
    /// submit), ms.
    pub cpu_ms: f64,
    /// Median CPU time (this thread's, not wall time) to record one frame's command buffer, ms.
    pub record_ms: f64,
    /// Every frame's GPU time, ms.
    pub gpu_ms_all: Vec<f64>,
    /// Validation errors since the renderer was created (counted by the messenger).
    pub validation_errors: u32,
    /// Validation warnings since the renderer was created.
    pub validation_warnings: u32,
    /// Whether the validation layer was on (counts are 0 by construction when off).
    pub validation_enabled: bool,
    /// Passes the frames recorded, in order (from the recording itself).
    pub passes: Vec<String>,
    /// Median GPU time of each pass over the timed frames (timestamps around each pass), ms,
    /// keyed by pass label (`shadow:L<light>[:face|cascade]`, `main`, `sky`).
    pub pass_ms: std::collections::BTreeMap<String, f64>,
    /// Shadow maps rendered over all frames (one per light: all its faces or cascades).
    pub shadow_maps_rendered: u32,
    /// Shadow maps not rendered because neither their light nor a caster changed since the
    /// contents were made.
    pub shadow_maps_reused: u32,
    /// Objects a full render of the shadow maps draws, summed over every layer (a caster
    /// outside a layer's volume is not drawn into it).
    pub shadow_casters_drawn: u32,
    /// How many frames the CPU may run ahead of the GPU.
    pub frames_in_flight: u32,
    /// Variant keys used by this scene.
    pub variants: Vec<String>,
    /// Pixels of the read-back frame whose shader output had a NaN or infinite channel.
    pub nonfinite_pixels: u64,
    /// Input problems the loader found that did not stop the render (`FILE[:LINE]: …`).
    pub warnings: Vec<String>,
    /// Draw calls per frame.
    pub draws: u32,
    /// Objects drawn per frame (instances summed over draws).
    pub objects_drawn: u32,
    /// Objects skipped by frustum culling.
    pub objects_culled: u32,
    /// Shader family (`specialized`, `uber`, `lecture`, `floor`).
    pub shading: String,
    /// How the sRGB colour maps are stored (`srgb8` or `linear16`; see
    /// [`crate::scene::SrgbStorage`]).
    pub srgb_storage: String,
    /// Pipelines this renderer has created so far.
    pub pipelines_created: u32,
    /// shaderc invocations so far (misses of both the memory and the disk cache).
    pub shader_compiles: u32,
    /// SPIR-V disk-cache hits so far.
    pub shader_disk_hits: u32,
    /// From `Renderer::new` to the end of the renderer's first frame, ms.
    pub time_to_first_frame_ms: Option<f64>,
    /// Vertex streams uploaded, by name, summed over meshes (proves stream skipping).
    pub vertex_streams: Vec<String>,
    /// Meshes whose vertices were renumbered for llvmpipe's vertex cache (CPU devices only;
    /// the triangles and their order unchanged).
    pub meshes_renumbered: u32,
    /// Vertex and index data uploaded, MiB.
    pub geometry_mib: f64,
    /// Texels uploaded (maps, packed maps, mip chains, the environment) as the GPU images
    /// hold them, MiB.
    pub texture_mib: f64,
    /// GPU memory allocated through gpu-allocator during the frames, MiB.
    pub gpu_memory_mib: f64,
    /// Peak resident memory of the process so far (VmHWM), MiB; 0 where unavailable.
    pub peak_rss_mib: f64,
    /// Time spent before the frames, by phase.
    pub phases: Phases,
}

/// Where the time before the first frame went, ms.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Phases {
    /// `Renderer::new`: instance, validation layer, device, allocator, caches.
    pub setup_ms: f64,
    /// Scene validation and upload (one batched submission, mips included).
    pub upload_ms: f64,
    /// Pipeline creation for the variants this render needed (0 when all existed).
    pub pipelines_ms: f64,
    /// The part of `pipelines_ms` spent obtaining SPIR-V (shaderc or the caches).
    pub shaders_ms: f64,
}

/// What [`collect`] reads.
pub(crate) struct Inputs<'a> {
    pub ctx: &'a Context,
    pub scene: &'a Scene,
    pub gpu: &'a GpuScene,
    pub list: &'a DrawList,
    pub opts: &'a RenderOptions,
    pub times: &'a [(f64, f64, f64)],
    pub passes: &'a [String],
    pub pass_times: &'a [Vec<(String, f64)>],
    pub shadow_maps: (u32, u32),
    pub shadow_casters: u32,
    /// Pixels of the read-back frame with a NaN or infinite channel.
    pub nonfinite: u64,
    pub shaders: &'a ShaderCompiler,
    pub pipelines_created: u32,
    pub first_frame_ms: Option<f64>,
    pub gpu_bytes: u64,
    pub phases: Phases,
}

/// Peak resident set size from `/proc/self/status`, MiB.
pub fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

/// The distinct variant keys of the drawn batches, sorted.
fn variants(gpu: &GpuScene, list: &DrawList) -> Vec<String> {
    let mut v: Vec<String> =
        list.opaque.iter().chain(&list.blended).map(|b| gpu.materials[b.material].key.name()).collect();
    v.sort();
    v.dedup();
    v
}

/// The median of each pass label's times over the frames that recorded it.
fn pass_medians(frames: &[Vec<(String, f64)>]) -> std::collections::BTreeMap<String, f64> {
    let mut by: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    for (label, ms) in frames.iter().flatten() {
        by.entry(label.clone()).or_default().push(*ms);
    }
    by.into_iter().map(|(k, v)| (k, median(&v))).collect()
}

pub(crate) fn collect(i: Inputs<'_>) -> RenderStats {
    use std::sync::atomic::Ordering::Relaxed;
    let gpu_all: Vec<f64> = i.times.iter().map(|t| t.0).collect();
    let cpu_all: Vec<f64> = i.times.iter().map(|t| t.1).collect();
    let record_all: Vec<f64> = i.times.iter().map(|t| t.2).collect();
    let mut streams: Vec<String> = Vec::new();
    use super::variant::stream;
    let names = [
        ("position", stream::POSITION),
        ("normal", stream::NORMAL),
        ("uv", stream::UV),
        ("tangent", stream::TANGENT),
        ("uv1", stream::UV1),
    ];
    for (name, loc) in names.map(|(n, l)| (n, l as usize)) {
        let n = i.gpu.meshes.iter().filter(|m| i.gpu.pools[m.pool].streams[loc].is_some()).count();
        if n > 0 {
            streams.push(format!("{name}x{n}"));
        }
    }
    let v = i.ctx.validation();
    RenderStats {
        scene: i.scene.name.clone(),
        device: i.ctx.info().name.clone(),
        driver: i.ctx.info().driver.clone(),
        width: i.opts.width,
        height: i.opts.height,
        frames: i.opts.frames,
        msaa: i.opts.msaa,
        sample_shading: i.opts.sample_shading && i.opts.msaa > 1,
        supersample: i.opts.supersample,
        gpu_ms: median(&gpu_all),
        cpu_ms: median(&cpu_all),
        record_ms: median(&record_all),
        gpu_ms_all: gpu_all,
        validation_errors: v.errors(),
        validation_warnings: v.warnings(),
        validation_enabled: i.ctx.validation_enabled(),
        passes: i.passes.to_vec(),
        pass_ms: pass_medians(i.pass_times),
        shadow_maps_rendered: i.shadow_maps.0,
        shadow_maps_reused: i.shadow_maps.1,
        shadow_casters_drawn: i.shadow_casters,
        frames_in_flight: FRAMES_IN_FLIGHT as u32,
        variants: variants(i.gpu, i.list),
        nonfinite_pixels: i.nonfinite,
        warnings: i.scene.warnings.clone(),
        draws: i.list.calls() as u32,
        objects_drawn: i.list.order.len() as u32,
        objects_culled: i.list.culled,
        shading: format!("{:?}", i.opts.shading).to_lowercase(),
        srgb_storage: i.gpu.srgb_storage.name().into(),
        pipelines_created: i.pipelines_created,
        shader_compiles: i.shaders.stats.compiles.load(Relaxed),
        shader_disk_hits: i.shaders.stats.disk_hits.load(Relaxed),
        time_to_first_frame_ms: i.first_frame_ms,
        vertex_streams: streams,
        meshes_renumbered: i.gpu.pools.iter().map(|p| p.renumbered).sum(),
        geometry_mib: i.gpu.geometry_bytes as f64 / (1024.0 * 1024.0),
        texture_mib: i.gpu.texture_bytes as f64 / (1024.0 * 1024.0),
        gpu_memory_mib: i.gpu_bytes as f64 / (1024.0 * 1024.0),
        peak_rss_mib: peak_rss_mib(),
        phases: i.phases,
    }
}
