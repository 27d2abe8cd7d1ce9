//! Presentation to a real window under Xvfb (`xvfb-run`, a virtual X server; lavapipe
//! presents to it): `lamina view --frames N` with the validation layer on, a resize mid-run,
//! a zero-size window, and the presented pixels against the offscreen render of the same view.
//!
//! Without `xvfb-run` the tests skip (and fail with `LAMINA_REQUIRE_GPU=1`, as `scripts/test`
//! runs them: its set-up installs `xvfb` and `xauth`).

use std::path::PathBuf;
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `lamina ARGS` under a fresh virtual X server, validation on; `None` (a skip) without
/// `xvfb-run` unless a device is required.
fn under_xvfb(args: &[&str]) -> Option<Output> {
    under_xvfb_exe(env!("CARGO_BIN_EXE_lamina"), args)
}

/// `exe ARGS` under a fresh virtual X server (see [`under_xvfb`]).
fn under_xvfb_exe(exe: &str, args: &[&str]) -> Option<Output> {
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        assert!(
            std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1"),
            "xvfb-run is missing (Debian: xvfb and xauth); the window tests need it"
        );
        eprintln!("SKIPPED window test: no xvfb-run");
        return None;
    }
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1920x1080x24"])
        .arg(exe)
        .args(args)
        .env("LAMINA_VALIDATION", "1")
        .env("RUST_LOG", "error")
        .env("LAMINA_CACHE_DIR", tmp("cache"))
        .output()
        .unwrap();
    Some(out)
}

fn stats(path: &PathBuf) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn check(out: &Output) {
    assert!(
        out.status.success(),
        "lamina view failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `lamina view ARGS --stats FILE` under Xvfb: it must succeed with no validation message;
/// its stdout and stats. `None`: skipped (no `xvfb-run`).
fn view(name: &str, args: &[&str]) -> Option<(String, serde_json::Value)> {
    let json = tmp(&format!("{name}.json"));
    let out = under_xvfb(&[&["view"][..], args, &["--stats", json.to_str().unwrap()]].concat())?;
    check(&out);
    let s = stats(&json);
    assert_eq!(s["validation_errors"], 0, "{s}");
    assert_eq!(s["validation_warnings"], 0, "{s}");
    assert_eq!(s["validation_enabled"], true, "{s}");
    Some((String::from_utf8_lossy(&out.stdout).into_owned(), s))
}

#[test]
fn view_presents_sixty_frames_of_showcase_without_a_validation_message() {
    let Some((text, s)) = view("showcase", &["--builtin", "showcase", "--frames", "60"]) else { return };
    assert!(text.contains("validation_errors: 0") && text.contains("validation_enabled: true"), "{text}");
    assert_eq!(s["frames_presented"], 60, "{s}");
    assert_eq!(s["extent"], serde_json::json!([1280, 720]), "{s}");
    assert_eq!(s["present_mode"], "Fifo", "FIFO is the default: {s}");
    assert!(s["format"].as_str().unwrap().ends_with("_SRGB"), "an sRGB swapchain where offered: {s}");
}

#[test]
fn a_resize_mid_run_recreates_the_swapchain_cleanly() {
    let args = ["--builtin", "normal-tangent", "--width", "320", "--height", "240", "--frames", "40"];
    let Some((_, s)) = view("resize", &[&args[..], &["--resize-to", "400x300"]].concat()) else { return };
    assert_eq!(s["extent"], serde_json::json!([400, 300]), "the window did not resize: {s}");
    assert!(s["swapchain_generation"].as_u64().unwrap() >= 2, "the swapchain was not recreated: {s}");
}

#[test]
fn a_window_resized_to_nothing_skips_frames_and_does_not_fail() {
    let args = ["--builtin", "diffuse", "--width", "160", "--height", "120", "--frames", "20"];
    let Some((_, s)) = view("zero", &[&args[..], &["--resize-to", "0x0"]].concat()) else { return };
    // Minimised at frame 10, restored at frame 15: the frames between are skipped, and the
    // swapchain is recreated for the restored size.
    let (presented, skipped) = (s["frames_presented"].as_u64().unwrap(), s["frames_skipped"].as_u64().unwrap());
    assert!(skipped >= 4 && presented >= 10 && presented + skipped == 20, "{s}");
    assert!(s["swapchain_generation"].as_u64().unwrap() >= 2, "{s}");
    assert_eq!(s["extent"], serde_json::json!([160, 120]), "{s}");
}

#[test]
fn mailbox_and_immediate_are_used_where_offered_and_fall_back_to_fifo() {
    for (mode, name) in [("mailbox", "Mailbox"), ("immediate", "Immediate")] {
        let args =
            ["--builtin", "diffuse", "--width", "160", "--height", "120", "--frames", "5", "--present-mode", mode];
        let Some((_, s)) = view(mode, &args) else { return };
        assert_eq!(s["frames_presented"], 5, "{s}");
        let used = s["present_mode"].as_str().unwrap();
        assert!(used == name || used == "Fifo", "asked for {mode}, got {used}");
    }
}

#[test]
fn the_presented_frame_matches_the_offscreen_render_of_the_same_view() {
    let _ = presented_matches_offscreen("bump", &[]);
}

#[test]
fn a_supersampled_window_presents_what_a_supersampled_offscreen_render_draws() {
    let Some(shot) = presented_matches_offscreen("alpha-mask", &["--msaa", "4", "--sample-shading"]) else { return };
    // And it is not the one-sample image: the window took the setting.
    let plain = offscreen("alpha-mask", &[]);
    let c = lamina::metrics::compare(plain.as_raw(), shot.as_raw(), shot.width(), shot.height()).unwrap();
    assert!(c.flip_mean > 0.01, "the supersampled window looks like one sample a pixel: FLIP {}", c.flip_mean);
}

#[test]
fn a_window_drawn_at_twice_its_size_presents_what_the_offscreen_render_averages() {
    let Some(shot) = presented_matches_offscreen("alpha-mask", &["--supersample", "2"]) else { return };
    let plain = offscreen("alpha-mask", &[]);
    let c = lamina::metrics::compare(plain.as_raw(), shot.as_raw(), shot.width(), shot.height()).unwrap();
    assert!(c.flip_mean > 0.01, "the window drawn at 2x looks like one sample a pixel: FLIP {}", c.flip_mean);
}

/// `lamina render` of a built-in scene at the windows' test size with `extra` flags.
fn offscreen(scene: &str, extra: &[&str]) -> image::RgbaImage {
    let path = tmp(&format!("offscreen-{scene}{}.png", extra.len()));
    let size = ["--width", "320", "--height", "240"];
    let render = Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args([&["render", "--builtin", scene, "--out", path.to_str().unwrap()][..], &size, extra].concat())
        .env("LAMINA_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(render.status.success(), "{}", String::from_utf8_lossy(&render.stderr));
    image::open(&path).unwrap().to_rgba8()
}

/// `lamina view` of a built-in scene with `extra` flags, its last frame against `lamina render`'s
/// of the same view with the same flags; the presented frame (`None`: skipped, no Xvfb).
fn presented_matches_offscreen(scene: &str, extra: &[&str]) -> Option<image::RgbaImage> {
    let shot = tmp(&format!("presented-{scene}{}.png", extra.len()));
    let size = ["--width", "320", "--height", "240"];
    let view =
        [&["view", "--builtin", scene, "--frames", "3", "--screenshot", shot.to_str().unwrap()][..], &size, extra]
            .concat();
    let out = under_xvfb(&view)?;
    check(&out);
    let a = offscreen(scene, extra);
    let b = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(a.dimensions(), b.dimensions());
    let c = lamina::metrics::compare(a.as_raw(), b.as_raw(), a.width(), a.height()).unwrap();
    eprintln!("{scene} {extra:?} presented vs offscreen: FLIP {:.5}, PSNR {:.1} dB", c.flip_mean, c.psnr_db);
    assert!(c.flip_mean <= 0.01, "presented frame differs: FLIP {}", c.flip_mean);
    Some(b)
}

#[test]
fn the_engine_integration_example_presents_into_its_own_window() {
    // `cargo test` builds the examples next to the test binaries.
    let exe = std::env::current_exe().unwrap();
    let examples = exe.parent().and_then(|deps| deps.parent()).unwrap().join("examples");
    let example = examples.join(format!("engine_window{}", std::env::consts::EXE_SUFFIX));
    assert!(example.exists(), "{} was not built: run the whole `cargo test`", example.display());
    let Some(out) = under_xvfb_exe(example.to_str().unwrap(), &["--frames", "30"]) else { return };
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("presented 30 frames; validation errors 0, warnings 0"), "{text}");
}

#[test]
fn switching_a_map_off_changes_the_presented_frame_and_nothing_else_breaks() {
    let size = ["--width", "240", "--height", "180", "--frames", "3"];
    let shot = |name: &str, off: &[&str]| {
        let png = tmp(name);
        let args =
            [&["view", "--builtin", "normal-tangent", "--screenshot", png.to_str().unwrap()][..], &size, off].concat();
        under_xvfb(&args).map(|out| {
            check(&out);
            image::open(&png).unwrap().to_rgba8()
        })
    };
    let Some(all) = shot("maps-all.png", &[]) else { return };
    let Some(no_normal) = shot("maps-no-normal.png", &["--off", "normal"]) else { return };
    let Some(no_diffuse) = shot("maps-no-diffuse.png", &["--off", "diffuse,normal"]) else { return };
    let flip = |a: &image::RgbaImage, b: &image::RgbaImage| {
        lamina::metrics::compare(a.as_raw(), b.as_raw(), a.width(), a.height()).unwrap().flip_mean
    };
    // The normal map's relief is gone (the tiles' bevels), and then the tile colours too.
    assert!(flip(&all, &no_normal) > 0.01, "switching the normal map off changed nothing");
    assert!(flip(&no_normal, &no_diffuse) > 0.01, "switching the diffuse map off changed nothing");
    let bad = under_xvfb(&["view", "--builtin", "diffuse", "--frames", "1", "--off", "glow"]).unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("unknown `glow`"));
}

#[test]
fn a_technique_example_opens_its_window_with_window() {
    let exe = std::env::current_exe().unwrap();
    let examples = exe.parent().and_then(|deps| deps.parent()).unwrap().join("examples");
    let example = examples.join(format!("diffuse{}", std::env::consts::EXE_SUFFIX));
    assert!(example.exists(), "{} was not built: run the whole `cargo test`", example.display());
    let Some(out) = under_xvfb_exe(example.to_str().unwrap(), &["--window", "--frames", "6"]) else { return };
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_window_without_texel_anti_aliasing_presents_plain_nearest_texels() {
    let Some(shot) = presented_matches_offscreen("wrap-modes", &["--texel-aa", "off"]) else { return };
    let smooth = offscreen("wrap-modes", &[]);
    let c = lamina::metrics::compare(smooth.as_raw(), shot.as_raw(), shot.width(), shot.height()).unwrap();
    assert!(c.flip_mean > 0.005, "the window looks texel anti-aliased: FLIP {}", c.flip_mean);
}
