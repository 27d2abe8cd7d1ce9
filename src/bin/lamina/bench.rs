//! `lamina bench`: timings reported as ratios measured in one run, medians after warm-up.
//!
//! Two modes. `--sweep KNOB=V1,V2,…` renders one scene once per value, round-robin over
//! `--rounds` rounds (so drift on a noisy machine hits every value alike), and reports each
//! value's median GPU and CPU time and its ratio to the first value. With `--error` each
//! value's image is also measured against the `truth` reference of the unchanged scene (FLIP
//! mean and 99th percentile, PSNR), the settings no other one beats on both time and error
//! form the Pareto front, and `--plot` draws time against error with the front and the
//! knob's default marked (`plot.rs`). `--compare-uber` does the
//! same for every built-in scene with three shader families — specialised, uber-shader and
//! the floor (same geometry and passes, one texture fetch) — and reports uber/specialised and
//! specialised/floor plus the FLIP difference between the specialised and uber images.

use std::path::PathBuf;

use lamina::metrics::median;
use lamina::scene::{
    ColorSpace, Displacement, Filter, Light, MapKind, NormalFormat, Parallax, ParallaxMode, Scene, ShadowFilter,
    SpecularAa, SrgbStorage, builtin,
};
use lamina::{DrawOptions, Error, Frame, RenderOptions, Renderer, RendererConfig, Shading};
use serde::Serialize;

use crate::SceneArgs;

#[derive(clap::Args)]
pub(crate) struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// KNOB=V1,V2,…  Quality knobs: msaa (1|4|4ss: samples per pixel; 4ss shades each
    /// sample, supersampling; with xS also drawn at S times the size, 4ssx2), supersample (1|2|4: drawn at that many times the size across
    /// and down, averaged down), filter (nearest|linear|
    /// nearest-mipmap-nearest|linear-mipmap-nearest|trilinear|anisotropic: every map;
    /// anisotropic at the scene's anisotropy, 16 where it has none),
    /// anisotropy (1..16: every mipmapped map, anisotropic), lod-bias (levels added to every
    /// mipmapped map's level of detail, -2..2), mipmaps (on|off),
    /// normal-encoding (rgb8|rg8|rg16|oct16|oct24: every normal map converted; also measures
    /// each format's angular error on the GPU path), specular-aa (off|toksvig: every material),
    /// pack-maps (on|off: gloss and grey specular maps in the alpha of diffuse or specular maps),
    /// srgb-storage (auto|srgb8|linear16: how sRGB colour maps are stored), texel-aa (on|off:
    /// the texel edges of nearest-filtered maps anti-aliased by the pixel's coverage).
    /// Other knobs: shading (specialized|uber|lecture|floor), sort, instancing, cull
    /// (on|off), size (WxH), without (none|diffuse-map|specular-map|normal-map|specular|lights:
    /// the cost of each feature of the general path), uv (plain|transformed), shadow-size (texels),
    /// shadow-filter (none|hardware|pcf3|pcf5|pcf7|poisson) (both render every map every
    /// frame, to time the passes), shadow-reuse (on|off), parallax-mode
    /// (none|offset|steep|occlusion|relief), parallax-layers (MIN-MAX: the march's layers
    /// head-on and at grazing angles), parallax-refine (steps after the march), relief (normal|parallax|displacement: how every
    /// material with a height map shows its relief), displacement-edge (pixels: every displaced
    /// material's target tessellated edge length on screen).
    #[arg(long)]
    sweep: Option<String>,
    /// KNOB=V, repeatable: fixed for every setting of the sweep and for its truth reference,
    /// applied before the swept knob (e.g. `--set parallax-mode=occlusion --sweep
    /// parallax-refine=0,1,2,3`, the refinement of one mode).
    #[arg(long = "set", value_name = "KNOB=V")]
    set: Vec<String>,
    /// Specialised vs uber-shader vs floor, for every built-in scene (or --scenes).
    #[arg(long)]
    compare_uber: bool,
    /// Comma-separated built-in scenes for --compare-uber (default: all).
    #[arg(long)]
    scenes: Option<String>,
    /// Timed frames per measurement.
    #[arg(long, default_value_t = 5)]
    frames: u32,
    /// Untimed warm-up frames per measurement.
    #[arg(long, default_value_t = 2)]
    warmup: u32,
    /// Round-robin rounds; the reported figure is the median over rounds of per-round medians.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    rounds: u32,
    /// Width in pixels.
    #[arg(long, default_value_t = 512)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 384)]
    height: u32,
    /// Write the results as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the sweep's rows as CSV here.
    #[arg(long, conflicts_with = "compare_uber")]
    csv: Option<PathBuf>,
    /// Write the sweep's table as Markdown here (time ratio, error, default, front).
    #[arg(long, conflicts_with = "compare_uber")]
    markdown: Option<PathBuf>,
    /// Write a plot here (PNG): with --error, GPU time against FLIP error with the Pareto
    /// front and the default marked; else a bar chart of GPU time per value (or per scene
    /// and family).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Measure each setting's image against the `truth` reference of the scene (rendered
    /// once, at the sweep's size).
    #[arg(long)]
    error: bool,
    /// Samples per pixel of the truth reference.
    #[arg(long, default_value_t = 64)]
    spp: u32,
    /// Use this PNG (at the sweep's size) as the truth reference instead of rendering it.
    #[arg(long)]
    truth: Option<PathBuf>,
    /// Save the truth reference the sweep rendered here (with --error).
    #[arg(long, requires = "error")]
    save_truth: Option<PathBuf>,
}

#[derive(Serialize)]
struct SweepRow {
    value: String,
    gpu_ms: f64,
    cpu_ms: f64,
    gpu_ratio: f64,
    cpu_ratio: f64,
    record_ms: f64,
    draws: u32,
    /// Median GPU ms of the shadow passes of a frame that renders them (0 without).
    shadow_ms: f64,
    /// Median GPU ms of the main pass.
    main_ms: f64,
    /// Against the truth reference (with `--error`).
    #[serde(flatten)]
    error: Option<ErrorFigures>,
    /// The knob's default setting.
    default: bool,
    /// For `normal-encoding`: the format's angular error on the GPU path
    /// (`lamina::accuracy::normal_encoding_error`) and its analytic bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    angle: Option<AngleFigures>,
    /// For the parallax knobs: how far the setting's hits lie from the exact ones on the
    /// analytic height field of `lamina::accuracy::parallax`, the scene's parallax materials
    /// averaged.
    #[serde(skip_serializing_if = "Option::is_none")]
    hit: Option<HitFigures>,
    /// On the Pareto front of GPU time against FLIP mean and 99th percentile (with
    /// `--error`; and the angle or hit error where there is one): no other setting is at
    /// least as fast and as accurate by every measure, and better in one.
    pareto: Option<bool>,
}

/// A normal format's decoded normals against the exact ones, degrees.
#[derive(Serialize, Clone, Copy)]
struct AngleFigures {
    max_deg: f64,
    mean_deg: f64,
    analytic_max_deg: f64,
    texel_bits: u32,
    /// What lamina's texture of it takes on the GPU (`NormalFormat::gpu_bits`).
    gpu_bits: u32,
}

/// A parallax setting's hits against the exact ones over the views 0°–80° pooled, texels.
#[derive(Serialize, Clone, Copy)]
struct HitFigures {
    mean_texels: f64,
    p99_texels: f64,
}

/// One setting's image against the truth reference.
#[derive(Serialize, Clone, Copy)]
pub(crate) struct ErrorFigures {
    pub flip_mean: f32,
    pub flip_p99: f32,
    pub psnr_db: f64,
}

#[derive(Serialize)]
struct UberRow {
    scene: String,
    specialized_ms: f64,
    uber_ms: f64,
    floor_ms: f64,
    uber_over_specialized: f64,
    specialized_over_floor: f64,
    flip_mean_specialized_vs_uber: f32,
    variants: usize,
}

pub(crate) fn run(config: &RendererConfig, args: &BenchArgs) -> lamina::Result<()> {
    crate::check_outputs(&[
        ("--json", args.json.as_deref(), "json"),
        ("--csv", args.csv.as_deref(), "csv"),
        ("--markdown", args.markdown.as_deref(), "md"),
        ("--plot", args.plot.as_deref(), "png"),
        ("--save-truth", args.save_truth.as_deref(), "png"),
    ])?;
    // Timings are taken without the validation layer unless asked for explicitly.
    let mut config = config.clone();
    if std::env::var_os("LAMINA_VALIDATION").is_none() {
        config.validation = Some(false);
    }
    let mut renderer = Renderer::new(&config)?;
    match (&args.sweep, args.compare_uber) {
        (Some(sweep), false) => run_sweep(&mut renderer, args, sweep),
        (None, true) => run_compare_uber(&mut renderer, args),
        _ => Err(Error::invalid("bench", "give exactly one of --sweep KNOB=V1,V2,… or --compare-uber")),
    }
}

fn base_opts(args: &BenchArgs) -> RenderOptions {
    RenderOptions::new(args.width, args.height).frames(args.frames).warmup(args.warmup)
}

fn on_off(knob: &str, v: &str) -> lamina::Result<bool> {
    match v {
        "on" | "true" | "1" => Ok(true),
        "off" | "false" | "0" => Ok(false),
        _ => Err(Error::invalid("sweep", format!("{knob}={v}: expected on or off"))),
    }
}

/// The render options and the scene for `knob=value`. Render knobs change the options;
/// `without` and `uv` change the scene's materials, to measure what each feature of the
/// general path costs (`without=none,diffuse-map,specular-map,normal-map,specular,lights`;
/// `uv=plain,transformed`, the latter giving every map a transform that samples the same
/// texels — an integer offset under repeat — so only the cost of the transform path differs).
fn apply_knob(mut o: RenderOptions, mut scene: Scene, knob: &str, v: &str) -> lamina::Result<(RenderOptions, Scene)> {
    match knob {
        "msaa" => {
            // N samples a pixel; Nss also shades each sample (supersampling); xS draws at S
            // times the size (4ssx2: 16 shaded samples a pixel).
            let bad = || {
                let msg = format!(
                    "msaa={v}: expected a sample count, with `ss` to shade each sample and `xS` to draw at S times the size (4ss, 4ssx2)"
                );
                Error::invalid("sweep", msg)
            };
            // The render scale only where the setting names one (`4ssx2`): `msaa=4` swept
            // beside `supersample=` keeps that knob's factor.
            let (samples, scale) = match v.split_once('x') {
                Some((n, s)) => (n, Some(s.parse().map_err(|_| bad())?)),
                None => (v, None),
            };
            let (n, per_sample) = match samples.strip_suffix("ss") {
                Some(n) => (n, true),
                None => (samples, false),
            };
            o.msaa = n.parse().map_err(|_| bad())?;
            o.sample_shading = per_sample;
            if let Some(scale) = scale {
                o.supersample = scale;
            }
        }
        "supersample" => {
            let bad = || Error::invalid("sweep", format!("supersample={v}: expected a factor, 1, 2 or 4"));
            o.supersample = v.parse().map_err(|_| bad())?;
        }
        "filter" => {
            let filter = match v {
                "nearest" => Filter::Nearest,
                "linear" => Filter::Linear,
                "nearest-mipmap-nearest" => Filter::NearestMipmapNearest,
                "linear-mipmap-nearest" | "bilinear" => Filter::LinearMipmapNearest,
                "trilinear" | "mipmapped" => Filter::Mipmapped,
                "anisotropic" => Filter::Anisotropic,
                _ => {
                    let known =
                        "nearest, linear, nearest-mipmap-nearest, linear-mipmap-nearest, trilinear, anisotropic";
                    return Err(Error::invalid("sweep", format!("filter={v}; known: {known}")));
                }
            };
            scene.set_map_filter(filter);
            if filter == Filter::Anisotropic && scene.anisotropy <= 1 {
                // The scene's own anisotropy, or the scene files' default where it has none.
                scene.anisotropy = 16;
            }
        }
        "anisotropy" => {
            let n: u32 = v.parse().map_err(|_| Error::invalid("sweep", format!("anisotropy={v}: not a number")))?;
            if !(1..=16).contains(&n) {
                return Err(Error::invalid("sweep", format!("anisotropy={v}: must be in 1..16")));
            }
            // Every map that reads mips filters anisotropically up to n (1: trilinear).
            scene.anisotropy = n;
            for map in scene.materials.iter_mut().flat_map(|m| m.maps.iter_mut().flatten()) {
                if map.filter.uses_mips() {
                    map.filter = Filter::Anisotropic;
                }
            }
        }
        "normal-encoding" => {
            let format = NormalFormat::parse(v)?;
            let mut any = false;
            for m in scene.materials.iter_mut() {
                any |= m.map(MapKind::Normal).is_some();
                m.set_normal_format(format)?;
            }
            if !any {
                return Err(Error::invalid("sweep", "normal-encoding: the scene has no tangent-space normal map"));
            }
        }
        "specular-aa" => {
            let aa = SpecularAa::parse(v)?;
            if !scene
                .materials
                .iter()
                .any(|m| m.map(MapKind::Normal).is_some() || m.map(MapKind::ObjectNormal).is_some())
            {
                return Err(Error::invalid("sweep", "specular-aa: the scene has no normal map"));
            }
            scene.set_specular_aa(aa);
        }
        "srgb-storage" => {
            let srgb = |m: &lamina::scene::Material| {
                MapKind::ALL.iter().any(|&k| m.map(k).is_some_and(|t| t.texture.color_space == ColorSpace::Srgb))
            };
            if !scene.materials.iter().any(srgb)
                && scene.environment.as_ref().is_none_or(|e| e.color_space != ColorSpace::Srgb)
            {
                return Err(Error::invalid("sweep", "srgb-storage: the scene has no sRGB colour map"));
            }
            scene.srgb_storage = SrgbStorage::parse(v)?;
        }
        "pack-maps" => {
            let two = |m: &lamina::scene::Material| {
                [MapKind::Diffuse, MapKind::Specular, MapKind::Gloss].iter().filter(|k| m.map(**k).is_some()).count()
                    >= 2
            };
            if !scene.materials.iter().any(two) {
                return Err(Error::invalid(
                    "sweep",
                    "pack-maps: no material has two of a diffuse, a specular and a gloss map",
                ));
            }
            scene.pack_maps = on_off(knob, v)?;
        }
        "texel-aa" => {
            let nearest = |m: &lamina::scene::Material| {
                MapKind::ALL.iter().any(|&k| m.map(k).is_some_and(|t| t.filter == Filter::Nearest))
            };
            if !scene.materials.iter().any(nearest) {
                return Err(Error::invalid("sweep", "texel-aa: no map has filter nearest"));
            }
            scene.texel_aa = on_off(knob, v)?;
        }
        "lod-bias" => {
            let bias: f32 = v.parse().map_err(|_| Error::invalid("sweep", format!("lod-bias={v}: not a number")))?;
            if let Some(fault) = lamina::scene::lod_bias_fault(bias) {
                return Err(Error::invalid("sweep", format!("lod-bias={v}: {fault}")));
            }
            scene.lod_bias = bias;
        }
        "mipmaps" => {
            if !on_off(knob, v)? {
                // Level 0 only, with the same filter within the level.
                for map in scene.materials.iter_mut().flat_map(|m| m.maps.iter_mut().flatten()) {
                    if map.filter.uses_mips() {
                        map.filter = if map.filter.linear_texels() { Filter::Linear } else { Filter::Nearest };
                    }
                }
            }
        }
        "shading" => o.shading = Shading::parse(v)?,
        "sort" => o.draw.sort = on_off(knob, v)?,
        "instancing" => o.draw.instancing = on_off(knob, v)?,
        "cull" => o.draw.cull = on_off(knob, v)?,
        "shadow-reuse" => o.draw.reuse_shadow_maps = on_off(knob, v)?,
        "shadow-size" | "shadow-filter" => {
            // Every frame renders its maps, so the passes are measured (not reused).
            o.draw.reuse_shadow_maps = false;
            let mut any = false;
            for (i, light) in scene.lights.iter_mut().enumerate() {
                let Some(mut s) = light.shadow().copied() else { continue };
                any = true;
                if knob == "shadow-size" {
                    s.size =
                        v.parse().map_err(|_| Error::invalid("sweep", format!("shadow-size={v}: not a number")))?;
                } else if v == "none" {
                    *light = light.with_shadow(None);
                    continue;
                } else {
                    s.filter = ShadowFilter::parse(v)?;
                }
                s.validate(i, matches!(light, Light::Directional { .. }))?;
                *light = light.with_shadow(Some(s));
            }
            if !any {
                return Err(Error::invalid("sweep", format!("{knob}: the scene has no shadow-casting light")));
            }
        }
        "parallax-mode" => {
            // Every parallax material switches to the mode (none: parallax off), with the
            // mode's own refinement unless the material chose its steps.
            let mode = if v == "none" { None } else { Some(ParallaxMode::parse(v)?) };
            let mut any = false;
            for m in scene.materials.iter_mut() {
                let Some(p) = m.parallax else { continue };
                any = true;
                m.parallax = mode.map(|mode| {
                    let refine = if p.refine == p.mode.default_refine() { mode.default_refine() } else { p.refine };
                    Parallax { mode, refine, ..p }
                });
            }
            if !any {
                return Err(Error::invalid("sweep", "parallax-mode: the scene has no parallax material"));
            }
        }
        "parallax-layers" | "parallax-refine" => {
            // Every parallax material's march (MIN-MAX layers, head-on to grazing) or its
            // refinement steps after it; each keeps its mode.
            let mut any = false;
            for p in scene.materials.iter_mut().filter_map(|m| m.parallax.as_mut()) {
                any = true;
                if knob == "parallax-layers" {
                    let (min, max) = v
                        .split_once('-')
                        .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
                        .ok_or_else(|| Error::invalid("sweep", format!("parallax-layers={v}: expected MIN-MAX")))?;
                    (p.min_layers, p.max_layers) = (min, max);
                } else {
                    p.refine =
                        v.parse().map_err(|_| Error::invalid("sweep", format!("parallax-refine={v}: not a number")))?;
                }
                p.validate().map_err(|e| Error::invalid("sweep", format!("{knob}={v}: {e}")))?;
            }
            if !any {
                return Err(Error::invalid("sweep", format!("{knob}: the scene has no parallax material")));
            }
        }
        "relief" => {
            // Every material with a height map shows its relief through a normal map alone,
            // parallax occlusion, or displacement (the same depth in both).
            if !["normal", "parallax", "displacement"].contains(&v) {
                return Err(Error::invalid("sweep", format!("relief={v}; expected normal, parallax or displacement")));
            }
            if !scene.materials.iter().any(|m| m.map(MapKind::Bump).is_some()) {
                return Err(Error::invalid("sweep", format!("{knob}: the scene has no material with a height map")));
            }
            for m in scene.materials.iter_mut().filter(|m| m.map(MapKind::Bump).is_some()) {
                let depth = m.parallax.map(|p| p.scale).or(m.displacement.map(|d| d.scale)).unwrap_or(0.05);
                (m.parallax, m.displacement) = match v {
                    "normal" => (None, None),
                    "parallax" => (Some(Parallax { scale: depth, ..Parallax::default() }), None),
                    "displacement" => (None, Some(Displacement { scale: depth, ..Displacement::default() })),
                    _ => {
                        return Err(Error::invalid(
                            "sweep",
                            format!("relief={v}; expected normal, parallax or displacement"),
                        ));
                    }
                };
                if v == "normal" && m.map(MapKind::Normal).is_some() {
                    m.set_map(MapKind::Bump, None);
                }
            }
        }
        "displacement-edge" => {
            // Every displaced material's target edge length on screen, pixels.
            let edge_px: f32 = v.parse().ok().filter(|e: &f32| e.is_finite() && *e >= 1.0).ok_or_else(|| {
                Error::invalid("sweep", format!("displacement-edge={v}: expected pixels, at least 1"))
            })?;
            let mut any = false;
            for d in scene.materials.iter_mut().filter_map(|m| m.displacement.as_mut()) {
                any = true;
                d.edge_px = edge_px;
            }
            if !any {
                return Err(Error::invalid("sweep", "displacement-edge: the scene has no displaced material"));
            }
        }
        "size" => {
            let (w, h) = v
                .split_once('x')
                .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                .ok_or_else(|| Error::invalid("sweep", format!("size={v}: expected WxH")))?;
            (o.width, o.height) = (w, h);
        }
        "without" => {
            for m in &mut scene.materials {
                match v {
                    "none" => {}
                    "diffuse-map" => m.set_map(MapKind::Diffuse, None),
                    "specular-map" => m.set_map(MapKind::Specular, None),
                    "normal-map" => m.set_map(MapKind::Normal, None),
                    "specular" => {
                        m.set_map(MapKind::Specular, None);
                        m.specular_color = glam::Vec3::ZERO;
                    }
                    "lights" => {}
                    _ => {
                        let known = "none, diffuse-map, specular-map, normal-map, specular, lights";
                        return Err(Error::invalid("sweep", format!("without={v}; known: {known}")));
                    }
                }
            }
            if v == "lights" {
                scene.lights.clear();
            }
        }
        "uv" => match v {
            "plain" => {}
            "transformed" => {
                for map in scene.materials.iter_mut().flat_map(|m| m.maps.iter_mut().flatten()) {
                    map.transform.offset += glam::Vec2::ONE;
                }
            }
            _ => return Err(Error::invalid("sweep", format!("uv={v}; expected plain or transformed"))),
        },
        _ => {
            return Err(Error::invalid(
                "sweep",
                format!(
                    "unknown knob `{knob}`; known: msaa, supersample, filter, anisotropy, lod-bias, mipmaps, normal-encoding, specular-aa, pack-maps, srgb-storage, texel-aa, shading, sort, \
                     instancing, cull, size, without, uv, shadow-size, shadow-filter (or none), \
                     shadow-reuse, parallax-mode, parallax-layers, parallax-refine, relief, displacement-edge"
                ),
            ));
        }
    }
    Ok((o, scene))
}

fn measure(r: &mut Renderer, scene: &Scene, opts: &RenderOptions) -> lamina::Result<Frame> {
    r.render_offscreen(scene, opts)
}

/// Whether `v` is the knob's default: what renders when nobody turns the knob. For the
/// render knobs that is the library's defaults (one sample, trilinear, no anisotropy,
/// mipmaps, rgb8 normal maps, Toksvig specular anti-aliasing, specialised shaders, every draw
/// optimisation on, parallax occlusion); for the shadow knobs, the unchanged `scene`'s own
/// setting (its first shadowed light's map size and filter).
/// Whether `v` is `knob`'s default for `scene` (on a CPU device when `cpu_device`: the
/// sRGB storage's default depends on it).
fn is_default(knob: &str, v: &str, scene: &Scene, cpu_device: bool) -> bool {
    let shadow = scene.lights.iter().find_map(|l| l.shadow().copied());
    match knob {
        "msaa" | "anisotropy" | "supersample" => v == "1",
        "lod-bias" => v.parse().ok() == Some(lamina::scene::DEFAULT_LOD_BIAS),
        "filter" => v == "trilinear" || v == "mipmapped",
        "normal-encoding" => v == "rgb8",
        "specular-aa" => v == "toksvig",
        "mipmaps" | "sort" | "instancing" | "cull" | "shadow-reuse" | "pack-maps" | "texel-aa" => {
            matches!(v, "on" | "true" | "1")
        }
        "srgb-storage" => {
            SrgbStorage::parse(v).ok().map(|s| s.resolve(cpu_device)) == Some(scene.srgb_storage.resolve(cpu_device))
        }
        "shading" => v.starts_with("spec"),
        "without" => v == "none",
        "uv" => v == "plain",
        "shadow-size" => shadow.is_some_and(|s| s.size.to_string() == v),
        "shadow-filter" => shadow.is_some_and(|s| s.filter.name() == v),
        "parallax-mode" => v == Parallax::default().mode.name(),
        "parallax-layers" => {
            let p = Parallax::default();
            v == format!("{}-{}", p.min_layers, p.max_layers)
        }
        // The own steps of the first parallax mode that refines (under `--set
        // parallax-mode=M`, M's).
        "parallax-refine" => {
            let refines = |m: &ParallaxMode| matches!(m, ParallaxMode::Occlusion | ParallaxMode::Relief);
            let mode = scene.materials.iter().filter_map(|m| m.parallax).map(|p| p.mode).find(refines);
            v.parse().ok() == Some(mode.unwrap_or_default().default_refine())
        }
        "displacement-edge" => v.parse::<f32>().ok() == Some(Displacement::default().edge_px),
        _ => false,
    }
}

/// For the parallax knobs, each case's hit error ([`HitFigures`]): every distinct parallax
/// setting of the case's materials measured on the analytic height field (at its depth),
/// their means and 99th percentiles averaged. `None` for other knobs and for a case without
/// parallax.
fn parallax_hits(
    r: &mut Renderer,
    knob: &str,
    cases: &[(RenderOptions, Scene)],
) -> lamina::Result<Vec<Option<HitFigures>>> {
    if !knob.starts_with("parallax-") {
        return Ok(vec![None; cases.len()]);
    }
    let test = lamina::accuracy::parallax::HitTest::new(&lamina::accuracy::parallax::ANGLES_DEG)?;
    cases
        .iter()
        .map(|(_, scene)| {
            // The depth, self-shadowing and clipping do not move the hit the harness measures.
            let mut settings: Vec<Parallax> = Vec::new();
            for p in scene.materials.iter().filter_map(|m| m.parallax) {
                let p = Parallax { scale: Parallax::default().scale, self_shadow: false, clip: false, ..p };
                if !settings.contains(&p) {
                    settings.push(p);
                }
            }
            if settings.is_empty() {
                return Ok(None);
            }
            let (mut mean, mut p99) = (0.0, 0.0);
            for &p in &settings {
                let (_, all) = test.measure(r, p)?;
                mean += all.mean / settings.len() as f64;
                p99 += all.p99 / settings.len() as f64;
            }
            Ok(Some(HitFigures { mean_texels: mean, p99_texels: p99 }))
        })
        .collect()
}

/// For each row of (costs…, error measures…), all lower-is-better, whether no other row is at
/// least as cheap and as accurate by every measure, and strictly better in one. The cost is
/// the GPU time; the measures are FLIP's mean (the average error) and its 99th percentile
/// (the worst artefacts: aliasing, mip bands), so a setting that trades rare, visible faults
/// for a lower mean does not dominate. Normal encodings add their memory (bits a texel on the
/// GPU) and
/// their largest angular error on the GPU path, which an image of one scene barely shows;
/// parallax settings their mean hit error, which it barely shows either.
fn pareto(points: &[Vec<f64>]) -> Vec<bool> {
    let dominates = |a: &Vec<f64>, b: &Vec<f64>| a.iter().zip(b).all(|(x, y)| x <= y) && a != b;
    points.iter().map(|p| !points.iter().any(|q| dominates(q, p))).collect()
}

fn run_sweep(r: &mut Renderer, args: &BenchArgs, sweep: &str) -> lamina::Result<()> {
    let (knob, values) =
        sweep.split_once('=').ok_or_else(|| Error::invalid("sweep", format!("`{sweep}`: expected KNOB=V1,V2,…")))?;
    let values: Vec<&str> = values.split(',').filter(|v| !v.is_empty()).collect();
    if values.is_empty() {
        return Err(Error::invalid("sweep", format!("`{sweep}`: no values")));
    }
    // The first value given again: its two positions.
    let again = (1..values.len()).find_map(|j| values[..j].iter().position(|v| *v == values[j]).map(|i| (i, j)));
    if let Some((i, j)) = again {
        let msg = format!("`{sweep}`: {} is given twice (values {} and {})", values[j], i + 1, j + 1);
        return Err(Error::invalid("sweep", msg));
    }
    if args.error && knob == "size" {
        return Err(Error::invalid("sweep", "--error compares images of one size; the size knob changes it"));
    }
    let (mut opts, mut base) = (base_opts(args), args.scene.load()?);
    for set in &args.set {
        let (k, v) = set.split_once('=').ok_or_else(|| Error::invalid("set", format!("`{set}`: expected KNOB=V")))?;
        if k == knob {
            return Err(Error::invalid("set", format!("`{set}`: {knob} is the swept knob")));
        }
        (opts, base) = apply_knob(opts, base, k, v)?;
    }
    let cases: Vec<(RenderOptions, Scene)> =
        values.iter().map(|v| apply_knob(opts, base.clone(), knob, v)).collect::<lamina::Result<_>>()?;
    // The reference first: a bad --truth file fails before minutes of timing.
    let truth = if args.error { Some(truth_image(&base, args)?) } else { None };
    let scene = &base;
    let mut gpu = vec![Vec::new(); values.len()];
    let mut cpu = vec![Vec::new(); values.len()];
    let mut draws = vec![0; values.len()];
    let mut record = vec![Vec::new(); values.len()];
    let mut shadow = vec![Vec::new(); values.len()];
    let mut main = vec![Vec::new(); values.len()];
    let mut images: Vec<Option<Vec<u8>>> = vec![None; values.len()];
    let rounds = args.rounds.max(1);
    let bar = indicatif::ProgressBar::new(u64::from(rounds) * values.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("sweep {bar:40} {pos}/{len} renders, {eta} left")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    for _ in 0..rounds {
        for (i, (o, scene)) in cases.iter().enumerate() {
            let f = measure(r, scene, o)?;
            gpu[i].push(f.stats.gpu_ms);
            cpu[i].push(f.stats.cpu_ms);
            record[i].push(f.stats.record_ms);
            draws[i] = f.stats.draws;
            let passes = &f.stats.pass_ms;
            // (+ 0.0: an empty f64 sum is −0.0.)
            shadow[i].push(passes.iter().filter(|(k, _)| k.starts_with("shadow")).map(|(_, v)| v).sum::<f64>() + 0.0);
            main[i].push(passes.get("main").copied().unwrap_or(0.0));
            images[i] = Some(f.rgba8);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let errors: Vec<Option<ErrorFigures>> = images
        .iter()
        .map(|img| match (&truth, img) {
            (Some(t), Some(img)) => {
                let c = lamina::metrics::compare(t, img, args.width, args.height)?;
                Ok(Some(ErrorFigures { flip_mean: c.flip_mean, flip_p99: c.flip_p99, psnr_db: c.psnr_db }))
            }
            _ => Ok(None),
        })
        .collect::<lamina::Result<_>>()?;
    let medians: Vec<f64> = gpu.iter().map(|g| median(g)).collect();
    let angles: Vec<Option<AngleFigures>> = values
        .iter()
        .map(|v| {
            if knob != "normal-encoding" {
                return Ok(None);
            }
            let f = NormalFormat::parse(v)?;
            let e = lamina::accuracy::normal_encoding_error(r, f)?;
            Ok(Some(AngleFigures {
                max_deg: e.max_deg,
                mean_deg: e.mean_deg,
                analytic_max_deg: f.analytic_max_error_deg(),
                texel_bits: f.texel_bits(),
                gpu_bits: f.gpu_bits(),
            }))
        })
        .collect::<lamina::Result<_>>()?;
    let hits = parallax_hits(r, knob, &cases)?;
    let front = truth.as_ref().map(|_| {
        let points: Vec<Vec<f64>> = medians
            .iter()
            .zip(&errors)
            .zip(&angles)
            .zip(&hits)
            .map(|(((t, e), a), h)| {
                let e = e.map_or([f64::MAX; 2], |e| [f64::from(e.flip_mean), f64::from(e.flip_p99)]);
                let mut p = vec![*t, e[0], e[1]];
                if let Some(a) = a {
                    // The memory the format costs here: a 12-bit octahedral texel holds 24 bits
                    // of information but takes a float texel's 128.
                    p.extend([f64::from(a.gpu_bits), a.max_deg]);
                }
                if hits.iter().any(Option::is_some) {
                    p.push(h.map_or(f64::MAX, |h| h.mean_texels));
                }
                p
            })
            .collect();
        pareto(&points)
    });
    let (g0, c0) = (medians[0], median(&cpu[0]));
    let rows: Vec<SweepRow> = values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let (g, c) = (medians[i], median(&cpu[i]));
            SweepRow {
                value: v.to_string(),
                gpu_ms: g,
                cpu_ms: c,
                gpu_ratio: g / g0,
                cpu_ratio: c / c0,
                record_ms: median(&record[i]),
                draws: draws[i],
                shadow_ms: median(&shadow[i]),
                main_ms: median(&main[i]),
                error: errors[i],
                default: is_default(knob, v, scene, r.device_info().is_cpu()),
                angle: angles[i],
                hit: hits[i],
                pareto: front.as_ref().map(|f| f[i]),
            }
        })
        .collect();
    let fixed = if args.set.is_empty() { String::new() } else { format!(" ({})", args.set.join(", ")) };
    let title = format!(
        "{} at {}x{}, {knob} sweep{fixed}, device {}",
        scene.name,
        args.width,
        args.height,
        r.device_info().name
    );
    println!("{title}");
    print!(
        "{:<14} {:>9} {:>9} {:>8} {:>8} {:>10} {:>7} {:>9} {:>9}",
        knob, "gpu_ms", "cpu_ms", "gpu/1st", "cpu/1st", "record_ms", "draws", "shadow_ms", "main_ms"
    );
    if truth.is_some() {
        print!(" {:>9} {:>9} {:>8} {:>6}", "flip", "flip_p99", "psnr_db", "front");
    }
    println!();
    for row in &rows {
        print!(
            "{:<14} {:>9.2} {:>9.2} {:>8.3} {:>8.3} {:>10.3} {:>7} {:>9.2} {:>9.2}",
            format!("{}{}", row.value, if row.default { "*" } else { "" }),
            row.gpu_ms,
            row.cpu_ms,
            row.gpu_ratio,
            row.cpu_ratio,
            row.record_ms,
            row.draws,
            row.shadow_ms,
            row.main_ms
        );
        if let Some(e) = row.error {
            let on = if row.pareto == Some(true) { "yes" } else { "no" };
            print!(" {:>9.5} {:>9.5} {:>8.2} {on:>6}", e.flip_mean, e.flip_p99, e.psnr_db);
        }
        if let Some(a) = row.angle {
            print!("  angle max {:.4}° mean {:.4}° (bound {:.4}°)", a.max_deg, a.mean_deg, a.analytic_max_deg);
        }
        if let Some(h) = row.hit {
            print!("  hit mean {:.4} p99 {:.4} texels", h.mean_texels, h.p99_texels);
        }
        println!();
    }
    println!("(* the default)");
    if let Some(p) = &args.plot {
        if truth.is_some() {
            // The panels follow the front's measures: FLIP's two, then the knob's own where
            // every setting has it (a parallax sweep's `none` has no hit).
            let (with_angle, with_hit) = (rows.iter().all(|r| r.angle.is_some()), rows.iter().all(|r| r.hit.is_some()));
            let mut panels =
                vec!["FLIP mean against the truth reference", "FLIP 99th percentile against the truth reference"];
            if with_angle {
                panels.push("largest angle of the decoded normals, degrees");
            }
            if with_hit {
                panels.push("mean distance of the hit from the exact one, texels");
            }
            let front_over = if rows.iter().any(|r| r.angle.is_some()) {
                "time, mean, p99, bits on the GPU, angle"
            } else if rows.iter().any(|r| r.hit.is_some()) {
                "time, mean, p99, hit"
            } else {
                "time, mean, p99"
            };
            let points: Vec<crate::plot::Point> = rows
                .iter()
                .filter_map(|r| {
                    r.error.map(|e| {
                        let mut errors = vec![f64::from(e.flip_mean), f64::from(e.flip_p99)];
                        errors.extend(r.angle.filter(|_| with_angle).map(|a| a.max_deg));
                        errors.extend(r.hit.filter(|_| with_hit).map(|h| h.mean_texels));
                        crate::plot::Point {
                            label: r.value.clone(),
                            time_ms: r.gpu_ms,
                            errors,
                            front: r.pareto == Some(true),
                            default: r.default,
                        }
                    })
                })
                .collect();
            let axes = crate::plot::Axes { panels: &panels, front_over };
            crate::plot::time_vs_error(p, &title, &axes, &points)?;
        } else {
            plot(p, &rows.iter().map(|r| vec![r.gpu_ms]).collect::<Vec<_>>())?;
        }
    }
    if let Some(p) = &args.csv {
        write_csv(p, knob, &rows)?;
    }
    if let Some(p) = &args.markdown {
        write_markdown(p, knob, &title, &rows)?;
    }
    match &args.json {
        Some(p) => crate::write_json(p, &rows),
        None => Ok(()),
    }
}

/// The truth reference of `scene` at the sweep's size: `--truth` read back, or rendered
/// (and saved with `--save-truth`).
fn truth_image(scene: &Scene, args: &BenchArgs) -> lamina::Result<Vec<u8>> {
    if let Some(path) = &args.truth {
        let (w, h, rgba8) = lamina::metrics::load_png(path)?;
        if (w, h) != (args.width, args.height) {
            let msg = format!("the reference is {w}x{h}, the sweep renders {}x{}", args.width, args.height);
            return Err(Error::input(path, msg));
        }
        return Ok(rgba8);
    }
    let truth =
        lamina::reference::render_mode(scene, args.width, args.height, lamina::reference::Mode::Truth, args.spp)?;
    if let Some(path) = &args.save_truth {
        lamina::metrics::save_png(path, args.width, args.height, &truth.rgba8)?;
    }
    Ok(truth.rgba8)
}

fn write_csv(path: &std::path::Path, knob: &str, rows: &[SweepRow]) -> lamina::Result<()> {
    let mut out = format!(
        "{knob},gpu_ms,cpu_ms,gpu_ratio,cpu_ratio,record_ms,draws,shadow_ms,main_ms,flip_mean,flip_p99,psnr_db,default,pareto,hit_mean_texels,hit_p99_texels\n"
    );
    for r in rows {
        let (f, p, d) = r.error.map_or((String::new(), String::new(), String::new()), |e| {
            (format!("{:.6}", e.flip_mean), format!("{:.6}", e.flip_p99), format!("{:.3}", e.psnr_db))
        });
        let front = r.pareto.map_or(String::new(), |b| b.to_string());
        let hit = r.hit.map_or(",".to_string(), |h| format!("{:.5},{:.5}", h.mean_texels, h.p99_texels));
        out += &format!(
            "{},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.4},{:.4},{f},{p},{d},{},{front},{hit}\n",
            r.value,
            r.gpu_ms,
            r.cpu_ms,
            r.gpu_ratio,
            r.cpu_ratio,
            r.record_ms,
            r.draws,
            r.shadow_ms,
            r.main_ms,
            r.default
        );
    }
    std::fs::write(path, out).map_err(|e| Error::io(path, e))
}

/// The sweep as a Markdown table: time relative to the default (else the first value) and
/// the error, the default in bold, the front marked.
fn write_markdown(path: &std::path::Path, knob: &str, title: &str, rows: &[SweepRow]) -> lamina::Result<()> {
    let base = rows.iter().find(|r| r.default).unwrap_or(&rows[0]).gpu_ms;
    let base_name = rows.iter().find(|r| r.default).unwrap_or(&rows[0]).value.clone();
    let mut out = format!("{title}; GPU time relative to `{base_name}`.\n\n");
    let with_error = rows.iter().any(|r| r.error.is_some());
    let with_angle = rows.iter().any(|r| r.angle.is_some());
    let with_hit = rows.iter().any(|r| r.hit.is_some());
    out += &format!("| {knob} | GPU ms | time ratio |");
    if with_angle {
        out += " bits a texel | bits on the GPU | angle max ° (GPU) | bound ° | angle mean ° |";
    }
    if with_hit {
        out += " hit mean texels | hit p99 texels |";
    }
    out += if with_error { " FLIP mean | FLIP p99 | PSNR dB | on the front |\n" } else { "\n" };
    let columns = 3 + 4 * usize::from(with_error) + 5 * usize::from(with_angle) + 2 * usize::from(with_hit);
    out += &format!("|{}\n", " --- |".repeat(columns));
    for r in rows {
        let name = if r.default { format!("**{}** (default)", r.value) } else { r.value.clone() };
        out += &format!("| {name} | {:.2} | {:.2} |", r.gpu_ms, r.gpu_ms / base);
        if let Some(a) = r.angle {
            out += &format!(
                " {} | {} | {:.4} | {:.4} | {:.4} |",
                a.texel_bits, a.gpu_bits, a.max_deg, a.analytic_max_deg, a.mean_deg
            );
        }
        if with_hit {
            out +=
                &r.hit.map_or(" – | – |".to_string(), |h| format!(" {:.4} | {:.3} |", h.mean_texels, h.p99_texels));
        }
        if let Some(e) = r.error {
            let front = if r.pareto == Some(true) { "yes" } else { "no" };
            out += &format!(" {:.4} | {:.4} | {:.1} | {front} |", e.flip_mean, e.flip_p99, e.psnr_db);
        }
        out += "\n";
    }
    std::fs::write(path, out).map_err(|e| Error::io(path, e))
}

fn run_compare_uber(r: &mut Renderer, args: &BenchArgs) -> lamina::Result<()> {
    let names: Vec<String> = match &args.scenes {
        Some(s) => s.split(',').map(str::to_string).collect(),
        None => builtin::list().iter().map(|b| b.name.to_string()).collect(),
    };
    let families = [Shading::Specialized, Shading::Uber, Shading::Floor];
    let mut rows = Vec::new();
    println!("device {} at {}x{}; medians of {} rounds", r.device_info().name, args.width, args.height, args.rounds);
    println!(
        "{:<16} {:>8} {:>8} {:>8} {:>10} {:>11} {:>9} {:>4}",
        "scene", "spec_ms", "uber_ms", "floor_ms", "uber/spec", "spec/floor", "flip", "vars"
    );
    for name in &names {
        let scene = builtin::build(name)?;
        let mut ms = [Vec::new(), Vec::new(), Vec::new()];
        let mut images: [Option<Frame>; 2] = [None, None];
        let mut variants = 0;
        for _ in 0..args.rounds.max(1) {
            for (i, s) in families.iter().enumerate() {
                let f = measure(r, &scene, &base_opts(args).shading(*s).draw(DrawOptions::default()))?;
                ms[i].push(f.stats.gpu_ms);
                if i == 0 {
                    variants = f.stats.variants.len();
                }
                if i < 2 {
                    images[i] = Some(f);
                }
            }
        }
        let [Some(a), Some(b)] = &images else { unreachable!("at least one round ran") };
        let flip = lamina::metrics::compare(&a.rgba8, &b.rgba8, a.width, a.height)?.flip_mean;
        let [s, u, f] = [median(&ms[0]), median(&ms[1]), median(&ms[2])];
        let row = UberRow {
            scene: name.clone(),
            specialized_ms: s,
            uber_ms: u,
            floor_ms: f,
            uber_over_specialized: u / s,
            specialized_over_floor: s / f,
            flip_mean_specialized_vs_uber: flip,
            variants,
        };
        println!(
            "{:<16} {:>8.2} {:>8.2} {:>8.2} {:>10.3} {:>11.3} {:>9.5} {:>4}",
            row.scene,
            row.specialized_ms,
            row.uber_ms,
            row.floor_ms,
            row.uber_over_specialized,
            row.specialized_over_floor,
            row.flip_mean_specialized_vs_uber,
            row.variants
        );
        rows.push(row);
    }
    if let Some(p) = &args.plot {
        plot(p, &rows.iter().map(|r| vec![r.specialized_ms, r.uber_ms, r.floor_ms]).collect::<Vec<_>>())?;
    }
    match &args.json {
        Some(p) => crate::write_json(p, &rows),
        None => Ok(()),
    }
}

/// A bar chart: one group per row, one bar per value (blue, orange, gray), heights relative
/// to the largest value. No text: the JSON carries the numbers.
fn plot(path: &std::path::Path, groups: &[Vec<f64>]) -> lamina::Result<()> {
    let (w, h) = (800u32, 400u32);
    let mut img = vec![255u8; (w * h * 4) as usize];
    let max = groups.iter().flatten().copied().fold(f64::MIN_POSITIVE, f64::max);
    let colors = [[31, 119, 180], [255, 127, 14], [127, 127, 127]];
    let slot = w as f64 / groups.len().max(1) as f64;
    for (g, values) in groups.iter().enumerate() {
        let bar = slot * 0.8 / values.len().max(1) as f64;
        for (i, v) in values.iter().enumerate() {
            let x0 = (g as f64 * slot + slot * 0.1 + i as f64 * bar) as u32;
            let top = h - ((v / max) * (h as f64 - 20.0)) as u32;
            for y in top..h {
                for x in x0..(x0 + bar as u32).min(w) {
                    let p = ((y * w + x) * 4) as usize;
                    img[p..p + 3].copy_from_slice(&colors[i % 3]);
                }
            }
        }
    }
    lamina::metrics::save_png(path, w, h, &img)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_front_keeps_what_nothing_beats_on_time_and_both_errors() {
        let rows = [
            vec![1.0, 0.05, 0.30], // fastest: on the front
            vec![2.0, 0.04, 0.20], // on it
            vec![2.5, 0.03, 0.25], // lower mean, worse p99 than the next: on it
            vec![3.0, 0.04, 0.20], // slower than row 1 with the same errors: off
            vec![4.0, 0.05, 0.10], // best p99: on it
            vec![5.0, 0.06, 0.40], // beaten by row 0 on everything: off
        ];
        assert_eq!(super::pareto(&rows), [true, true, true, false, true, false]);
        // Equal points do not dominate each other.
        assert_eq!(super::pareto(&[vec![1.0, 0.1, 0.1], vec![1.0, 0.1, 0.1]]), [true, true]);
        // A further measure (a normal encoding's angle) keeps a setting that FLIP alone
        // would drop: as fast, a hair worse in p99, but 15 times closer in angle.
        let encodings = [vec![1.53, 0.0122, 0.1049, 16.0, 5.30], vec![1.53, 0.0122, 0.1054, 24.0, 0.36]];
        assert_eq!(super::pareto(&encodings), [true, true]);
        assert_eq!(super::pareto(&encodings.map(|e| e[..3].to_vec())), [true, false]);
    }

    #[test]
    fn defaults_are_the_library_s_or_the_scene_s() {
        let scene = lamina::scene::builtin::build("shadow-directional").unwrap();
        let knobs = [
            ("msaa", "1"),
            ("filter", "trilinear"),
            ("anisotropy", "1"),
            ("mipmaps", "on"),
            ("specular-aa", "toksvig"),
            ("lod-bias", "-0.75"),
            ("pack-maps", "on"),
            ("texel-aa", "on"),
            ("srgb-storage", "auto"),
            ("srgb-storage", "linear16"),
        ];
        for (knob, v) in knobs {
            assert!(super::is_default(knob, v, &scene, true), "{knob}={v}");
        }
        assert!(!super::is_default("msaa", "4", &scene, true) && !super::is_default("filter", "nearest", &scene, true));
        // The sRGB storage's default is the device's: 16-bit linear on a CPU device only.
        assert!(!super::is_default("srgb-storage", "srgb8", &scene, true));
        assert!(super::is_default("srgb-storage", "srgb8", &scene, false));
        assert!(!super::is_default("srgb-storage", "linear16", &scene, false));
        let s = scene.lights.iter().find_map(|l| l.shadow().copied()).unwrap();
        assert!(super::is_default("shadow-size", &s.size.to_string(), &scene, true));
        assert!(!super::is_default("shadow-size", &(s.size * 2).to_string(), &scene, true));
        assert!(super::is_default("shadow-filter", s.filter.name(), &scene, true));
        let parallax = lamina::scene::builtin::build("parallax").unwrap();
        assert!(super::is_default("parallax-mode", "occlusion", &parallax, true));
        assert!(!super::is_default("parallax-mode", "offset", &parallax, true));
        assert!(super::is_default("displacement-edge", "8", &parallax, true));
        assert!(!super::is_default("displacement-edge", "4", &parallax, true));
        let p = lamina::scene::Parallax::default();
        assert!(super::is_default("parallax-layers", &format!("{}-{}", p.min_layers, p.max_layers), &parallax, true));
        assert!(!super::is_default("parallax-layers", "1-1", &parallax, true));
        assert!(super::is_default("parallax-refine", &p.refine.to_string(), &parallax, true));
        assert!(!super::is_default("parallax-refine", &(p.refine + 1).to_string(), &parallax, true));
    }

    #[test]
    fn msaa_settings_change_the_render_scale_only_where_they_name_one() {
        let scene = lamina::scene::builtin::build("diffuse").unwrap();
        // As `--set supersample=2 --sweep msaa=…` gives it.
        let o = lamina::RenderOptions::new(64, 48).supersample(2);
        let knob = |v: &str| {
            let (o, _) = super::apply_knob(o, scene.clone(), "msaa", v).unwrap();
            (o.msaa, o.sample_shading, o.supersample)
        };
        assert_eq!(knob("4"), (4, false, 2));
        assert_eq!(knob("4ss"), (4, true, 2));
        assert_eq!(knob("4ssx4"), (4, true, 4));
        assert_eq!(knob("1x1"), (1, false, 1));
    }

    #[test]
    fn the_parallax_knobs_set_every_parallax_material_and_keep_its_mode() {
        let scene = lamina::scene::builtin::build("parallax").unwrap();
        let o = lamina::RenderOptions::new(64, 48);
        let modes: Vec<_> = scene.materials.iter().filter_map(|m| m.parallax).map(|p| p.mode).collect();
        assert_eq!(modes.len(), 4);
        let (_, swept) = super::apply_knob(o, scene.clone(), "parallax-layers", "4-64").unwrap();
        let got: Vec<_> = swept.materials.iter().filter_map(|m| m.parallax).collect();
        assert!(got.iter().all(|p| (p.min_layers, p.max_layers) == (4, 64)));
        assert_eq!(got.iter().map(|p| p.mode).collect::<Vec<_>>(), modes);
        let (_, swept) = super::apply_knob(o, scene.clone(), "parallax-refine", "2").unwrap();
        assert!(swept.materials.iter().filter_map(|m| m.parallax).all(|p| p.refine == 2));
        for (knob, bad) in [("parallax-layers", "8"), ("parallax-layers", "32-8"), ("parallax-refine", "17")] {
            let e = super::apply_knob(o, scene.clone(), knob, bad).unwrap_err();
            assert!(e.to_string().contains(knob), "{e}");
        }
        let flat = lamina::scene::builtin::build("diffuse").unwrap();
        assert!(super::apply_knob(o, flat, "parallax-refine", "2").is_err());
    }

    #[test]
    fn displacement_edge_sets_every_displaced_material_and_refuses_what_it_cannot() {
        let scene = lamina::scene::builtin::build("displacement").unwrap();
        let o = lamina::RenderOptions::new(64, 48);
        let (_, swept) = super::apply_knob(o, scene.clone(), "displacement-edge", "2.5").unwrap();
        let edges: Vec<f32> = swept.materials.iter().filter_map(|m| m.displacement).map(|d| d.edge_px).collect();
        assert_eq!(edges, [2.5]);
        for bad in ["0.5", "nan", "wide"] {
            let e = super::apply_knob(o, scene.clone(), "displacement-edge", bad).unwrap_err();
            assert!(e.to_string().contains("displacement-edge"), "{e}");
        }
        let flat = lamina::scene::builtin::build("parallax").unwrap();
        let e = super::apply_knob(o, flat, "displacement-edge", "4").unwrap_err();
        assert!(e.to_string().contains("no displaced material"), "{e}");
    }
}
