//! Every rendering example runs headless and writes its PNGs (`cargo test` builds the
//! examples next to the test binaries, in `target/<profile>/examples/`).

use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(|deps| deps.parent()).unwrap();
    profile_dir.join("examples").join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn the_examples_render_their_pictures() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("examples");
    std::fs::create_dir_all(&out).unwrap();
    for (name, pngs) in [
        ("bump_mapping", &["bump-on.png", "bump-off.png", "bump-flip.png"][..]),
        ("shadows", &["shadows-on-off.png", "shadow-filters.png"][..]),
        ("relief", &["relief.png"][..]),
        ("diffuse", &["diffuse.png"][..]),
        ("ambient", &["ambient.png"][..]),
        ("specular", &["specular.png"][..]),
        ("gloss", &["gloss.png"][..]),
        ("emission", &["emission.png"][..]),
        ("normal_maps", &["normal_maps.png"][..]),
        ("alpha", &["alpha.png"][..]),
        ("light_map", &["light_map.png"][..]),
        ("environment", &["environment.png"][..]),
        ("uv_projectors", &["uv_projectors.png"][..]),
        ("wrap_modes", &["wrap_modes.png"][..]),
        ("lecture_shader", &["lecture_shader.png"][..]),
        ("baking", &["baking.png"][..]),
    ] {
        let exe = example(name);
        assert!(exe.exists(), "{} was not built: run the whole `cargo test`, which builds the examples", exe.display());
        let run = Command::new(&exe).arg(&out).env("LAMINA_VALIDATION", "1").output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        if !run.status.success()
            && std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1")
            && stderr.contains("no Vulkan")
        {
            eprintln!("SKIPPED {name}: {stderr}");
            continue;
        }
        assert!(run.status.success(), "{name} failed: {stderr}");
        assert!(!stderr.contains("VALIDATION") && !stderr.contains("panicked"), "{name}: {stderr}");
        for png in pngs {
            let (w, h, _) = lamina::metrics::load_png(&out.join(png)).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(w > 0 && h > 0);
        }
    }
}
