//! The retained scene: prepared once, rendered many times, updated in place — every update
//! gives the image a fresh `render_offscreen` of the updated scene gives, and uploads only
//! what is new.

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec3};
use lamina::scene::{Light, Object, builtin, shapes};
use lamina::{RenderOptions, Shading};

const W: u32 = 160;
const H: u32 = 120;

/// A one-off render of `scene` (the prepared scene stays alive meanwhile, so the allocation
/// report is checked once at the end instead).
fn fresh_render(r: &mut lamina::Renderer, scene: &lamina::scene::Scene) -> Vec<u8> {
    let f = r.render_offscreen(scene, &RenderOptions::new(W, H)).unwrap();
    assert_eq!(f.stats.nonfinite_pixels, 0);
    f.rgba8
}

#[test]
fn updates_of_a_prepared_scene_render_like_a_fresh_scene() {
    let Some(mut r) = common::renderer("retained") else { return };
    let opts = RenderOptions::new(W, H).frames(3);
    let scene = builtin::build("lecture").unwrap();
    let mut prepared = r.prepare(scene.clone(), Shading::Specialized).unwrap();
    let first = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(first.rgba8, fresh_render(&mut r, &scene), "prepared vs offscreen");
    let geometry = first.stats.geometry_mib;

    // Camera, transform, lights: no upload, the same image as a fresh render.
    let mut fresh = scene.clone();
    fresh.camera.eye = glam::DVec3::new(1.0, 0.8, 5.5);
    prepared.set_camera(fresh.camera).unwrap();
    fresh.objects[1].transform = Mat4::from_translation(Vec3::new(-0.8, -0.4, 1.2)).as_dmat4();
    prepared.set_transform_f64(1, fresh.objects[1].transform).unwrap();
    fresh.lights.push(Light::Point {
        position: Vec3::new(0.0, 1.5, 2.5).as_dvec3(),
        diffuse: Vec3::new(0.6, 0.3, 0.2),
        specular: Vec3::splat(0.5),
        attenuation: Vec3::new(1.0, 0.0, 0.1),
        shadow: None,
    });
    prepared.set_lights(fresh.lights.clone()).unwrap();
    let moved = r.render_prepared(&mut prepared, &opts).unwrap();
    assert!(moved.stats.variants.iter().all(|v| v.ends_with("/d1p1s0")), "{:?}", moved.stats.variants);
    assert_eq!(moved.stats.geometry_mib, geometry, "nothing new to upload");
    assert_eq!(moved.rgba8, fresh_render(&mut r, &fresh), "after updates");

    // A second copy of a resident mesh: still no upload. A new mesh: uploaded, once.
    let copy = Object {
        transform: (Mat4::from_translation(Vec3::new(-1.9, 0.9, 0.6)) * Mat4::from_scale(Vec3::splat(0.4))).as_dmat4(),
        ..fresh.objects[1].clone()
    };
    fresh.objects.push(copy.clone());
    assert_eq!(r.add_object(&mut prepared, copy).unwrap(), 2);
    let added = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(added.stats.geometry_mib, geometry);
    assert_eq!(added.rgba8, fresh_render(&mut r, &fresh), "after adding a copy");
    let cube = shapes::cube("new cube", 0.6).with_tangents().unwrap();
    let new = Object::new(Arc::new(cube), 0, Mat4::from_translation(Vec3::new(1.8, 0.9, 0.8)));
    fresh.objects.push(new.clone());
    r.add_object(&mut prepared, new).unwrap();
    let grown = r.render_prepared(&mut prepared, &opts).unwrap();
    assert!(grown.stats.geometry_mib > geometry, "the cube was uploaded");
    assert_eq!(grown.rgba8, fresh_render(&mut r, &fresh), "after adding a new mesh");

    // Removing.
    fresh.objects.remove(0);
    prepared.remove_object(0).unwrap();
    let removed = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(removed.rgba8, fresh_render(&mut r, &fresh), "after removing the wall");

    // Bad updates are errors that change nothing.
    assert!(prepared.set_transform(99, Mat4::IDENTITY).is_err());
    assert!(prepared.set_transform(0, Mat4::ZERO).is_err());
    let mut projective = Mat4::IDENTITY;
    projective.x_axis.w = 0.5;
    let e = prepared.set_transform(0, projective).unwrap_err().to_string();
    assert!(e.contains("object 0") && e.contains("projective"), "{e}");
    let mut s = fresh.clone();
    s.objects[0].transform = projective.as_dmat4();
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("object 0") && e.contains("projective"), "{e}");
    let bad = Object { material: 42, ..fresh.objects[0].clone() };
    assert!(r.add_object(&mut prepared, bad).is_err());
    assert_eq!(prepared.scene().objects.len(), fresh.objects.len());
    assert!(r.render_prepared(&mut prepared, &opts.shading(Shading::Uber)).is_err(), "prepared for specialised");
    drop(prepared);
    r.render_offscreen(&fresh, &RenderOptions::new(8, 8)).unwrap();
    assert_eq!(r.allocation_report(), (0, 0));
    common::assert_clean(&r);
}

#[test]
fn many_frames_run_two_in_flight_and_time_every_one() {
    let Some(mut r) = common::renderer("in_flight") else { return };
    let scene = builtin::build("showcase").unwrap();
    let f = common::render_checked_with(&mut r, &scene, &RenderOptions::new(W, H).frames(12).warmup(3));
    assert_eq!(f.stats.frames_in_flight, 2);
    assert_eq!(f.stats.gpu_ms_all.len(), 12);
    assert!(f.stats.gpu_ms_all.iter().all(|t| *t > 0.0), "{:?}", f.stats.gpu_ms_all);
    // The read-back frame (the only one with the second output) is the same image.
    let one = common::render_checked(&mut r, &scene, W, H);
    assert_eq!(one.rgba8, f.rgba8);
}

/// Counted from the one-byte flag (the default) and from the float copy alike, through
/// opaque, blended and sky pipelines; and only the float copy is read back.
#[test]
fn injected_nans_are_counted_per_pixel() {
    let Some(mut r) = common::renderer("nan") else { return };
    // The sky covers every pixel the objects do not, so every pixel runs an unblended
    // fragment shader (the hook's NaN); alpha-blend, under the same sky, draws its blended
    // panes over that, and a nearly opaque blended veil in front of the camera covers the
    // whole view. Its fragments are finite (the hook leaves blended pipelines alone): the
    // flag must stay set under them, as it does blended by MAX and would not written as
    // they are, just as the NaN stays in the float copy (0.001 × NaN).
    let sky = builtin::build("envmap-reflect").unwrap();
    let mut panes = builtin::build("alpha-blend").unwrap();
    (panes.environment, panes.sky) = (sky.environment.clone(), true);
    let red = panes.materials.iter().find(|m| m.name == "red pane").unwrap();
    let veil = lamina::scene::Material { opacity: 0.999, ..red.clone() };
    panes.materials.push(veil);
    let quad = Arc::new(shapes::quad("veil", 40.0, 40.0, glam::Vec2::ONE));
    let front = Mat4::from_translation(Vec3::new(0.0, 0.3, 5.0));
    panes.objects.push(Object::new(quad, panes.materials.len() - 1, front));
    for scene in [sky, panes] {
        let name = scene.name.clone();
        for float in [false, true] {
            let mut opts = RenderOptions::new(64, 48).frames(3).float_output(float);
            opts.debug_inject_nan = true;
            let f = r.render_offscreen(&scene, &opts).unwrap();
            common::assert_clean(&r);
            assert_eq!(f.stats.nonfinite_pixels, 4 * 48, "{name}, float copy {float}: the 4 leftmost columns");
            let copied = float || !r.device_info().independent_blend;
            assert_eq!(f.linear.len(), if copied { 4 * 64 * 48 } else { 0 }, "{name}, float copy {float}");
            opts.debug_inject_nan = false;
            assert_eq!(r.render_offscreen(&scene, &opts).unwrap().stats.nonfinite_pixels, 0);
        }
    }
}
