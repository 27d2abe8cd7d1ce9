//! The `lamina` command-line tool: a thin client of the library's public API (the commands,
//! options and stats keys tests and benchmarks rely on are listed in `docs/ARCHITECTURE.md`).

mod bake;
mod bench;
mod plot;
mod view;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use lamina::scene::obj::{MissingTextures, ObjOptions};
use lamina::scene::projector::ProjectorKind;
use lamina::scene::{Light, Scene, Shadow, ShadowFilter, SpecularAa, builtin, file};
use lamina::{Error, RenderOptions, Renderer, RendererConfig, Shading};

#[derive(Parser)]
#[command(name = "lamina", version, about = "Vulkan renderer for texture-driven surface detail")]
struct Cli {
    /// Pick the Vulkan device whose name contains this (else LAMINA_DEVICE, else the best).
    #[arg(long, global = true)]
    device: Option<String>,
    #[command(subcommand)]
    command: Option<Command>,
}

/// Which scene to draw: a file, or a built-in.
#[derive(clap::Args, Clone)]
pub(crate) struct SceneArgs {
    /// A TOML scene file or an OBJ model (rendered with its MTL materials, a framing camera
    /// and a default light).
    #[arg(long, conflicts_with = "builtin")]
    scene: Option<PathBuf>,
    /// Built-in scene name (`lamina scenes` lists them).
    #[arg(long, default_value = builtin::DEFAULT)]
    builtin: String,
    /// What to do about a texture an MTL or scene file names but that does not exist.
    #[arg(long, value_parser = ["error", "checker"], default_value = "error")]
    missing_textures: String,
    /// Treat every input warning (missing MTL file, text that is not UTF-8, an OBJ without
    /// uvs under a textured material, …) as an error.
    #[arg(long)]
    strict: bool,
    /// For `--scene model.obj`: give every mesh uvs from this projector, fitted to the
    /// model's bounds (for models without `vt`).
    #[arg(long, value_parser = ["planar", "spherical", "cylindrical", "box"])]
    uv_projector: Option<String>,
    /// Shadow-map texels per side for every shadow-casting light (16..=8192). When no light
    /// casts shadows, this (or `--shadow-filter`) makes every light cast them.
    #[arg(long)]
    shadow_size: Option<u32>,
    /// Shadow filter for every shadow-casting light: hardware, pcf3, pcf5, pcf7 or poisson.
    #[arg(long)]
    shadow_filter: Option<String>,
    /// Specular anti-aliasing for every material with a normal map: off or toksvig (the
    /// spread of the normals a mipmapped texel averages widens the highlight).
    #[arg(long)]
    specular_aa: Option<String>,
    /// Level-of-detail bias of every mipmapped map, in levels (-2..=2; else LAMINA_LOD_BIAS,
    /// else the scene's own, -0.75 by default). 0 reads the footprint's own level, as a
    /// renderer without a bias does: the same work, for a side-by-side benchmark.
    #[arg(long, allow_hyphen_values = true)]
    lod_bias: Option<f32>,
    /// Channel packing: a gloss map or a grey specular map rides in the alpha of an opaque
    /// diffuse map (a gloss map: else of the specular map) sampled the same way, so one fetch
    /// reads both (on by default, or the scene file's `[quality] pack_maps`). off keeps
    /// every map in its own texture.
    #[arg(long, value_parser = ["on", "off"])]
    pack_maps: Option<String>,
    /// How sRGB colour maps are stored on the GPU: srgb8 (decoded by the sampler at every
    /// fetch), linear16 (decoded once at upload, twice the memory) or auto (the default, or
    /// the scene file's `[quality] srgb_storage`: linear16 on a CPU device such as lavapipe,
    /// whose sampler decodes in shader code, srgb8 on a GPU).
    #[arg(long, value_parser = ["auto", "srgb8", "linear16"])]
    srgb_storage: Option<String>,
    /// Texel anti-aliasing of maps with `filter = "nearest"`: on (the default, or the scene
    /// file's `[quality] texel_aa`) keeps their crisp texels but blends two across an edge
    /// by the share of the pixel each covers; off is plain nearest, one texel a pixel.
    #[arg(long, value_parser = ["on", "off"])]
    texel_aa: Option<String>,
}

impl SceneArgs {
    pub(crate) fn load(&self) -> lamina::Result<Scene> {
        let opts = ObjOptions {
            missing_textures: if self.missing_textures == "checker" {
                MissingTextures::Checker
            } else {
                MissingTextures::Error
            },
            strict: self.strict,
            uv_projector: self.uv_projector.as_deref().map(ProjectorKind::parse).transpose()?,
        };
        let is_obj = self.scene.as_ref().is_some_and(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")));
        if opts.uv_projector.is_some() && !is_obj {
            return Err(Error::invalid(
                "--uv-projector",
                "applies to `--scene FILE.obj`; in a scene file, set `uv_projector` on the object",
            ));
        }
        let mut scene = match &self.scene {
            Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) => file::scene_from_obj(p, &opts)?,
            Some(p) => file::load_scene(p, &opts)?,
            None => builtin::build(&self.builtin)?,
        };
        self.override_shadows(&mut scene)?;
        if let Some(aa) = &self.specular_aa {
            scene.set_specular_aa(SpecularAa::parse(aa)?);
        }
        if let Some(p) = &self.pack_maps {
            scene.pack_maps = p == "on";
        }
        if let Some(s) = &self.srgb_storage {
            scene.srgb_storage = lamina::scene::SrgbStorage::parse(s)?;
        }
        if let Some(t) = &self.texel_aa {
            scene.texel_aa = t == "on";
        }
        let from_env = || match std::env::var("LAMINA_LOD_BIAS") {
            Ok(v) => v
                .trim()
                .parse::<f32>()
                .map(Some)
                .map_err(|_| Error::invalid("LAMINA_LOD_BIAS", format!("`{v}`: expected a number of levels"))),
            Err(_) => Ok(None),
        };
        let (bias, source) = match self.lod_bias {
            Some(b) => (Some(b), "--lod-bias"),
            None => (from_env()?, "LAMINA_LOD_BIAS"),
        };
        if let Some(bias) = bias {
            if let Some(fault) = lamina::scene::lod_bias_fault(bias) {
                return Err(Error::invalid(source, fault));
            }
            scene.lod_bias = bias;
        }
        Ok(scene)
    }

    /// Applies `--shadow-size` and `--shadow-filter`.
    fn override_shadows(&self, scene: &mut Scene) -> lamina::Result<()> {
        if self.shadow_size.is_none() && self.shadow_filter.is_none() {
            return Ok(());
        }
        let filter = self.shadow_filter.as_deref().map(ShadowFilter::parse).transpose()?;
        let all = scene.lights.iter().all(|l| l.shadow().is_none());
        for (i, light) in scene.lights.iter_mut().enumerate() {
            let Some(mut s) = light.shadow().copied().or(all.then(Shadow::default)) else { continue };
            s.size = self.shadow_size.unwrap_or(s.size);
            s.filter = filter.unwrap_or(s.filter);
            s.validate(i, matches!(light, Light::Directional { .. }))
                .map_err(|e| Error::invalid("--shadow-size", e.to_string()))?;
            *light = light.with_shadow(Some(s));
        }
        Ok(())
    }
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene offscreen to PNG (default: the `showcase` scene at 1024x768).
    Render(RenderArgs),
    /// List the built-in scenes, one per line: name and description.
    Scenes,
    /// Print instance, device, driver, layer and limit information.
    Info {
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compare two PNGs: FLIP mean and 99th percentile, PSNR, max abs error.
    Compare {
        /// Reference image.
        a: PathBuf,
        /// Test image.
        b: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Write the FLIP error map here.
        #[arg(long)]
        diff: Option<PathBuf>,
    },
    /// Render the CPU f64 reference of the same view.
    Reference {
        #[command(flatten)]
        scene: SceneArgs,
        /// Width in pixels.
        #[arg(long, default_value_t = 1024)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 768)]
        height: u32,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// `match`: the GPU's algorithm in f64 (one sample per pixel, the GPU's mip selection),
        /// to isolate precision; `truth`: stratified supersampling of the unfiltered maps.
        #[arg(long, default_value = "truth", value_parser = ["match", "truth"])]
        mode: String,
        /// Samples per pixel for `--mode truth` (a square grid).
        #[arg(long, default_value_t = 64)]
        spp: u32,
    },
    /// Simplify a dense mesh and bake its detail (tangent- and object-space normals, height,
    /// ambient occlusion) into maps for the light mesh; `--demo` runs the lecture's comparison.
    Bake(Box<bake::BakeArgs>),
    /// Benchmarks: a knob sweep on one scene, or specialised vs uber-shader vs floor.
    Bench(bench::BenchArgs),
    /// Open a window and show the scene: orbit (left drag), pan (right drag), zoom (wheel),
    /// M cycles the shading, P writes a screenshot.
    View(view::ViewArgs),
    /// Numerical stability: every shading function on the GPU against its f64 twin, and the
    /// adversarial scenes; prints the table and fails if anything is non-finite or out of
    /// its bound.
    Stress {
        /// Inputs per shading function (1 to 4,194,304).
        #[arg(long, default_value_t = lamina::stress::DEFAULT_INPUTS as u64, value_parser = clap::value_parser!(u64).range(1..=1 << 22))]
        inputs: u64,
        /// Only the shading functions (no scenes).
        #[arg(long, conflicts_with = "scenes_only")]
        functions_only: bool,
        /// Only the adversarial scenes.
        #[arg(long)]
        scenes_only: bool,
        /// Also write the table as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

#[derive(clap::Args)]
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output PNG.
    #[arg(long, default_value = "lamina.png")]
    out: PathBuf,
    /// Width in pixels.
    #[arg(long, default_value_t = 1024)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 768)]
    height: u32,
    /// Frames to render; timings are medians over them.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Untimed warm-up frames before them.
    #[arg(long, default_value_t = 0)]
    warmup: u32,
    /// Shader family: specialized, uber, lecture (the lecture's tangent-space shader) or floor.
    #[arg(long, default_value = "specialized")]
    shading: String,
    /// Shorthand for --shading uber.
    #[arg(long, conflicts_with = "shading")]
    uber: bool,
    /// Write the stats JSON here.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Write the linear float image as OpenEXR here.
    #[arg(long)]
    float_out: Option<PathBuf>,
    /// Samples per pixel (MSAA): 1, or a count the device offers (lavapipe: 4). Alpha-masked
    /// materials then use alpha-to-coverage.
    #[arg(long, default_value_t = 1)]
    msaa: u32,
    /// Supersampling: with --msaa 4, the fragment shader runs once per sample (sample
    /// shading), so textures, alpha tests and highlights are sampled 4 times a pixel, not
    /// only triangle edges; 4 times the fragment work.
    #[arg(long)]
    sample_shading: bool,
    /// Supersampling by render scale: draw at 2 or 4 times the width and height and average
    /// each 2x2 or 4x4 block of drawn pixels into one (with --msaa 4 --sample-shading, 16 or
    /// 64 shaded samples a pixel); 4 or 16 times the fragment work.
    #[arg(long, default_value_t = 1)]
    supersample: u32,
    /// Test hook: unblended fragments in the 4 leftmost pixel columns write NaN (to see
    /// `nonfinite_pixels` count).
    #[arg(long, hide = true)]
    debug_inject_nan: bool,
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let _ = e.print();
            return ExitCode::FAILURE;
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> lamina::Result<()> {
    let config = RendererConfig { device: cli.device, ..Default::default() };
    match cli.command {
        None => render(&config, default_render_args()?),
        Some(Command::Render(args)) => render(&config, args),
        Some(Command::Scenes) => {
            for s in builtin::list() {
                println!("{:<16} {}", s.name, s.description);
            }
            Ok(())
        }
        Some(Command::Info { json }) => info(&config, json),
        Some(Command::Compare { a, b, json, diff }) => compare(&a, &b, json, diff.as_deref()),
        Some(Command::Reference { scene, width, height, out, mode, spp }) => {
            let scene = scene.load()?;
            let mode = lamina::reference::Mode::parse(&mode)?;
            let img = lamina::reference::render_mode(&scene, width, height, mode, spp)?;
            lamina::metrics::save_png(&out, width, height, &img.rgba8)?;
            println!("{}", out.display());
            Ok(())
        }
        Some(Command::Bench(args)) => bench::run(&config, &args),
        Some(Command::Bake(args)) => bake::run(&config, *args),
        Some(Command::View(args)) => view::run(&config, args),
        Some(Command::Stress { inputs, functions_only, scenes_only, json }) => {
            stress(&config, inputs as usize, !scenes_only, !functions_only, json.as_deref())
        }
    }
}

fn stress(
    config: &RendererConfig,
    inputs: usize,
    functions: bool,
    scenes: bool,
    json: Option<&Path>,
) -> lamina::Result<()> {
    let mut renderer = Renderer::new(config)?;
    let d = renderer.device_info();
    println!(
        "device: {} ({}), validation {}",
        d.name,
        d.driver,
        if renderer.validation_enabled() { "on" } else { "off" }
    );
    let start = std::time::Instant::now();
    // The scenes are built first: one that cannot be built fails before the long part.
    let scene_list = if scenes { lamina::stress::scenes::all()? } else { Vec::new() };
    let mut rows = Vec::new();
    if functions {
        rows.extend(lamina::stress::shading_functions(&mut renderer, inputs)?);
    }
    rows.extend(lamina::stress::scenes::run(&mut renderer, &scene_list)?);
    print!("{}", lamina::stress::format_table(&rows));
    let failed = rows.iter().filter(|r| !r.passed()).count();
    println!("{} rows, {failed} failed, {:.1} s", rows.len(), start.elapsed().as_secs_f64());
    if let Some(path) = json {
        write_json(path, &rows)?;
    }
    if failed > 0 {
        return Err(Error::invalid("stress", format!("{failed} of {} rows failed", rows.len())));
    }
    Ok(())
}

/// `lamina` with no subcommand means `lamina render` with every default.
fn default_render_args() -> lamina::Result<RenderArgs> {
    use clap::{Args, FromArgMatches};
    let matches = RenderArgs::augment_args(clap::Command::new("render")).get_matches_from(["render"]);
    RenderArgs::from_arg_matches(&matches).map_err(|e| Error::invalid("arguments", e.to_string()))
}

/// An error unless `path`'s extension, if it has one, is `ext` (a PNG named `.jpg` would
/// still be PNG bytes), unless the paths a command writes are distinct (the last would
/// silently replace the others), and unless each can be written ([`check_writable`]): checked
/// before the command runs, so a long benchmark does not end on an unwritable path.
pub(crate) fn check_outputs(outputs: &[(&'static str, Option<&Path>, &'static str)]) -> lamina::Result<()> {
    for (i, &(flag, path, ext)) in outputs.iter().enumerate() {
        let Some(path) = path else { continue };
        if path.extension().is_some_and(|e| !e.eq_ignore_ascii_case(ext)) {
            return Err(Error::invalid(
                flag,
                format!("{}: lamina writes {ext} here; name a .{ext} file", path.display()),
            ));
        }
        if let Some((other, _, _)) = outputs[..i].iter().find(|(_, p, _)| *p == Some(path)) {
            return Err(Error::invalid(
                flag,
                format!("{} is also {other}: each output needs its own file", path.display()),
            ));
        }
        check_writable(flag, path)?;
    }
    Ok(())
}

/// An error unless a file can be written at `path`: its folder is made (as the writers make
/// it), `path` is not a folder, and a probe file can be created there and is removed again.
fn check_writable(flag: &'static str, path: &Path) -> lamina::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::invalid(flag, format!("{}: {e}", dir.display())))?;
    if path.is_dir() {
        return Err(Error::invalid(flag, format!("{} is a folder; name a file", path.display())));
    }
    let probe = dir.join(format!(".lamina-probe-{}", std::process::id()));
    std::fs::File::create(&probe)
        .map_err(|e| Error::invalid(flag, format!("{}: cannot write in {}: {e}", path.display(), dir.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

fn render(config: &RendererConfig, args: RenderArgs) -> lamina::Result<()> {
    check_outputs(&[
        ("--out", Some(&args.out), "png"),
        ("--float-out", args.float_out.as_deref(), "exr"),
        ("--stats", args.stats.as_deref(), "json"),
    ])?;
    let shading = if args.uber { Shading::Uber } else { Shading::parse(&args.shading)? };
    if args.sample_shading && args.msaa == 1 {
        return Err(Error::invalid("--sample-shading", "shades each of the samples --msaa gives; add --msaa 4"));
    }
    // The device comes up while the scene loads: both take a while, and neither needs the other.
    let (scene, renderer) = std::thread::scope(|s| {
        let device = s.spawn(|| Renderer::new(config));
        let scene = args.scene.load();
        (scene, device.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
    });
    let (scene, mut renderer) = (scene?, renderer?);
    let mut opts = RenderOptions::new(args.width, args.height)
        .frames(args.frames)
        .warmup(args.warmup)
        .shading(shading)
        .msaa(args.msaa)
        .sample_shading(args.sample_shading)
        .supersample(args.supersample)
        .float_output(args.float_out.is_some());
    opts.debug_inject_nan = args.debug_inject_nan;
    let frame = renderer.render_offscreen(&scene, &opts)?;
    // The device is torn down while the PNG is encoded: on lavapipe each takes several
    // milliseconds on one core (joining the driver's threads, unmapping its memory, unloading
    // the drivers; filtering and deflating the image), and nothing after the frame needs the
    // device or the scene.
    std::thread::scope(|s| {
        s.spawn(move || drop((renderer, scene)));
        lamina::metrics::save_png(&args.out, frame.width, frame.height, &frame.rgba8)
    })?;
    if let Some(path) = &args.float_out {
        save_exr(path, frame.width, frame.height, &frame.linear)?;
    }
    if let Some(path) = &args.stats {
        write_json(path, &frame.stats)?;
    }
    let s = &frame.stats;
    if s.validation_errors > 0 || s.validation_warnings > 0 {
        return Err(Error::invalid(
            "render",
            format!(
                "{} validation errors and {} warnings (run with RUST_LOG=warn to see them)",
                s.validation_errors, s.validation_warnings
            ),
        ));
    }
    if s.nonfinite_pixels > 0 {
        log::warn!(
            "{}: {} of {} pixels are not finite (NaN or infinity) before they were stored: the scene's \
             values or an edited shader produce them",
            args.out.display(),
            s.nonfinite_pixels,
            u64::from(frame.width) * u64::from(frame.height)
        );
    }
    println!("{}", args.out.display());
    Ok(())
}

/// Writes `value` as pretty JSON to `path`.
pub(crate) fn write_json(path: &Path, value: &impl serde::Serialize) -> lamina::Result<()> {
    let json =
        serde_json::to_string_pretty(value).map_err(|e| Error::input(path, format!("cannot encode JSON: {e}")))?;
    std::fs::write(path, json + "\n").map_err(|e| Error::io(path, e))
}

fn save_exr(path: &Path, w: u32, h: u32, linear: &[f32]) -> lamina::Result<()> {
    let img = image::Rgba32FImage::from_raw(w, h, linear.to_vec())
        .ok_or_else(|| Error::invalid("float image", format!("{} floats for {w}x{h}", linear.len())))?;
    img.save_with_format(path, image::ImageFormat::OpenExr)
        .map_err(|e| Error::input(path, format!("cannot write EXR: {e}")))
}

fn info(config: &RendererConfig, json: bool) -> lamina::Result<()> {
    let renderer = Renderer::new(config)?;
    let report = serde_json::json!({
        "device": renderer.device_info(),
        "validation_enabled": renderer.validation_enabled(),
        "shader_cache": lamina::default_cache_dir(),
    });
    if json {
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
    } else {
        let d = renderer.device_info();
        println!("device:      {} ({})", d.name, d.kind);
        println!("driver:      {}", d.driver);
        println!("api version: {}", d.api_version);
        println!("validation:  {}", if renderer.validation_enabled() { "on" } else { "off" });
        println!(
            "limits:      max image 2D {}, max anisotropy {}, timestamp period {} ns",
            d.max_image_dimension_2d, d.max_sampler_anisotropy, d.timestamp_period_ns
        );
        let counts: Vec<String> = d.msaa_samples.iter().map(u32::to_string).collect();
        let supersample = match (d.supersample_blits, d.float_copy_blits) {
            (false, _) => "1".to_string(),
            (true, float_copy) => format!(
                "1/2/4 in {:?}{}",
                d.supersample_format,
                if float_copy { "" } else { " (without the float image)" }
            ),
        };
        println!(
            "quality:     msaa {}{}, resolved in {:?}, supersample {supersample}",
            counts.join("/"),
            if d.sample_rate_shading { " (sample shading)" } else { "" },
            d.resolve_format
        );
    }
    Ok(())
}

fn compare(a: &Path, b: &Path, json: bool, diff: Option<&Path>) -> lamina::Result<()> {
    if let Some(d) = diff {
        let same = |p: &Path| p == d || (d.exists() && std::fs::canonicalize(p).ok() == std::fs::canonicalize(d).ok());
        if same(a) || same(b) {
            return Err(Error::invalid("--diff", format!("{} is an image being compared", d.display())));
        }
        check_outputs(&[("--diff", Some(d), "png")])?;
    }
    let (wa, ha, pa) = lamina::metrics::load_png(a)?;
    let (wb, hb, pb) = lamina::metrics::load_png(b)?;
    if (wa, ha) != (wb, hb) {
        return Err(Error::input(b, format!("is {wb}x{hb} but {} is {wa}x{ha}", a.display())));
    }
    let c = lamina::metrics::compare(&pa, &pb, wa, ha)?;
    if let Some(d) = diff {
        let map = lamina::metrics::flip_map(&pa, &pb, wa, ha)?;
        lamina::metrics::save_png(d, wa, ha, &lamina::metrics::flip_visual(&map, wa, ha))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&c).unwrap_or_default());
    } else {
        println!(
            "flip_mean {:.6}  flip_p99 {:.6}  psnr_db {:.2}  max_abs_error {}",
            c.flip_mean, c.flip_p99, c.psnr_db, c.max_abs_error
        );
    }
    Ok(())
}
