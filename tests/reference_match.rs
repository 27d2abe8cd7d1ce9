//! The `match` reference isolates precision: the GPU against the f64 evaluation of its own
//! algorithm (mip selection per 2×2 quad, trilinear over the same chains) differs by little
//! more than the 8-bit output, where the level-0 reference differed by the mip level chosen.

mod common;

use lamina::reference::{Mode, render_mode};
use lamina::scene::{Filter, builtin};

#[test]
fn the_gpu_matches_the_match_reference_on_mipmapped_scenes() {
    let Some(mut r) = common::renderer("reference_match") else { return };
    let (w, h) = (256, 192);
    // The thresholds sit a few dB under what 512×384 measures (docs/ARCHITECTURE.md): the
    // environment's cube level and the surface-gradient bump at sharp steps are not yet
    // reproduced exactly (showcase, bump).
    for (name, min_psnr) in [
        ("diffuse", 50.0),
        ("normal-tangent", 50.0),
        ("uv-box", 48.0),
        ("lecture", 50.0),
        ("showcase", 40.0),
        ("bump", 38.0),
    ] {
        let scene = builtin::build(name).unwrap();
        let gpu = common::render_checked(&mut r, &scene, w, h);
        let matched = render_mode(&scene, w, h, Mode::Match, 1).unwrap();
        let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
        assert!(c.psnr_db >= min_psnr && c.flip_mean <= 0.02, "{name}: {c:?}");
        if name == "diffuse" {
            // The mortar lines at level 0 instead of the selected level: what `match` removed.
            let level0 = render_mode(&scene, w, h, Mode::Truth, 1).unwrap();
            let old = lamina::metrics::compare(&level0.rgba8, &gpu.rgba8, w, h).unwrap();
            assert!(old.psnr_db + 10.0 < c.psnr_db, "{name}: level 0 {old:?} vs match {c:?}");
        }
    }
}

#[test]
fn every_texture_filter_matches_its_f64_twin() {
    let Some(mut r) = common::renderer_sharing_cache("reference_match_filters", "reference_match") else { return };
    let (w, h) = (192, 144);
    let mut images: Vec<Vec<u8>> = Vec::new();
    for filter in
        [Filter::Nearest, Filter::Linear, Filter::NearestMipmapNearest, Filter::LinearMipmapNearest, Filter::Mipmapped]
    {
        let mut scene = builtin::build("diffuse").unwrap();
        scene.set_map_filter(filter);
        let gpu = common::render_checked(&mut r, &scene, w, h);
        let matched = render_mode(&scene, w, h, Mode::Match, 1).unwrap();
        let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
        // 192×144 measures 56.6 dB (trilinear) to 59.8 dB (the others): the 8-bit output.
        assert!(c.psnr_db >= 52.0 && c.flip_mean <= 0.01, "{filter:?}: {c:?}");
        images.push(gpu.rgba8);
    }
    // The filters differ from each other far more than from their twins: the test sees
    // the filter, not just the scene.
    for (i, a) in images.iter().enumerate() {
        for b in &images[i + 1..] {
            let c = lamina::metrics::compare(a, b, w, h).unwrap();
            assert!(c.psnr_db < 45.0, "two filters render alike: {c:?}");
        }
    }
}
