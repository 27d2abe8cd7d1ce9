//! Parallax mapping against the exact ray–height-field hit: for the analytic height field
//! h = 0.5 + 0.5·sin(8πu)·sin(8πv) in a 512² texture at scale 0.05, the uv each mode finds
//! (read back exactly through `RenderOptions::debug_parallax_uv`) is compared, pixel by pixel,
//! with `reference::parallax::hit` on the same bilinear surface, at view angles 0°–80°.

mod common;

use std::sync::Arc;

use glam::{DVec2, DVec3, Mat4, Vec2, Vec3};
use lamina::reference::{parallax, sample_map};
use lamina::scene::{Camera, Light, MapKind, Material, Object, Parallax, ParallaxMode, Scene, TextureMap, shapes};
use lamina::{RenderOptions, metrics};

const SIZE: u32 = 512;
const W: u32 = 160;
const SCALE: f32 = 0.05;

fn height_map() -> TextureMap {
    let pi8 = 8.0 * std::f64::consts::PI;
    common::height_map(SIZE, |u, v| 0.5 + 0.5 * (pi8 * u).sin() * (pi8 * v).sin())
}

/// A unit quad facing +Z (u along +X, v down along −Y), seen from `angle_deg` off its
/// normal, turned about the vertical axis.
fn scene(mode: ParallaxMode, angle_deg: f64) -> Scene {
    let a = angle_deg.to_radians();
    let eye = DVec3::new(a.sin(), 0.0, a.cos()) * 1.6;
    let mut m =
        Material { parallax: Some(Parallax { scale: SCALE, ..Parallax::new(mode) }), ..Material::named(mode.name()) };
    m.set_map(MapKind::Bump, Some(height_map()));
    let quad = shapes::quad("quad", 1.0, 1.0, Vec2::ONE).with_tangents().unwrap();
    Scene {
        name: format!("parallax {} at {angle_deg}°", mode.name()),
        camera: Camera { eye, target: glam::DVec3::ZERO, up: Vec3::Y, fov_y: 0.7, near: 0.05 },
        lights: vec![Light::Directional {
            direction: Vec3::NEG_Z,
            diffuse: Vec3::ONE,
            specular: Vec3::ZERO,
            shadow: None,
        }],
        ambient_light: Vec3::ZERO,
        background: Vec3::ZERO,
        materials: vec![m],
        objects: vec![Object::new(Arc::new(quad), 0, Mat4::IDENTITY)],
        environment: None,
        sky: false,
        anisotropy: 1,
        lod_bias: lamina::scene::DEFAULT_LOD_BIAS,
        pack_maps: true,
        srgb_storage: Default::default(),
        warnings: Vec::new(),
    }
}

/// Per covered pixel (entry uv inside [0.1, 0.9]²): the found uv's distance from the exact
/// hit, in texels.
fn errors(r: &mut lamina::Renderer, mode: ParallaxMode, angle_deg: f64) -> Vec<f64> {
    let s = scene(mode, angle_deg);
    let mut opts = RenderOptions::new(W, W);
    opts.debug_parallax_uv = true;
    let frame = common::render_checked_with(r, &s, &opts);
    let map = height_map();
    let depth = |uv: DVec2| f64::from(SCALE) * (1.0 - sample_map(&map, uv).x);
    let cam = &s.camera;
    let inv_view = cam.view_f64().inverse();
    let tan_half = (f64::from(cam.fov_y) / 2.0).tan();
    let eye = cam.eye;
    // Pixels in parallel (the exact hit is a fine march per pixel).
    use rayon::prelude::*;
    let per_pixel = |(x, y): (u32, u32)| -> Option<f64> {
        let ndc = DVec2::new(2.0 * (x as f64 + 0.5) / W as f64 - 1.0, 1.0 - 2.0 * (y as f64 + 0.5) / W as f64);
        let dir = inv_view.transform_vector3(DVec3::new(ndc.x * tan_half, ndc.y * tan_half, -1.0)).normalize();
        let t = -eye.z / dir.z;
        let p = eye + dir * t;
        let uv0 = DVec2::new(p.x + 0.5, 0.5 - p.y);
        if t <= 0.0 || uv0.min_element() < 0.1 || uv0.max_element() > 0.9 {
            return None;
        }
        let (want, _) = parallax::hit(&depth, uv0, -dir, f64::from(SCALE));
        let i = ((y * W + x) * 4) as usize;
        let got = DVec2::new(f64::from(frame.linear[i]), f64::from(frame.linear[i + 1]));
        Some((got - want).length() * f64::from(SIZE))
    };
    let pixels: Vec<(u32, u32)> = (0..W).flat_map(|y| (0..W).map(move |x| (x, y))).collect();
    let out: Vec<f64> = pixels.into_par_iter().filter_map(per_pixel).collect();
    assert!(out.len() > 200, "{mode:?} at {angle_deg}°: only {} pixels cover the quad", out.len());
    out
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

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
    let mut failed = Vec::new();
    for (mode, [at0, at45, at80]) in bounds {
        for angle in [0.0, 20.0, 45.0, 60.0, 80.0] {
            let mut e = errors(&mut r, mode, angle);
            let (p50, p99, max) = (percentile(&mut e, 0.5), percentile(&mut e, 0.99), percentile(&mut e, 1.0));
            eprintln!("{:<10} {angle:>4}°: p50 {p50:.3}  p99 {p99:.3}  max {max:.3} texels", mode.name());
            let bound = if angle == 0.0 {
                at0
            } else if angle <= 45.0 {
                at45
            } else {
                at80
            };
            if p99 > bound {
                failed.push(format!("{mode:?} at {angle}°: p99 {p99:.3} texels > {bound}"));
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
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
    let flat = common::height_map(64, |_, _| 0.6);
    let oblique = Vec3::new(0.6, -0.5, -0.62).normalize();
    for (mode, _) in ParallaxMode::ALL {
        for (field, light) in [(None, Vec3::NEG_Z), (Some(&flat), oblique)] {
            let render = |r: &mut lamina::Renderer, self_shadow: bool| {
                let mut s = scene(mode, 45.0);
                let m = &mut s.materials[0];
                m.parallax = m.parallax.map(|p| Parallax { self_shadow, ..p });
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
