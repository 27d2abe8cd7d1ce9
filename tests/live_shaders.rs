//! Live shader editing (`LAMINA_GLSL_DIR`): after a shader file changes,
//! `Renderer::reload_shaders` rebuilds the pipelines in use from it; a file that does not
//! compile is an error naming it, and the pipelines in use stay. (Its own test binary: it
//! sets `LAMINA_GLSL_DIR` for the process.)

mod common;

use std::path::PathBuf;

use lamina::{RenderOptions, Shading};

fn mean(rgba: &[u8]) -> f64 {
    rgba.iter().map(|v| f64::from(*v)).sum::<f64>() / rgba.len() as f64
}

#[test]
fn an_edited_shader_is_recompiled_and_a_broken_one_keeps_the_old_pipelines() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("live-glsl");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let source = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("glsl");
    for e in std::fs::read_dir(&source).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
    }
    // SAFETY: this test binary has one test; nothing else reads the environment meanwhile.
    unsafe { std::env::set_var("LAMINA_GLSL_DIR", &dir) };
    let Some(mut r) = common::renderer("live-shaders") else { return };
    let scene = lamina::scene::builtin::build("diffuse").unwrap();
    let mut prepared = r.prepare(scene, Shading::Specialized).unwrap();
    let opts = RenderOptions::new(96, 72);
    let before = r.render_prepared(&mut prepared, &opts).unwrap();

    let lighting = dir.join("lighting.glsl");
    let text = std::fs::read_to_string(&lighting).unwrap();
    std::fs::write(&lighting, text.replace("vec3 lambert(", "vec3 lambert( broken")).unwrap();
    let e = r.reload_shaders(&mut prepared).unwrap_err().to_string();
    assert!(e.contains("main.frag") || e.contains("lighting.glsl"), "the error names no file: {e}");
    let still = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(still.rgba8, before.rgba8, "a broken shader changed the image");

    // Half the diffuse term: the image gets darker once reloaded.
    let dimmer = text.replace("return Ld * kd * max(dot(n, l), 0.0);", "return 0.5 * Ld * kd * max(dot(n, l), 0.0);");
    assert_ne!(dimmer, text);
    std::fs::write(&lighting, dimmer).unwrap();
    r.reload_shaders(&mut prepared).unwrap();
    let after = r.render_prepared(&mut prepared, &opts).unwrap();
    assert!(mean(&after.rgba8) < mean(&before.rgba8) - 5.0, "{} vs {}", mean(&after.rgba8), mean(&before.rgba8));

    // A shader that compiles but reads a binding the pipeline layout lacks is refused before
    // the driver sees it (handed over, it was a validation error and a crash on lavapipe),
    // naming the binding; the pipelines in use stay, and the validation layer saw nothing.
    let bindings = dir.join("bindings.glsl");
    let text = std::fs::read_to_string(&bindings).unwrap();
    let moved = text.replace("binding = DIFFUSE_MAP_BINDING", "binding = 30");
    assert_ne!(moved, text);
    std::fs::write(&bindings, moved).unwrap();
    let e = r.reload_shaders(&mut prepared).unwrap_err().to_string();
    assert!(e.contains("set 1 binding 30") && e.contains("bindings.glsl"), "{e}");
    let still = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(still.rgba8, after.rgba8, "a refused shader changed the image");
    std::fs::write(&bindings, text).unwrap();

    // A fragment input moved to a location the vertex shader does not write is refused too,
    // naming it (handed over, it was a validation error and undefined values).
    let main = dir.join("main.frag");
    let text = std::fs::read_to_string(&main).unwrap();
    let moved = text.replace("layout(location = 1) in vec3 in_normal;", "layout(location = 20) in vec3 in_normal;");
    assert_ne!(moved, text);
    std::fs::write(&main, moved).unwrap();
    let e = r.reload_shaders(&mut prepared).unwrap_err().to_string();
    assert!(e.contains("input location 20") && e.contains("vs does not write"), "{e}");
    let still = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(still.rgba8, after.rgba8, "a refused shader changed the image");
    common::assert_clean(&r);
}
