//! `lamina bench`: timings reported as ratios measured in one run, medians after warm-up.
//!
//! Two modes. `--sweep KNOB=V1,V2,…` renders one scene once per value, round-robin over
//! `--rounds` rounds (so drift on a noisy machine hits every value alike), and reports each
//! value's median GPU and CPU time and its ratio to the first value. `--compare-uber` does the
//! same for every built-in scene with three shader families — specialised, uber-shader and
//! the floor (same geometry and passes, one texture fetch) — and reports uber/specialised and
//! specialised/floor plus the FLIP difference between the specialised and uber images.

use std::path::PathBuf;

use lamina::metrics::median;
use lamina::scene::{Displacement, Light, MapKind, Parallax, ParallaxMode, Scene, ShadowFilter, builtin};
use lamina::{DrawOptions, Error, Frame, RenderOptions, Renderer, RendererConfig, Shading};
use serde::Serialize;

use crate::SceneArgs;

#[derive(clap::Args)]
pub(crate) struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// KNOB=V1,V2,…  Knobs: shading (specialized|uber|lecture|floor), sort, instancing, cull
    /// (on|off), size (WxH), without (none|diffuse-map|specular-map|normal-map|specular|lights:
    /// the cost of each feature of the general path), uv (plain|transformed), shadow-size (texels),
    /// shadow-filter (none|hardware|pcf3|pcf5|pcf7|poisson) (both render every map every
    /// frame, to time the passes), shadow-reuse (on|off), parallax-mode
    /// (none|offset|steep|occlusion|relief), relief (normal|parallax|displacement: how every
    /// material with a height map shows its relief).
    #[arg(long)]
    sweep: Option<String>,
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
    #[arg(long, default_value_t = 3)]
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
    /// Write a bar chart of GPU time per value (or per scene and family) here.
    #[arg(long)]
    plot: Option<PathBuf>,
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
            // Every parallax material switches to the mode (none: parallax off).
            let mode = if v == "none" { None } else { Some(ParallaxMode::parse(v)?) };
            let mut any = false;
            for m in scene.materials.iter_mut().filter(|m| m.parallax.is_some()) {
                any = true;
                m.parallax = mode.map(|mode| Parallax { mode, ..m.parallax.unwrap_or_default() });
            }
            if !any {
                return Err(Error::invalid("sweep", "parallax-mode: the scene has no parallax material"));
            }
        }
        "relief" => {
            // Every material with a height map shows its relief through a normal map alone,
            // parallax occlusion, or displacement (the same depth in both).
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
                    "unknown knob `{knob}`; known: shading, sort, instancing, cull, size, without, uv, \
                     shadow-size, shadow-filter (or none), shadow-reuse, parallax-mode, relief"
                ),
            ));
        }
    }
    Ok((o, scene))
}

fn measure(r: &mut Renderer, scene: &Scene, opts: &RenderOptions) -> lamina::Result<Frame> {
    r.render_offscreen(scene, opts)
}

fn run_sweep(r: &mut Renderer, args: &BenchArgs, sweep: &str) -> lamina::Result<()> {
    let (knob, values) =
        sweep.split_once('=').ok_or_else(|| Error::invalid("sweep", format!("`{sweep}`: expected KNOB=V1,V2,…")))?;
    let values: Vec<&str> = values.split(',').filter(|v| !v.is_empty()).collect();
    let base = args.scene.load()?;
    let cases: Vec<(RenderOptions, Scene)> =
        values.iter().map(|v| apply_knob(base_opts(args), base.clone(), knob, v)).collect::<lamina::Result<_>>()?;
    let scene = &base;
    let mut gpu = vec![Vec::new(); values.len()];
    let mut cpu = vec![Vec::new(); values.len()];
    let mut draws = vec![0; values.len()];
    let mut record = vec![Vec::new(); values.len()];
    let mut shadow = vec![Vec::new(); values.len()];
    let mut main = vec![Vec::new(); values.len()];
    for _ in 0..args.rounds.max(1) {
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
        }
    }
    let (g0, c0) = (median(&gpu[0]), median(&cpu[0]));
    let rows: Vec<SweepRow> = values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let (g, c) = (median(&gpu[i]), median(&cpu[i]));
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
            }
        })
        .collect();
    println!("{} at {}x{}, {knob} sweep, device {}", scene.name, args.width, args.height, r.device_info().name);
    println!(
        "{:<14} {:>9} {:>9} {:>8} {:>8} {:>10} {:>7} {:>9} {:>9}",
        knob, "gpu_ms", "cpu_ms", "gpu/1st", "cpu/1st", "record_ms", "draws", "shadow_ms", "main_ms"
    );
    for row in &rows {
        println!(
            "{:<14} {:>9.2} {:>9.2} {:>8.3} {:>8.3} {:>10.3} {:>7} {:>9.2} {:>9.2}",
            row.value,
            row.gpu_ms,
            row.cpu_ms,
            row.gpu_ratio,
            row.cpu_ratio,
            row.record_ms,
            row.draws,
            row.shadow_ms,
            row.main_ms
        );
    }
    if let Some(p) = &args.plot {
        plot(p, &rows.iter().map(|r| vec![r.gpu_ms]).collect::<Vec<_>>())?;
    }
    match &args.json {
        Some(p) => crate::write_json(p, &rows),
        None => Ok(()),
    }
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
