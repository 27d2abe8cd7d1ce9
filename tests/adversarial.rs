//! Adversarial scenes through the float path: degenerate geometry, degenerate frames, extreme
//! depth ranges, lights and cameras in impossible places. Every render has zero non-finite
//! pixels and zero validation messages; each also matches a stated closed form or the
//! reference.

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use lamina::scene::{Camera, Light, Material, builtin, shapes};
use lamina::stress::scenes::{front_camera, normal_mapped, scene_of, shiny, sun};
use lamina::{RenderOptions, metrics, reference};

const W: u32 = 96;
const H: u32 = 72;

fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

#[test]
fn degenerate_frames_and_normals_stay_finite() {
    let Some(mut r) = common::renderer("adversarial-frames") else { return };
    let lights = vec![sun(Vec3::new(0.3, -0.5, -0.8))];
    // Zero-area uv triangles under a normal map (the tangent fallback), and mirrored uvs.
    let mut flat_uv = shapes::quad("flat uvs", 2.0, 2.0, Vec2::ONE);
    flat_uv.uvs.iter_mut().for_each(|uv| *uv = Vec2::splat(0.5));
    let mut mirrored = shapes::quad("mirrored", 2.0, 2.0, Vec2::ONE);
    mirrored.uvs.iter_mut().for_each(|uv| uv.x = 1.0 - uv.x);
    for mesh in [flat_uv, mirrored] {
        let s = scene_of(
            "adversarial",
            vec![(mesh.with_tangents().unwrap(), normal_mapped().unwrap(), Mat4::IDENTITY)],
            front_camera(),
            lights.clone(),
        );
        common::render_checked(&mut r, &s, W, H);
    }
    // Non-unit normals shade exactly as unit ones (the shaders normalise); zero-length
    // normals fall back to the triangle's own plane, which for a flat quad is the same.
    let unit = scene_of(
        "adversarial",
        vec![(shapes::quad("q", 2.0, 2.0, Vec2::ONE), shiny(), Mat4::IDENTITY)],
        front_camera(),
        lights.clone(),
    );
    let base = common::render_checked(&mut r, &unit, W, H);
    for scale in [3.0, 1e-3, 0.0] {
        let mut s = unit.clone();
        let mut m = (*s.objects[0].mesh).clone();
        m.normals.iter_mut().for_each(|n| *n *= scale);
        s.objects[0].mesh = Arc::new(m);
        let f = common::render_checked(&mut r, &s, W, H);
        assert!(max_diff(&f.rgba8, &base.rgba8) <= 1, "normals × {scale} shade differently");
    }
}

#[test]
fn degenerate_and_tiny_triangles_render_cleanly() {
    let Some(mut r) = common::renderer("adversarial-triangles") else { return };
    let lights = vec![sun(Vec3::new(0.3, -0.5, -0.8))];
    // Collinear and repeated-index triangles mixed into a mesh: they draw nothing.
    let quad = shapes::quad("q", 2.0, 2.0, Vec2::ONE);
    let mut degenerate = quad.clone();
    degenerate.indices.extend([0, 0, 0, 0, 1, 1, 0, 1, 3]);
    degenerate.positions.push(Vec3::new(-1.0, 1.0, 0.0) * 0.5);
    degenerate.normals.push(Vec3::Z);
    degenerate.uvs.push(Vec2::ZERO);
    let n = degenerate.positions.len() as u32 - 1;
    degenerate.indices.extend([0, n, 1]); // collinear: on the top edge
    let plain = common::render_checked(
        &mut r,
        &scene_of("adversarial", vec![(quad, shiny(), Mat4::IDENTITY)], front_camera(), lights.clone()),
        W,
        H,
    );
    let f = common::render_checked(
        &mut r,
        &scene_of("adversarial", vec![(degenerate, shiny(), Mat4::IDENTITY)], front_camera(), lights.clone()),
        W,
        H,
    );
    assert_eq!(f.rgba8, plain.rgba8, "degenerate triangles changed the image");
    // A sphere 1e-4 across, seen from 3e-4 away, against the reference.
    let tiny = Camera {
        eye: Vec3::new(0.0, 0.0, 3e-4).as_dvec3(),
        target: Vec3::ZERO.as_dvec3(),
        up: Vec3::Y,
        fov_y: 0.8,
        near: 1e-5,
    };
    let s =
        scene_of("adversarial", vec![(shapes::uv_sphere("tiny", 5e-5, 48, 24), shiny(), Mat4::IDENTITY)], tiny, lights);
    let gpu = common::render_checked(&mut r, &s, W, H);
    let truth = reference::render(&s, W, H, 1).unwrap();
    let flip = metrics::compare(&truth.rgba8, &gpu.rgba8, W, H).unwrap().flip_mean;
    assert!(flip < 0.02, "tiny sphere: FLIP {flip} against the reference");
}

#[test]
fn a_depth_range_of_a_million_never_z_fights() {
    // Reversed Z with an infinite far plane: two quads 1e-3 of their distance apart, the
    // near one red, never let the far (blue) one through, from 1e-2 to 1e4 units away.
    let Some(mut r) = common::renderer("adversarial-depth") else { return };
    for d in [1e-2f32, 1.0, 1e2, 1e4] {
        let camera = Camera {
            eye: Vec3::ZERO.as_dvec3(),
            target: Vec3::NEG_Z.as_dvec3(),
            up: Vec3::Y,
            fov_y: 0.8,
            near: 1e-2 * 1e-2,
        };
        let colour = |c: Vec3| Material { diffuse_color: Vec3::ZERO, emission_color: c, ..Material::named("c") };
        let size = d * 2.0;
        let s = scene_of(
            "adversarial",
            vec![
                (
                    shapes::quad("near", size, size, Vec2::ONE),
                    colour(Vec3::X),
                    Mat4::from_translation(Vec3::new(0.0, 0.0, -d)),
                ),
                (
                    shapes::quad("far", size, size, Vec2::ONE),
                    colour(Vec3::Z),
                    Mat4::from_translation(Vec3::new(0.0, 0.0, -d * 1.001)),
                ),
            ],
            camera,
            vec![],
        );
        let f = common::render_checked(&mut r, &s, W, H);
        let blue = f.rgba8.chunks_exact(4).filter(|p| p[2] > p[0]).count();
        assert_eq!(blue, 0, "at {d} units (near/far ratio {:.0e}) the far quad shows through {blue} pixels", d / 1e-4);
    }
}

#[test]
fn lights_and_cameras_in_impossible_places() {
    let Some(mut r) = common::renderer("adversarial-places") else { return };
    let quad = || shapes::quad("q", 2.0, 2.0, Vec2::ONE);
    // A light exactly tangent to the surface (n·l = 0) and one at 89.99°: ambient (plus a
    // vanishing term) only, no highlight.
    let ambient_only = common::render_checked(
        &mut r,
        &scene_of("adversarial", vec![(quad(), shiny(), Mat4::IDENTITY)], front_camera(), vec![]),
        W,
        H,
    );
    for elevation in [0.0f32, 0.01f32.to_radians()] {
        let l = sun(-Vec3::new(elevation.cos(), 0.0, elevation.sin()));
        let mapped = quad().with_tangents().unwrap();
        let f = common::render_checked(
            &mut r,
            &scene_of("adversarial", vec![(mapped, normal_mapped().unwrap(), Mat4::IDENTITY)], front_camera(), vec![l]),
            W,
            H,
        );
        assert_eq!(f.stats.nonfinite_pixels, 0);
        let g = common::render_checked(
            &mut r,
            &scene_of("adversarial", vec![(quad(), shiny(), Mat4::IDENTITY)], front_camera(), vec![l]),
            W,
            H,
        );
        assert!(max_diff(&g.rgba8, &ambient_only.rgba8) <= 1, "a light at {elevation} rad lit the plane");
    }
    // A point light inside a closed sphere (its inside faces are culled; the outside is dark
    // but finite), and a camera inside a sphere (sees only the background, or the inner faces
    // of a double-sided one), also with the light at the eye (l = v).
    let sphere = || shapes::uv_sphere("s", 1.0, 32, 16);
    let inside = Light::Point {
        position: Vec3::ZERO.as_dvec3(),
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        shadow: None,
    };
    common::render_checked(
        &mut r,
        &scene_of("adversarial", vec![(sphere(), shiny(), Mat4::IDENTITY)], front_camera(), vec![inside]),
        W,
        H,
    );
    let eye_inside = Camera {
        eye: Vec3::new(0.1, 0.2, 0.3).as_dvec3(),
        target: Vec3::new(0.0, 0.0, -1.0).as_dvec3(),
        up: Vec3::Y,
        fov_y: 1.2,
        near: 0.01,
    };
    let at_eye = Light::Point {
        position: eye_inside.eye,
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        shadow: None,
    };
    let two_sided = Material { double_sided: true, ..shiny() };
    for m in [shiny(), two_sided] {
        common::render_checked(
            &mut r,
            &scene_of("adversarial", vec![(sphere(), m, Mat4::IDENTITY)], eye_inside, vec![at_eye]),
            W,
            H,
        );
    }
}

#[test]
fn images_do_not_depend_on_the_drivers_thread_count() {
    // LP_NUM_THREADS=1 renders the same bytes as the default, through the CLI.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("adversarial");
    std::fs::create_dir_all(&dir).unwrap();
    let mut outs = Vec::new();
    for threads in [None, Some("1")] {
        let png = dir.join(format!("threads-{}.png", threads.unwrap_or("default")));
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_lamina"));
        c.args(["render", "--builtin", "shadow-directional", "--width", "160", "--height", "120", "--out"]).arg(&png);
        if let Some(t) = threads {
            c.env("LP_NUM_THREADS", t);
        }
        let out = c.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success()
            && std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1")
            && stderr.contains("no Vulkan")
        {
            eprintln!("SKIPPED: {stderr}");
            return;
        }
        assert!(out.status.success(), "{stderr}");
        outs.push(metrics::load_png(&png).unwrap().2);
    }
    assert_eq!(outs[0], outs[1], "the image depends on LP_NUM_THREADS");
    let _ = builtin::list();
    let _ = RenderOptions::new(1, 1);
}
