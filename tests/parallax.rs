//! Parallax mapping against the exact ray–height-field hit: for the analytic height field
//! of `lamina::accuracy::parallax` (h = 0.5 + 0.5·sin(8πu)·sin(8πv) in a 512² texture at
//! depth 0.05), the uv each mode finds (read back exactly through
//! `RenderOptions::debug_parallax_uv`) is compared, pixel by pixel, with
//! `reference::parallax::hit` on the same bilinear surface, at view angles 0°–80°.

mod common;

use glam::Vec3;
use lamina::accuracy::parallax::{ANGLES_DEG, HitTest};
use lamina::metrics;
use lamina::scene::{Light, MapKind, Parallax, ParallaxMode};

const W: u32 = 160;

#[test]
fn each_mode_finds_the_exact_hit_within_its_stated_error() {
    let Some(mut r) = common::renderer("parallax-accuracy") else { return };
    // Stated bounds (texels, 99th percentile over the quad; at 0°, at 20°–45°, at 60°–80°),
    // measured on lavapipe (p99 at 80°: offset 99, steep 5.7, occlusion 0.47 with its one
    // secant step, relief 0.41 with its five halvings):
    // offset mapping is the cheap approximation (no march: its error grows with depth and
    // angle); steep parallax is within a layer; occlusion and relief refine to well under a
    // texel. (The maxima, up to ~60 texels at 60°–80°, are rays that graze a crest between two
    // layers and miss it: fewer than 1 % of the pixels.)
    let bounds = [
        (ParallaxMode::Offset, [1.0, 25.0, 110.0]),
        (ParallaxMode::Steep, [1.0, 2.0, 6.0]),
        (ParallaxMode::Occlusion, [0.05, 0.15, 0.5]),
        (ParallaxMode::Relief, [0.05, 0.15, 0.5]),
    ];
    let test = HitTest::new(&ANGLES_DEG).unwrap();
    let mut failed = Vec::new();
    for (mode, [at0, at45, at80]) in bounds {
        let (views, _) = test.measure(&mut r, Parallax::new(mode)).unwrap();
        common::assert_clean(&r);
        assert_eq!(views.len(), ANGLES_DEG.len());
        for e in views {
            let angle = e.angle_deg;
            assert!(e.pixels > 200, "{mode:?} at {angle}°: only {} pixels cover the quad", e.pixels);
            eprintln!("{:<10} {angle:>4}°: p50 {:.3}  p99 {:.3}  max {:.3} texels", mode.name(), e.p50, e.p99, e.max);
            let bound = if angle == 0.0 {
                at0
            } else if angle <= 45.0 {
                at45
            } else {
                at80
            };
            if e.p99 > bound {
                failed.push(format!("{mode:?} at {angle}°: p99 {:.3} texels > {bound}", e.p99));
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn more_refinement_finds_the_hit_closer() {
    // Bisection halves the bracket a step (relief) and regula falsi converges in one
    // (occlusion): over all views, no added step moves the mean hit away (beyond 5 %: the
    // secant steps after convergence only round), and
    // relief's 5 halvings beat its 3. This is the measure the refinement sweeps rank by.
    let Some(mut r) = common::renderer("parallax-refine") else { return };
    let test = HitTest::new(&ANGLES_DEG).unwrap();
    for mode in [ParallaxMode::Occlusion, ParallaxMode::Relief] {
        let means: Vec<f64> = [0, 1, 3, 5]
            .iter()
            .map(|&refine| test.measure(&mut r, Parallax { refine, ..Parallax::new(mode) }).unwrap().1.mean)
            .collect();
        common::assert_clean(&r);
        eprintln!("{mode:?}: mean hit error at 0, 1, 3, 5 steps: {means:.4?} texels");
        assert!(means.windows(2).all(|w| w[1] <= w[0] * 1.05), "{mode:?}: {means:?}");
        if mode == ParallaxMode::Relief {
            assert!(means[3] < means[2], "{mode:?}: {means:?}");
        }
    }
}

#[test]
fn parallax_scene_matches_the_reference_where_the_modes_agree() {
    // The teaching scene against the exact hit (with hard self-shadows): occlusion and relief
    // close, offset and steep visibly apart; all render cleanly.
    let Some(mut r) = common::renderer("parallax-scene") else { return };
    let scene = lamina::scene::builtin::build("parallax").unwrap();
    let gpu = common::render_checked(&mut r, &scene, 160, 120);
    assert_eq!(gpu.stats.variants.len(), 4, "{:?}", gpu.stats.variants);
    let truth = lamina::reference::render(&scene, 160, 120, 1).unwrap();
    let flip = metrics::compare(&truth.rgba8, &gpu.rgba8, 160, 120).unwrap().flip_mean;
    eprintln!("parallax scene vs reference: FLIP {flip:.4}");
    assert!(flip < 0.15, "FLIP {flip}");
}

#[test]
fn self_shadowing_darkens_nothing_that_no_height_field_can_shadow() {
    // Two closed forms, every mode: a light along the normal shadows no point of any height
    // field (the ray toward it rises straight up), and a flat field shadows nothing from any
    // light. So self-shadowing on must render as it renders off. A mode whose hit stops below
    // the surface (steep: up to a layer) would start its shadow rays inside the field and
    // darken the lit faces (acne).
    let Some(mut r) = common::renderer("parallax-self-shadow") else { return };
    let test = HitTest::new(&[45.0]).unwrap();
    let flat = common::height_map(64, |_, _| 0.6);
    let oblique = Vec3::new(0.6, -0.5, -0.62).normalize();
    for (mode, _) in ParallaxMode::ALL {
        for (field, light) in [(None, Vec3::NEG_Z), (Some(&flat), oblique)] {
            let render = |r: &mut lamina::Renderer, self_shadow: bool| {
                let mut s = test.scene(0, Parallax { self_shadow, ..Parallax::new(mode) }).unwrap();
                let m = &mut s.materials[0];
                if let Some(f) = field {
                    m.set_map(MapKind::Bump, Some(f.clone()));
                }
                if let Light::Directional { direction, .. } = &mut s.lights[0] {
                    *direction = light;
                }
                common::render_checked(r, &s, W, W)
            };
            let (on, off) = (render(&mut r, true), render(&mut r, false));
            let worst = on.rgba8.iter().zip(&off.rgba8).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
            assert!(
                worst <= 1,
                "{mode:?}, light {light}, flat field {}: self-shadow darkens by {worst}",
                field.is_some()
            );
        }
    }
}
