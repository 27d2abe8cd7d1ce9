//! Camera-relative rendering: a scene moved far from the origin (camera, light and objects
//! together, in f64) renders like the same scene at the origin — the GPU only ever sees
//! positions relative to the eye.

mod common;

use std::sync::Arc;

use glam::{DMat4, DVec3, Vec2, Vec3};
use lamina::metrics;
use lamina::scene::{Camera, Light, MapKind, Material, Object, Scene, Shadow, procedural, shapes};

/// A normal-mapped sphere on a tiled plane under a point light (and a shadow-casting sun),
/// everything offset by `offset`.
fn scene(offset: DVec3) -> Scene {
    let h = procedural::tile_height(128, 128);
    let normal = Arc::new(procedural::normal_map_from_height("n", &h, 128, 128, 4.0).unwrap());
    let sphere_m = Material { specular_color: Vec3::splat(0.5), shininess: 48.0, ..Material::named("sphere") }
        .with_map(MapKind::Normal, normal);
    let floor_m = Material { diffuse_color: Vec3::ONE, ..Material::named("floor") }
        .with_map(MapKind::Diffuse, Arc::new(procedural::tile_diffuse(128, 128).unwrap()));
    let at = |p: DVec3| DMat4::from_translation(offset + p);
    let floor = shapes::quad("floor", 6.0, 6.0, Vec2::splat(3.0));
    let lie = at(DVec3::new(0.0, -1.0, 0.0)) * DMat4::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    Scene {
        name: format!("offset {offset}"),
        camera: Camera {
            eye: offset + DVec3::new(0.5, 1.0, 4.0),
            target: offset + DVec3::new(0.0, -0.3, 0.0),
            up: Vec3::Y,
            fov_y: 0.8,
            near: 0.05,
        },
        lights: vec![
            Light::Point {
                position: offset + DVec3::new(-2.0, 2.5, 2.0),
                diffuse: Vec3::splat(2.0),
                specular: Vec3::ONE,
                attenuation: Vec3::new(1.0, 0.0, 0.05),
                shadow: None,
            },
            Light::Directional {
                direction: Vec3::new(0.4, -1.0, -0.3),
                diffuse: Vec3::splat(0.6),
                specular: Vec3::splat(0.3),
                shadow: Some(Shadow { size: 1024, ..Shadow::default() }),
            },
        ],
        ambient_light: Vec3::splat(0.05),
        background: Vec3::ZERO,
        materials: vec![sphere_m, floor_m],
        objects: vec![
            Object::new_f64(Arc::new(shapes::uv_sphere("s", 1.0, 64, 32).with_tangents().unwrap()), 0, at(DVec3::ZERO)),
            Object::new_f64(Arc::new(floor), 1, lie),
        ],
        environment: None,
        sky: false,
        anisotropy: 1,
        warnings: Vec::new(),
    }
}

#[test]
fn a_scene_far_from_the_origin_renders_like_the_one_at_it() {
    let Some(mut r) = common::renderer("large-worlds") else { return };
    let (w, h) = (256, 192);
    let origin = common::render_checked(&mut r, &scene(DVec3::ZERO), w, h);
    for offset in [DVec3::splat(1e5), DVec3::splat(1e6), DVec3::new(1e6 + 0.3, -1e6 - 0.3, 1e6 + 0.3)] {
        let far = common::render_checked(&mut r, &scene(offset), w, h);
        let c = metrics::compare(&origin.rgba8, &far.rgba8, w, h).unwrap();
        eprintln!("offset {offset}: FLIP {:.5}, PSNR {:.1} dB", c.flip_mean, c.psnr_db);
        assert!(c.flip_mean <= 0.005, "offset {offset}: FLIP {} against the origin", c.flip_mean);
    }
}
