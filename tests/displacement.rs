//! Tessellated displacement: the silhouette of a displaced sheet follows the analytic height
//! profile within a pixel, shared edges do not crack, and materials without displacement get
//! no tessellation.

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use lamina::reference::{Mode, render_mode};
use lamina::scene::{Camera, Displacement, Light, MapKind, Material, Object, Scene, TextureMap, shapes};

const TEX: u32 = 512;
const DEPTH: f32 = 0.1;

/// h(u) = 0.5 + 0.5·sin(4πu): two ridges across u, constant along v.
fn profile(u: f64) -> f64 {
    0.5 + 0.5 * (4.0 * std::f64::consts::PI * u).sin()
}

fn height_map(f: impl Fn(f64, f64) -> f64) -> TextureMap {
    common::height_map(TEX, f)
}

/// An emissive white sheet with a displacement map, on black.
fn scene(map: TextureMap, object: Mat4, camera: Camera, cells: [u32; 2]) -> Scene {
    let mut m = Material {
        diffuse_color: Vec3::ZERO,
        emission_color: Vec3::ONE,
        displacement: Some(Displacement { scale: DEPTH, ..Displacement::default() }),
        double_sided: true,
        ..Material::named("displaced")
    };
    m.set_map(MapKind::Bump, Some(map));
    let sheet = shapes::grid("sheet", 1.0, 1.0, Vec2::ONE, cells).with_tangents().unwrap();
    Scene {
        name: "displaced sheet".into(),
        camera,
        lights: vec![Light::Directional {
            direction: Vec3::NEG_Y,
            diffuse: Vec3::ONE,
            specular: Vec3::ZERO,
            shadow: None,
        }],
        ambient_light: Vec3::ZERO,
        background: Vec3::ZERO,
        materials: vec![m],
        objects: vec![Object::new(Arc::new(sheet), 0, object)],
        environment: None,
        sky: false,
        anisotropy: 1,
        lod_bias: lamina::scene::DEFAULT_LOD_BIAS,
        pack_maps: true,
        srgb_storage: Default::default(),
        texel_aa: true,
        warnings: Vec::new(),
    }
}

/// The sheet of [`scene`] seen from far away and a little above, through a narrow field of
/// view: the unit sheet lies in the XZ plane (facing +Y), its surface displaced to
/// y(x) = −DEPTH·(1 − h(x + 0.5)), so the top of each image column is the far edge's profile
/// there.
fn far_edge_scene() -> Scene {
    let camera = Camera {
        eye: Vec3::new(0.0, 1.5, 40.0).as_dvec3(),
        target: Vec3::new(0.0, -0.05, -0.5).as_dvec3(),
        up: Vec3::Y,
        fov_y: 2.0 * (0.4f32 / 40.0).atan(),
        near: 1.0,
    };
    let lie = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    scene(height_map(|u, _| profile(u)), lie, camera, [16, 4])
}

/// How far (pixels) the top lit pixel of each column of a `w`×`h` image of
/// [`far_edge_scene`] strays from the analytic edge (the profile projected through the same
/// camera), at most, and over how many columns.
fn silhouette_error(s: &Scene, w: u32, h: u32, lit: impl Fn(u32, u32) -> bool) -> (f64, u32) {
    // The far edge's profile in pixels, densely sampled.
    let view_proj = (s.camera.projection(w as f32 / h as f32) * s.camera.view()).as_dmat4();
    let edge: Vec<(f64, f64)> = (0..=20000)
        .map(|k| {
            let x = -0.5 + f64::from(k) / 20000.0;
            let y = -f64::from(DEPTH) * (1.0 - profile(x + 0.5));
            let c = view_proj.project_point3(glam::DVec3::new(x, y, -0.5));
            ((c.x + 1.0) * 0.5 * f64::from(w), (1.0 - c.y) * 0.5 * f64::from(h))
        })
        .collect();
    let (mut worst, mut columns) = (0.0f64, 0);
    for x in 0..w {
        let cx = f64::from(x) + 0.5;
        // The analytic edge's row at this column's centre (the samples are monotonic in x).
        let Some(k) = edge.windows(2).position(|p| p[0].0 <= cx && cx < p[1].0) else { continue };
        let (a, b) = (edge[k], edge[k + 1]);
        if k < 200 || k > edge.len() - 200 {
            continue; // the sheet's side edges
        }
        let row = a.1 + (b.1 - a.1) * (cx - a.0) / (b.0 - a.0);
        let Some(top) = (0..h).find(|&y| lit(x, y)) else { panic!("column {x} is empty") };
        // Ideal coverage: the first pixel whose centre is below the edge, top + 0.5 in
        // [row, row + 1). How far outside that the render is:
        let dev = f64::from(top) + 0.5 - row;
        worst = worst.max((-dev).max(dev - 1.0)).max(0.0);
        columns += 1;
    }
    (worst, columns)
}

#[test]
fn the_silhouette_follows_the_height_profile_within_a_pixel() {
    let Some(mut r) = common::renderer("displacement-silhouette") else { return };
    let (w, h) = (320u32, 160u32);
    let s = far_edge_scene();
    let frame = common::render_checked(&mut r, &s, w, h);
    assert!(frame.stats.variants.iter().all(|v| v.contains("displaced")), "{:?}", frame.stats.variants);
    let (worst, columns) = silhouette_error(&s, w, h, |x, y| frame.rgba8[((y * w + x) * 4) as usize] > 127);
    eprintln!("silhouette over {columns} columns: at most {worst:.2} px from the analytic profile");
    assert!(columns > 150, "only {columns} columns measured");
    assert!(worst <= 1.0, "the silhouette strays {worst:.2} px from the profile");
}

/// The references evaluate the displaced surface itself: one ray through each pixel centre
/// (`match`) covers exactly the pixels whose centres lie below the analytic edge, up to the
/// pieces' linearisation (1/512 of the sheet, far under a pixel here).
#[test]
fn the_references_displace_the_surface_to_the_analytic_profile() {
    let (w, h) = (320u32, 160u32);
    let s = far_edge_scene();
    let reference = render_mode(&s, w, h, Mode::Match, 1).unwrap();
    let (worst, columns) = silhouette_error(&s, w, h, |x, y| reference.linear[(y * w + x) as usize].x > 0.5);
    eprintln!("reference silhouette over {columns} columns: at most {worst:.3} px from the analytic profile");
    assert!(columns > 150, "only {columns} columns measured");
    assert!(worst <= 0.05, "the reference's silhouette strays {worst:.3} px from the profile");
    // Without displacement the sheet's far edge is straight, a whole depth above the profile's
    // troughs: the check above can tell the two apart.
    let mut flat = s.clone();
    flat.materials[0].displacement = None;
    let flat = render_mode(&flat, w, h, Mode::Match, 1).unwrap();
    let (flat_worst, _) = silhouette_error(&s, w, h, |x, y| flat.linear[(y * w + x) as usize].x > 0.5);
    assert!(flat_worst > 3.0, "the undisplaced edge is only {flat_worst:.2} px off the profile");
}

#[test]
fn shared_edges_do_not_crack() {
    // A bumpy sheet seen obliquely (so neighbouring triangles get different levels): every
    // pixel well inside its outline is covered.
    let Some(mut r) = common::renderer("displacement-cracks") else { return };
    let (w, h) = (256u32, 256u32);
    let camera = Camera {
        eye: Vec3::new(0.9, 0.6, 1.1).as_dvec3(),
        target: Vec3::ZERO.as_dvec3(),
        up: Vec3::Y,
        fov_y: 0.9,
        near: 0.05,
    };
    let bumps = |u: f64, v: f64| 0.5 + 0.25 * (9.0 * u).sin() * (7.0 * v).cos() + 0.25 * (23.0 * (u + v)).sin();
    let s = scene(height_map(bumps), Mat4::IDENTITY, camera, [6, 5]);
    let frame = common::render_checked(&mut r, &s, w, h);
    let view_proj = s.camera.projection(1.0) * s.camera.view();
    let to_px = |p: Vec3| {
        let c = view_proj.project_point3(p);
        Vec2::new((c.x + 1.0) * 0.5 * w as f32, (1.0 - c.y) * 0.5 * h as f32)
    };
    // The sheet's corners shrunk toward its centre by a tenth (the displaced outline moves by
    // at most DEPTH along z, well inside that margin).
    let corners = [(-0.4, 0.4), (0.4, 0.4), (0.4, -0.4), (-0.4, -0.4)].map(|(x, y)| to_px(Vec3::new(x, y, 0.0)));
    let inside = |p: Vec2| {
        (0..4).all(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % 4]);
            (b - a).perp_dot(p - a) <= 0.0
        }) || (0..4).all(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % 4]);
            (b - a).perp_dot(p - a) >= 0.0
        })
    };
    let mut holes = 0;
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            if inside(Vec2::new(x as f32 + 0.5, y as f32 + 0.5)) {
                covered += 1;
                if frame.rgba8[((y * w + x) * 4) as usize] < 127 {
                    holes += 1;
                }
            }
        }
    }
    assert!(covered > 5000, "the outline covers only {covered} pixels");
    assert_eq!(holes, 0, "{holes} background pixels inside the displaced sheet");
}

#[test]
fn without_displacement_there_is_no_tessellation() {
    let Some(mut r) = common::renderer("displacement-skip") else { return };
    let s = lamina::scene::builtin::build("displacement").unwrap();
    let f = common::render_checked(&mut r, &s, 96, 72);
    let displaced: Vec<_> = f.stats.variants.iter().filter(|v| v.contains("+displaced")).collect();
    assert_eq!(displaced.len(), 1, "{:?}", f.stats.variants);
    let plain = common::render_checked(&mut r, &lamina::scene::builtin::build("parallax").unwrap(), 96, 72);
    assert!(plain.stats.variants.iter().all(|v| !v.contains("displaced")), "{:?}", plain.stats.variants);
}

#[test]
fn a_displaced_casters_shadow_map_is_redrawn_when_the_render_scale_changes_its_tessellation() {
    let Some(mut r) = common::renderer("displacement-shadow-scale") else { return };
    let scene = lamina::scene::builtin::build("displacement").unwrap();
    let mut prepared = r.prepare(scene, lamina::Shading::Specialized).unwrap();
    let at = |scale: u32| lamina::RenderOptions::new(64, 48).frames(2).supersample(scale);
    let counts = |f: &lamina::Frame| (f.stats.shadow_maps_rendered, f.stats.shadow_maps_reused);
    // The casters tessellate for the pixels drawn: at 2x their triangles are others, so the
    // map kept from 1x is stale (and kept again while the scale stays).
    assert_eq!(counts(&r.render_prepared(&mut prepared, &at(1)).unwrap()), (1, 1));
    assert_eq!(counts(&r.render_prepared(&mut prepared, &at(1)).unwrap()), (0, 2));
    assert_eq!(counts(&r.render_prepared(&mut prepared, &at(2)).unwrap()), (1, 1), "map reused across scales");
    assert_eq!(counts(&r.render_prepared(&mut prepared, &at(2)).unwrap()), (0, 2));
    common::assert_clean(&r);
}
