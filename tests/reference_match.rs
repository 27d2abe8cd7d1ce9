//! The `match` reference isolates precision: the GPU against the f64 evaluation of its own
//! algorithm (mip selection per 2×2 quad, trilinear over the same chains) differs by little
//! more than the 8-bit output, where the level-0 reference differed by the mip level chosen.

mod common;

use lamina::reference::{Mode, render_mode};
use lamina::scene::{Filter, ShadowFilter, SrgbStorage, builtin};

#[test]
fn the_gpu_matches_the_match_reference_on_mipmapped_scenes() {
    let Some(mut r) = common::renderer("reference_match") else { return };
    let (w, h) = (256, 192);
    // The thresholds sit 3–5 dB under what this size measures (2026-12-18, before the sRGB
    // decode was modelled: diffuse 55, normal-tangent 61, uv-box 60, lecture 60.5, showcase
    // 57, parallax 61 dB; FLIP 0.0026–0.0097). `bump` is at 68 dB: its sphere's map has a uv
    // scale, which the surface gradient's texel size must go through (at 49 dB it did not).
    for (name, min_psnr) in [
        ("diffuse", 52.0),
        ("normal-tangent", 56.0),
        ("uv-box", 55.0),
        ("lecture", 55.0),
        ("showcase", 52.0),
        ("bump", 62.0),
        // The GPU's parallax modes in f64 (the four on one wall).
        ("parallax", 56.0),
    ] {
        // Both storages of the colour maps, each modelled by `match` (16-bit linear is the
        // default on llvmpipe; stored as 8-bit sRGB, llvmpipe decodes through its fitted
        // cubic): at 256×192 they measure alike (parallax 56.5 dB both, showcase 65.0 and 65.1).
        let mut scene = builtin::build(name).unwrap();
        scene.srgb_storage = SrgbStorage::Srgb8;
        let gpu = common::render_checked(&mut r, &scene, w, h);
        let matched = render_mode(&scene, w, h, Mode::Match, 1).unwrap();
        let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
        assert!(c.psnr_db >= min_psnr && c.flip_mean <= 0.012, "{name} (8-bit sRGB): {c:?}");
        scene.srgb_storage = SrgbStorage::Auto;
        let gpu = common::render_checked(&mut r, &scene, w, h);
        let matched = render_mode(&scene, w, h, Mode::Match, 1).unwrap();
        let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
        assert!(c.psnr_db >= min_psnr && c.flip_mean <= 0.012, "{name}: {c:?}");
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
    let filters =
        [Filter::Nearest, Filter::Linear, Filter::NearestMipmapNearest, Filter::LinearMipmapNearest, Filter::Mipmapped];
    // Without a level-of-detail bias and with the default one (finer levels: more of the wall
    // is magnified, where the mipmapped filters read level 0 as the plain ones do).
    for (bias, apart_db) in [(0.0, 45.0), (lamina::scene::DEFAULT_LOD_BIAS, 52.0)] {
        let mut images: Vec<(Filter, Vec<u8>)> = Vec::new();
        for filter in filters {
            let mut scene = builtin::build("diffuse").unwrap();
            scene.set_map_filter(filter);
            scene.lod_bias = bias;
            let gpu = common::render_checked(&mut r, &scene, w, h);
            let matched = render_mode(&scene, w, h, Mode::Match, 1).unwrap();
            let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
            // 192×144 measures 56.6 dB (trilinear) to 59.8 dB (the others): the 8-bit output.
            assert!(c.psnr_db >= 52.0 && c.flip_mean <= 0.01, "{filter:?} at lod_bias {bias}: {c:?}");
            images.push((filter, gpu.rgba8));
        }
        // The filters differ from each other more than from their twins: the test sees the
        // filter, not just the scene.
        for (i, (fa, a)) in images.iter().enumerate() {
            for (fb, b) in &images[i + 1..] {
                let c = lamina::metrics::compare(a, b, w, h).unwrap();
                assert!(c.psnr_db < apart_db, "{fa:?} and {fb:?} render alike at lod_bias {bias}: {c:?}");
            }
        }
    }
}

/// `scene` with every shadow map at `size` texels and filtered with `filter` (if given).
fn with_shadows(mut scene: lamina::scene::Scene, size: u32, filter: Option<ShadowFilter>) -> lamina::scene::Scene {
    for light in &mut scene.lights {
        if let Some(mut s) = light.shadow().copied() {
            s.size = size;
            s.filter = filter.unwrap_or(s.filter);
            *light = light.with_shadow(Some(s));
        }
    }
    scene
}

#[test]
fn the_gpu_s_shadow_maps_match_their_f64_twin() {
    // `match` renders the same fitted maps by ray casting and filters them as shadow.glsl
    // does, so what is left is precision: 192×144 with 512² maps measures 48.7 (cascades) to
    // 56.4 dB (spot), and 45.4 dB for the fence, whose alpha-tested shadow pass reads the
    // mip level of its footprint in the map where `match` reads level 0.
    let Some(mut r) = common::renderer_sharing_cache("reference_match_shadows", "reference_match") else { return };
    let (w, h) = (192, 144);
    let compare = |r: &mut lamina::Renderer, gpu_scene: &lamina::scene::Scene, ref_scene: &lamina::scene::Scene| {
        let gpu = common::render_checked(r, gpu_scene, w, h);
        let matched = render_mode(ref_scene, w, h, Mode::Match, 1).unwrap();
        lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap()
    };
    let filters =
        [ShadowFilter::Hardware, ShadowFilter::Pcf3, ShadowFilter::Pcf5, ShadowFilter::Pcf7, ShadowFilter::Poisson];
    for filter in filters {
        let scene = with_shadows(builtin::build("shadow-directional").unwrap(), 512, Some(filter));
        let c = compare(&mut r, &scene, &scene);
        assert!(c.psnr_db >= 50.0 && c.flip_mean <= 0.012, "shadow-directional {filter:?}: {c:?}");
    }
    for (name, min_psnr) in
        [("shadow-spot", 53.0), ("shadow-point", 49.0), ("shadow-cascades", 46.0), ("shadow-alpha", 43.0)]
    {
        let scene = with_shadows(builtin::build(name).unwrap(), 512, None);
        let c = compare(&mut r, &scene, &scene);
        assert!(c.psnr_db >= min_psnr && c.flip_mean <= 0.012, "{name}: {c:?}");
    }
    // The test sees the filter: the GPU's one-lookup shadow against `match`'s 7×7 PCF.
    let base = builtin::build("shadow-directional").unwrap();
    let hardware = with_shadows(base.clone(), 512, Some(ShadowFilter::Hardware));
    let pcf7 = with_shadows(base, 512, Some(ShadowFilter::Pcf7));
    let c = compare(&mut r, &hardware, &pcf7);
    assert!(c.psnr_db < 46.0, "two filters match alike: {c:?}");
}

/// `match` stores its colour as llvmpipe's sRGB render target does (gallivm's fitted curve,
/// [`lamina::reference::gpu_srgb8`]): applied to the GPU's own float output it gives the
/// GPU's bytes on all but a sliver of channels (the CPU's approximate reciprocal square root),
/// where the exact sRGB curve misses on 3–5 % of them. Other drivers round their own way.
#[test]
fn match_stores_colour_as_llvmpipe_s_srgb_target_does() {
    let Some(mut r) = common::renderer("reference_match-srgb") else { return };
    if !r.device_info().name.contains("llvmpipe") {
        eprintln!("note: this checks llvmpipe's sRGB store; the device is {}", r.device_info().name);
        return;
    }
    for name in ["envmap-reflect", "diffuse", "shadow-directional"] {
        let scene = builtin::build(name).unwrap();
        let frame = common::render_linear(&mut r, &scene, 256, 192);
        let (mut fitted, mut exact, mut total) = (0usize, 0usize, 0usize);
        for (px, bytes) in frame.linear.chunks_exact(4).zip(frame.rgba8.chunks_exact(4)) {
            for c in 0..3 {
                let v = f64::from(px[c]);
                fitted += usize::from(lamina::reference::gpu_srgb8(v) != bytes[c]);
                exact += usize::from(lamina::metrics::encode_srgb8(v) != bytes[c]);
                total += 1;
            }
        }
        let (fitted, exact) = (fitted as f64 / total as f64, exact as f64 / total as f64);
        eprintln!(
            "{name}: {:.2} % of channels off the fitted curve, {:.2} % off the exact one",
            100.0 * fitted,
            100.0 * exact
        );
        assert!(fitted < 0.012 && exact > 4.0 * fitted, "{name}: fitted {fitted:.4}, exact {exact:.4}");
    }
}

/// The fitted curve by hand: 0 and 1 land on 0 and 255, the linear segment is the exact one,
/// and above it the fit stays within ±0.17 of the exact encoding, so never a whole step off.
#[test]
fn the_fitted_srgb_curve_is_within_a_step_of_the_exact_one() {
    use lamina::reference::gpu_srgb8;
    assert_eq!(
        (gpu_srgb8(0.0), gpu_srgb8(1.0), gpu_srgb8(-3.0), gpu_srgb8(7.0), gpu_srgb8(f64::NAN)),
        (0, 255, 0, 255, 0)
    );
    // 0.002 · 12.92 · 255 = 6.59.
    assert_eq!(gpu_srgb8(0.002), 7);
    let mut off = 0;
    for i in 0..=100_000 {
        let x = f64::from(i) / 100_000.0;
        let exact = lamina::metrics::linear_to_srgb(x) * 255.0;
        let fitted = gpu_srgb8(x);
        assert!((f64::from(fitted) - exact).abs() <= 0.5 + 0.17, "x {x}: {fitted} for {exact:.3}");
        off += usize::from(fitted != lamina::metrics::encode_srgb8(x));
    }
    assert!(off > 0, "the fit never differs from the exact curve: not the fitted one");
}
