//! The `lamina` command line as a user (or a test suite) runs it.

use std::path::PathBuf;
use std::process::Command;

fn lamina() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lamina"));
    c.env("LAMINA_VALIDATION", "1");
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn gpu_required() -> bool {
    std::env::var("LAMINA_REQUIRE_GPU").as_deref() == Ok("1")
}

/// Whether a run that did not succeed failed only for want of a Vulkan device, on a machine
/// that does not require one: the test is then skipped (and says so).
fn no_vulkan(succeeded: bool, stderr: &str) -> bool {
    let skip = !succeeded && !gpu_required() && stderr.contains("no Vulkan");
    if skip {
        eprintln!("SKIPPED: {stderr}");
    }
    skip
}

/// Runs `cmd`, a command that needs Vulkan: `None` when it is skipped (see [`no_vulkan`]),
/// else its output, after asserting it succeeded.
fn run_on_gpu(cmd: &mut std::process::Command) -> Option<std::process::Output> {
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if no_vulkan(out.status.success(), &stderr) {
        return None;
    }
    assert!(out.status.success(), "{:?} failed: {stderr}", cmd.get_args().collect::<Vec<_>>());
    Some(out)
}

#[test]
fn scenes_lists_showcase_with_a_description() {
    let out = lamina().arg("scenes").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().find(|l| l.starts_with("showcase")).expect("showcase listed");
    assert!(line.split_whitespace().count() > 3, "no description: {line}");
}

#[test]
fn render_writes_png_and_stats_with_the_contract_keys() {
    let (png, json) = (tmp("render.png"), tmp("render.json"));
    let cache = tmp("render-cache");
    let Some(out) = run_on_gpu(
        lamina()
            .env("LAMINA_CACHE_DIR", &cache)
            .args(["render", "--width", "160", "--height", "120", "--frames", "3", "--out"])
            .arg(&png)
            .arg("--stats")
            .arg(&json),
    ) else {
        return;
    };
    assert!(String::from_utf8_lossy(&out.stdout).contains("render.png"), "output path not printed");
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "device",
        "driver",
        "width",
        "height",
        "frames",
        "gpu_ms",
        "cpu_ms",
        "validation_errors",
        "validation_warnings",
        "passes",
        "pass_ms",
        "shadow_maps_rendered",
        "shadow_maps_reused",
        "shadow_casters_drawn",
        "variants",
        "nonfinite_pixels",
    ] {
        assert!(stats.get(key).is_some(), "stats lack `{key}`: {stats}");
    }
    assert_eq!(stats["validation_errors"], 0);
    assert_eq!(stats["validation_warnings"], 0);
    assert_eq!(stats["nonfinite_pixels"], 0);
    assert_eq!(stats["frames"], 3);
    assert!(stats["gpu_ms"].as_f64().unwrap() > 0.0);
    let (w, h, rgba) = lamina::metrics::load_png(&png).unwrap();
    assert_eq!((w, h), (160, 120));
    let distinct: std::collections::HashSet<&[u8]> = rgba.chunks_exact(4).collect();
    assert!(distinct.len() > 100, "image is nearly uniform ({} colours)", distinct.len());
}

#[test]
fn a_second_process_compiles_no_shader_with_a_warm_cache() {
    let cache = tmp("warm-cache");
    let _ = std::fs::remove_dir_all(&cache);
    let run = |n: &str| {
        let json = tmp(n);
        let out = lamina()
            .env("LAMINA_CACHE_DIR", &cache)
            .args(["render", "--width", "64", "--height", "48", "--out"])
            .arg(tmp(&format!("{n}.png")))
            .arg("--stats")
            .arg(&json)
            .output()
            .unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned(), json)
    };
    let (ok, err, cold) = run("cold.json");
    if no_vulkan(ok, &err) {
        return;
    }
    assert!(ok, "{err}");
    let (ok, err, warm) = run("warm.json");
    assert!(ok, "{err}");
    let read = |p: &PathBuf| serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(p).unwrap()).unwrap();
    assert!(read(&cold)["shader_compiles"].as_u64().unwrap() > 0);
    assert_eq!(read(&warm)["shader_compiles"], 0, "warm start recompiled shaders");
    assert!(read(&warm)["shader_disk_hits"].as_u64().unwrap() > 0);
    // The showcase's procedural textures were kept, and the warm start, which reads them
    // back instead of generating them, renders the same image.
    let kept = std::fs::read_dir(cache.join("textures")).map(|d| d.count()).unwrap_or(0);
    assert!(kept >= 6, "{kept} procedural textures in the cache");
    let png = |n: &str| lamina::metrics::load_png(&tmp(&format!("{n}.png"))).unwrap();
    assert!(png("cold.json") == png("warm.json"), "the warm start rendered another image");
    // A damaged cache is a miss: every SPIR-V file cut short and the pipeline cache's
    // bytes flipped, the next process recompiles, validation-clean, to the same image
    // (handed to the driver as they were, they crashed it).
    let spirv: Vec<PathBuf> = std::fs::read_dir(cache.join("spirv")).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(!spirv.is_empty());
    for f in &spirv {
        let bytes = std::fs::read(f).unwrap();
        std::fs::write(f, &bytes[..bytes.len() / 2]).unwrap();
    }
    let pipelines = cache.join("pipelines.sealed.bin");
    let mut bytes = std::fs::read(&pipelines).unwrap();
    let n = bytes.len();
    bytes[n / 2..n - 16].iter_mut().for_each(|b| *b = !*b);
    std::fs::write(&pipelines, bytes).unwrap();
    let (ok, err, damaged) = run("damaged.json");
    assert!(ok, "{err}");
    assert!(read(&damaged)["shader_compiles"].as_u64().unwrap() > 0, "a damaged SPIR-V file was used");
    assert_eq!(read(&damaged)["validation_errors"], 0, "{err}");
    assert!(png("cold.json") == png("damaged.json"), "the damaged cache changed the image");
}

#[test]
fn bad_input_exits_1_with_one_error_line_and_no_panic() {
    for args in [
        vec!["render", "--builtin", "no-such-scene"],
        vec!["render", "--width", "0"],
        vec!["render", "--frames", "0"],
        vec!["compare", "/nonexistent/a.png", "/nonexistent/b.png"],
        vec!["render", "--bogus-flag"],
    ] {
        let out = lamina().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if stderr.contains("no Vulkan") && !gpu_required() {
            continue;
        }
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("error"), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
}

#[test]
fn out_of_range_and_conflicting_arguments_are_errors_naming_them() {
    let png = tmp("args.png");
    let png = png.to_str().unwrap();
    // Output paths no file can be written at, checked before a benchmark runs.
    let file = tmp("a-file");
    std::fs::write(&file, b"x").unwrap();
    let under_file = file.join("rows.json");
    let (under_file, folder) = (under_file.to_str().unwrap(), tmp("").display().to_string());
    for (args, needle) in [
        (vec!["bench", "--sweep", "msaa=1,4", "--json", under_file], "--json"),
        (vec!["bench", "--sweep", "msaa=1,4", "--csv", "rows.json"], "name a .csv file"),
        (vec!["bench", "--sweep", "msaa=1,4", "--markdown", &folder], "is a folder"),
        (vec!["bench", "--sweep", "msaa=1,4", "--plot", "plot.svg"], "name a .png file"),
        (vec!["render", "--out", "x.jpg"], "name a .png file"),
        (vec!["render", "--out", png, "--stats", png], "name a .json file"),
        (vec!["render", "--sample-shading"], "--msaa 4"),
        (vec!["render", "--uber", "--shading", "floor"], "cannot be used with"),
        (vec!["reference", "--spp", "3", "--out", png], "square grid"),
        (vec!["reference", "--spp", "0", "--out", png], "square grid"),
        (vec!["bench", "--sweep", "msaa=1,1"], "given twice"),
        (vec!["bench", "--rounds", "0"], "--rounds"),
        (vec!["bake", "--demo", "--grid", "100000"], "--grid"),
        (vec!["stress", "--inputs", "4294967295", "--functions-only"], "--inputs"),
        (vec!["compare", png, png, "--diff", png], "being compared"),
        (vec!["bench", "--save-truth", png], "--error"),
        (vec!["bench", "--compare-uber", "--csv", "x.csv"], "cannot be used with"),
    ] {
        let out = lamina().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if stderr.contains("no Vulkan") && !gpu_required() {
            continue;
        }
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("error") && stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
}

#[test]
fn unknown_scene_error_names_the_value() {
    let out = lamina().args(["render", "--builtin", "no-such-scene"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("error: ") && stderr.contains("no-such-scene"), "{stderr}");
}

#[test]
fn the_example_scene_file_renders_cleanly() {
    let json = tmp("gallery.json");
    let Some(_) = run_on_gpu(
        lamina()
            .args(["render", "--width", "160", "--height", "120", "--scene", "examples/scenes/gallery.toml", "--out"])
            .arg(tmp("gallery.png"))
            .arg("--stats")
            .arg(&json)
            .current_dir(env!("CARGO_MANIFEST_DIR")),
    ) else {
        return;
    };
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(stats["validation_errors"], 0);
    assert_eq!(stats["passes"], serde_json::json!(["main", "sky"]));
}

/// An OBJ without `vt` under a textured material: rendered, with the warning in the stats;
/// `--uv-projector` gives it uvs (no warning, a different image); `--strict` refuses it.
#[test]
fn obj_without_uvs_warns_in_the_stats_and_uv_projector_fixes_it() {
    let dir = tmp("no-uvs");
    std::fs::create_dir_all(&dir).unwrap();
    let stripes = image::RgbaImage::from_fn(8, 8, |x, _| image::Rgba([if x < 4 { 230 } else { 20 }, 90, 40, 255]));
    stripes.save(dir.join("stripes.png")).unwrap();
    std::fs::write(dir.join("m.mtl"), "newmtl striped\nmap_Kd stripes.png\n").unwrap();
    std::fs::write(
        dir.join("m.obj"),
        "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nusemtl striped\nf 1 2 3 4\n",
    )
    .unwrap();
    let run = |extra: &[&str], name: &str| {
        let (png, json) = (dir.join(format!("{name}.png")), dir.join(format!("{name}.json")));
        let out = lamina()
            .args(["render", "--width", "64", "--height", "48", "--scene"])
            .arg(dir.join("m.obj"))
            .args(extra)
            .arg("--out")
            .arg(&png)
            .arg("--stats")
            .arg(&json)
            .output()
            .unwrap();
        let stats = std::fs::read_to_string(&json).ok().and_then(|t| serde_json::from_str(&t).ok());
        (out, stats, png)
    };
    let (out, stats, plain_png) = run(&[], "plain");
    let stderr = String::from_utf8_lossy(&out.stderr);
    if no_vulkan(out.status.success(), &stderr) {
        return;
    }
    assert!(out.status.success(), "{stderr}");
    let stats: serde_json::Value = stats.unwrap();
    let warnings = stats["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].as_str().unwrap().contains("striped"), "{warnings:?}");
    let (out, stats, planar_png) = run(&["--uv-projector", "planar"], "planar");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(stats.unwrap()["warnings"], serde_json::json!([]));
    let (_, _, a) = lamina::metrics::load_png(&plain_png).unwrap();
    let (_, _, b) = lamina::metrics::load_png(&planar_png).unwrap();
    let distinct = |px: &[u8]| px.chunks_exact(4).collect::<std::collections::HashSet<_>>().len();
    assert!(distinct(&b) > distinct(&a), "the projected stripes should add colours");
    let (out, _, _) = run(&["--strict"], "strict");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("error: ") && stderr.contains("striped") && !stderr.contains("panicked"), "{stderr}");
}

#[test]
fn shadow_flags_turn_shadows_on_and_are_checked() {
    let (png, json) = (tmp("shadow.png"), tmp("shadow.json"));
    let Some(_) = run_on_gpu(
        lamina()
            .args(["render", "--builtin", "lecture", "--width", "96", "--height", "72", "--frames", "2"])
            .args(["--shadow-size", "512", "--shadow-filter", "poisson", "--out"])
            .arg(&png)
            .arg("--stats")
            .arg(&json),
    ) else {
        return;
    };
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(stats["validation_errors"], 0);
    assert_eq!((stats["shadow_maps_rendered"].as_u64(), stats["shadow_maps_reused"].as_u64()), (Some(1), Some(1)));
    assert!(stats["pass_ms"]["shadow L0 cascade 0"].as_f64().unwrap() > 0.0, "{}", stats["pass_ms"]);
    assert!(stats["variants"].as_array().unwrap().iter().all(|v| v.as_str().unwrap().contains("shadows")));

    for (flag, value, says) in [("--shadow-filter", "pcf4", "pcf4"), ("--shadow-size", "9", "size 9")] {
        let out = lamina().args(["render", "--builtin", "lecture", flag, value, "--out"]).arg(&png).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(says) && !stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn bench_sweeps_one_knob_with_another_fixed_and_refuses_fixing_the_swept_one() {
    // `--set parallax-mode=relief` fixes the mode of every parallax material, so the default
    // refinement marked is relief's own (5), not the scene's occlusion's (1).
    let (json, plot) = (tmp("bench-set.json"), tmp("bench-set.png"));
    let Some(out) = run_on_gpu(
        lamina()
            .args(["bench", "--builtin", "parallax", "--set", "parallax-mode=relief", "--sweep", "parallax-refine=1,5"])
            .args(["--width", "64", "--height", "48", "--rounds", "1", "--frames", "1", "--warmup", "0", "--json"])
            .arg(&json)
            .args(["--error", "--spp", "1", "--plot"])
            .arg(&plot),
    ) else {
        return;
    };
    // The plot has a panel per measure of the front: FLIP's mean and p99, and the hit error.
    let (w, h, _) = lamina::metrics::load_png(&plot).unwrap();
    assert_eq!((w, h), (1800, 560), "a panel per measure");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("(parallax-mode=relief)"),
        "the fixed knob is not in the title"
    );
    let rows: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let defaults: Vec<(&str, bool)> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["value"].as_str().unwrap(), r["default"].as_bool().unwrap()))
        .collect();
    assert_eq!(defaults, [("1", false), ("5", true)]);
    // Each row carries its hit error on the analytic height field: relief's 5 halvings land
    // closer than its 1.
    let hits: Vec<f64> =
        rows.as_array().unwrap().iter().map(|r| r["hit"]["mean_texels"].as_f64().expect("a hit error")).collect();
    assert!(hits[1] < hits[0] && hits[1] > 0.0, "hit errors {hits:?}");
    for (bad, says) in [("parallax-refine=2", "is the swept knob"), ("parallax-mode", "expected KNOB=V")] {
        let out = lamina()
            .args([
                "bench",
                "--builtin",
                "parallax",
                "--sweep",
                "parallax-refine=1,5",
                "--width",
                "64",
                "--height",
                "48",
            ])
            .args(["--set", bad])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{bad}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(bad) && stderr.contains(says), "{bad}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn an_msaa_sweep_with_shaded_samples_comes_closer_to_the_truth() {
    // `4ss` shades each of 4 samples: the alpha-tested leaves' insides (minified texture
    // detail and masks) are supersampled, not only their edges, so the image is nearer the
    // truth reference than with 4 samples shaded once; and it costs more.
    let json = tmp("bench-ss.json");
    let Some(_) = run_on_gpu(
        lamina()
            .args(["bench", "--builtin", "alpha-mask", "--sweep", "msaa=1,4,4ss"])
            .args(["--width", "96", "--height", "72", "--rounds", "1", "--frames", "1", "--warmup", "0", "--json"])
            .arg(&json)
            .args(["--error", "--spp", "16"]),
    ) else {
        return;
    };
    let rows: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let flip: Vec<f64> = rows.as_array().unwrap().iter().map(|r| r["flip_mean"].as_f64().unwrap()).collect();
    let values: Vec<&str> = rows.as_array().unwrap().iter().map(|r| r["value"].as_str().unwrap()).collect();
    assert_eq!(values, ["1", "4", "4ss"]);
    assert!(flip[2] < flip[1] && flip[2] < flip[0], "FLIP against truth by setting: {flip:?}");
    // Each shaded sample filters its maps over its own quarter of the pixel (a level finer
    // than the pixel's): on `diffuse`'s mipmapped bricks, 4 shaded samples beat 4 samples
    // shaded once (0.0141 against 0.0179 here; read at the pixel's level they were 0.0194).
    let json = tmp("bench-ss-diffuse.json");
    lamina()
        .args(["bench", "--builtin", "diffuse", "--sweep", "msaa=4,4ss"])
        .args(["--width", "96", "--height", "72", "--rounds", "1", "--frames", "1", "--warmup", "0", "--json"])
        .arg(&json)
        .args(["--error", "--spp", "16"])
        .output()
        .unwrap();
    let rows: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let flip: Vec<f64> = rows.as_array().unwrap().iter().map(|r| r["flip_mean"].as_f64().unwrap()).collect();
    assert!(flip[1] < flip[0], "diffuse: 4 shaded samples {:.4} against 4 samples {:.4}", flip[1], flip[0]);
    let out = lamina().args(["bench", "--builtin", "alpha-mask", "--sweep", "msaa=1,4x"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("msaa=4x") && stderr.contains("4ss") && !stderr.contains("panicked"), "{stderr}");
}

/// The stats JSON of `lamina render --builtin SCENE` at 64×48 with `flags` (files named after
/// `name`); `None` when it is skipped for want of Vulkan (see [`run_on_gpu`]).
fn render_stats(name: &str, scene: &str, flags: &[&str]) -> Option<serde_json::Value> {
    let (png, json) = (tmp(&format!("{name}.png")), tmp(&format!("{name}.json")));
    let mut c = lamina();
    c.args(["render", "--builtin", scene, "--width", "64", "--height", "48"]).args(flags);
    c.arg("--out").arg(&png).arg("--stats").arg(&json);
    run_on_gpu(&mut c)?;
    Some(serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap())
}

#[test]
fn pack_maps_flag_keeps_every_map_in_its_own_texture() {
    // `gloss` packs its gloss map into the diffuse map's alpha by default; `--pack-maps off`
    // binds it as itself. The stats name the variants.
    let variants = |flag: Option<&str>| {
        let flags: Vec<&str> = flag.map(|f| vec!["--pack-maps", f]).unwrap_or_default();
        let stats = render_stats("pack", "gloss", &flags)?;
        Some(stats["variants"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect::<Vec<_>>())
    };
    let Some(packed) = variants(None) else { return };
    assert!(packed.iter().any(|v| v.contains("+diffuse+gloss-in-diffuse")), "{packed:?}");
    let apart = variants(Some("off")).unwrap();
    assert!(
        apart.iter().any(|v| v.split('/').next().unwrap().split('+').any(|f| f == "gloss"))
            && !apart.iter().any(|v| v.contains("-in-")),
        "{apart:?}"
    );
    assert_eq!(variants(Some("on")).unwrap(), packed);
    let out = lamina().args(["render", "--builtin", "gloss", "--pack-maps", "maybe"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--pack-maps") && stderr.contains("maybe") && !stderr.contains("panicked"), "{stderr}");
}

#[test]
fn srgb_storage_flag_sets_the_storage_the_stats_report() {
    // The flag reaches the upload (the stats say what was stored) and the `match` reference
    // models the same storage; a bad value is refused by name.
    let storage = |flag: &str| {
        let stats = render_stats("storage", "diffuse", &["--srgb-storage", flag])?;
        Some(stats["srgb_storage"].as_str().unwrap().to_string())
    };
    let Some(srgb8) = storage("srgb8") else { return };
    assert_eq!((srgb8.as_str(), storage("linear16").unwrap().as_str()), ("srgb8", "linear16"));
    assert!(["srgb8", "linear16"].contains(&storage("auto").unwrap().as_str()));
    for flag in ["srgb8", "linear16"] {
        let png = tmp(&format!("match-{flag}.png"));
        let out = lamina()
            .args(["reference", "--builtin", "diffuse", "--mode", "match", "--width", "32", "--height", "24"])
            .args(["--srgb-storage", flag, "--out"])
            .arg(&png)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let out = lamina().args(["render", "--builtin", "diffuse", "--srgb-storage", "srgb16"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--srgb-storage") && stderr.contains("srgb16") && !stderr.contains("panicked"), "{stderr}");
}

#[test]
fn sweeps_of_storage_and_packing_refuse_a_scene_they_cannot_change() {
    // A sweep whose settings would all render the same image is refused, naming why.
    let dir = std::env::temp_dir().join(format!("lamina-cli-plain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("plain.toml");
    std::fs::write(&toml, "[[objects]]\nshape = \"sphere\"\n").unwrap();
    for (sweep, why) in
        [("srgb-storage=srgb8,linear16", "no sRGB colour map"), ("pack-maps=off,on", "no material has two")]
    {
        let out = lamina().arg("bench").arg("--scene").arg(&toml).args(["--sweep", sweep]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if no_vulkan(out.status.success(), &stderr) {
            return;
        }
        assert_eq!(out.status.code(), Some(1), "{sweep}: {stderr}");
        assert!(stderr.contains(why) && !stderr.contains("panicked"), "{sweep}: {stderr}");
    }
}

#[test]
fn lod_bias_flag_and_environment_set_the_bias_and_refuse_what_is_out_of_range() {
    // The flag, the environment, and the scene's own (-0.75) give the images they say: 0
    // from the flag and from LAMINA_LOD_BIAS alike, and unlike the default.
    let render = |name: &str, flag: Option<&str>, env: Option<&str>| {
        let png = tmp(name);
        let mut c = lamina();
        c.args(["render", "--builtin", "diffuse", "--width", "96", "--height", "72", "--out"]).arg(&png);
        if let Some(f) = flag {
            c.args(["--lod-bias", f]);
        }
        if let Some(e) = env {
            c.env("LAMINA_LOD_BIAS", e);
        }
        let out = c.output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), png)
    };
    let (code, stderr, default) = render("lod-default.png", None, None);
    if no_vulkan(code == Some(0), &stderr) {
        return;
    }
    assert_eq!(code, Some(0), "{stderr}");
    let (_, _, flag) = render("lod-flag.png", Some("0"), None);
    let (_, _, env) = render("lod-env.png", None, Some("0"));
    let bytes = |p: &PathBuf| std::fs::read(p).unwrap();
    assert_eq!(bytes(&flag), bytes(&env), "--lod-bias 0 and LAMINA_LOD_BIAS=0 differ");
    assert_ne!(bytes(&flag), bytes(&default), "the bias changes nothing");
    for (flag, env, says) in [
        (Some("-2.5"), None, "--lod-bias"),
        (None, Some("sharp"), "LAMINA_LOD_BIAS"),
        (None, Some("nan"), "invalid LAMINA_LOD_BIAS"),
    ] {
        let (code, stderr, _) = render("lod-bad.png", flag, env);
        assert_eq!(code, Some(1), "{stderr}");
        assert!(stderr.contains(says) && !stderr.contains("panicked"), "{stderr}");
    }
}

/// `--float-out` writes the shader's exact output as an EXR (the frame read back writes the
/// float copy for it): the PNG is its sRGB encoding, and the injected NaNs are in it and counted
/// (the scene shows its sky: every pixel runs a fragment shader).
#[test]
fn float_out_writes_the_exact_linear_image_as_exr() {
    let (png, exr, json) = (tmp("float.png"), tmp("float.exr"), tmp("float.json"));
    let mut cmd = lamina();
    cmd.args(["render", "--builtin", "envmap-reflect", "--width", "64", "--height", "48", "--debug-inject-nan"]);
    cmd.arg("--out").arg(&png).arg("--float-out").arg(&exr).arg("--stats").arg(&json);
    if run_on_gpu(&mut cmd).is_none() {
        return;
    }
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(stats["nonfinite_pixels"], 4 * 48);
    let float = image::open(&exr).unwrap().into_rgba32f();
    let srgb = image::open(&png).unwrap().into_rgba8();
    assert_eq!(float.dimensions(), (64, 48));
    let mut compared = 0;
    for (x, y, p) in float.enumerate_pixels() {
        if x < 4 {
            assert!(p.0.iter().all(|c| c.is_nan()), "pixel ({x}, {y}) is {:?}, not NaN", p.0);
            continue;
        }
        for c in 0..3 {
            let encoded = lamina::metrics::linear_to_srgb(f64::from(p.0[c])) * 255.0;
            let stored = f64::from(srgb.get_pixel(x, y).0[c]);
            assert!((encoded - stored).abs() <= 1.0, "pixel ({x}, {y}) channel {c}: {encoded:.2} vs {stored}");
        }
        compared += 1;
    }
    assert_eq!(compared, 60 * 48);
}

/// A cache folder that cannot be written costs time, not the render, and says so once: every
/// entry of the run fails (SPIR-V, pipelines, mip chains, procedural textures), but only the
/// first failure is a warning.
#[test]
fn an_unwritable_cache_folder_is_one_warning() {
    let file = tmp("cache-is-a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = tmp("unwritable-cache.png");
    let Some(run) = run_on_gpu(
        lamina()
            .env("LAMINA_CACHE_DIR", file.join("cache"))
            .args(["render", "--builtin", "showcase", "--width", "64", "--height", "48", "--out"])
            .arg(&out),
    ) else {
        return;
    };
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.matches("could not write cache file").count(), 1, "{stderr}");
    assert!(stderr.contains("LAMINA_CACHE_DIR"), "{stderr}");
    assert!(lamina::metrics::load_png(&out).is_ok());
}
