//! Shadow mapping against exact visibility: the f64 reference's shadow rays, an unshadowed
//! render (no acne at any light angle, filter or map size), the contact point of a caster
//! (bounded peter-panning), all six faces of a point light's cube, the width of the edge each
//! percentage-closer kernel ramps (N/2 texels from 25 to 75 %), and the passes a frame
//! records (none without a shadow-casting light; a static map is reused; a flat caster that
//! cannot shadow anything is left out).

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use lamina::scene::{Camera, Light, Material, Object, Scene, Shadow, ShadowFilter, builtin, shapes};
use lamina::{RenderOptions, Shading, metrics, reference};

/// The built-in scene with the maps of its opaque materials removed: what is left to differ
/// from the reference is visibility (texture filtering is the accuracy issue's, not the
/// shadows').
fn untextured(name: &str) -> Scene {
    let mut s = builtin::build(name).unwrap();
    // (Alpha-tested materials keep theirs: their alpha cuts the shadow.)
    for m in s.materials.iter_mut().filter(|m| !matches!(m.alpha_mode, lamina::scene::AlphaMode::Mask { .. })) {
        m.maps = Default::default();
    }
    s
}

fn flip_vs_reference(r: &mut lamina::Renderer, scene: &Scene, w: u32, h: u32) -> f32 {
    let gpu = common::render_checked(r, scene, w, h);
    let truth = reference::render(scene, w, h, 1).unwrap();
    metrics::compare(&truth.rgba8, &gpu.rgba8, w, h).unwrap().flip_mean
}

#[test]
fn shadows_match_the_references_exact_shadow_rays() {
    let Some(mut r) = common::renderer("shadows-reference") else { return };
    for name in ["shadow-directional", "shadow-spot", "shadow-point", "shadow-alpha"] {
        let scene = untextured(name);
        let with = flip_vs_reference(&mut r, &scene, 256, 192);
        // The same comparison without shadows on either side: what the shadows add.
        let mut unshadowed = scene.clone();
        unshadowed.lights = unshadowed.lights.iter().map(|l| l.with_shadow(None)).collect();
        let without = flip_vs_reference(&mut r, &unshadowed, 256, 192);
        eprintln!("{name}: FLIP vs reference {with:.4} (unshadowed {without:.4})");
        assert!(with <= 0.02, "{name}: FLIP {with} vs the reference's shadow rays");
        // And the shadows are really there: without them the image is far from the reference's.
        let wrong = metrics::compare(
            &reference::render(&scene, 256, 192, 1).unwrap().rgba8,
            &common::render_checked(&mut r, &unshadowed, 256, 192).rgba8,
            256,
            192,
        )
        .unwrap()
        .flip_mean;
        assert!(
            wrong > 2.0 * with.max(0.005),
            "{name}: an unshadowed render is as close ({wrong}) as the shadowed one"
        );
    }
}

/// A grey plane facing +Z, lit by a sun at `elevation` above it, seen head-on.
fn lit_plane(elevation_deg: f32, shadow: Option<Shadow>) -> Scene {
    let e = elevation_deg.to_radians();
    Scene {
        name: format!("plane at {elevation_deg}°"),
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 3.0).as_dvec3(),
            target: Vec3::ZERO.as_dvec3(),
            up: Vec3::Y,
            fov_y: 0.9,
            near: 0.1,
        },
        lights: vec![Light::Directional {
            direction: -Vec3::new(e.cos() * 0.6, e.cos() * 0.8, e.sin()),
            diffuse: Vec3::splat(3.0),
            specular: Vec3::ZERO,
            shadow,
        }],
        ambient_light: Vec3::ZERO,
        background: Vec3::ZERO,
        materials: vec![Material { diffuse_color: Vec3::splat(0.8), ..Material::named("grey") }],
        objects: vec![Object::new(Arc::new(shapes::quad("plane", 4.0, 4.0, Vec2::ONE)), 0, Mat4::IDENTITY)],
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

#[test]
fn no_acne_at_any_light_angle_filter_or_size() {
    let Some(mut r) = common::renderer("shadows-acne") else { return };
    let (w, h) = (96, 72);
    for elevation in [5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0] {
        let plain = common::render_checked(&mut r, &lit_plane(elevation, None), w, h);
        for (filter, name) in ShadowFilter::ALL {
            for size in [256, 2048] {
                let s = Shadow { size, filter, ..Shadow::default() };
                let shadowed = common::render_checked(&mut r, &lit_plane(elevation, Some(s)), w, h);
                assert_eq!(shadowed.stats.shadow_maps_rendered, 1);
                let worst = plain.rgba8.iter().zip(&shadowed.rgba8).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
                assert!(worst <= 1, "acne at {elevation}° with {name} at {size}²: a pixel {worst} levels darker");
            }
        }
    }
}

#[test]
fn shadows_start_at_the_contact_point() {
    // A box (a thin wall) standing on the floor along x, the sun behind it at 30° and 45°: its
    // shadow on the floor must begin at the wall's foot. Seen from straight above, so each
    // image row is a fixed floor distance; the gap between foot and shadow is measured where
    // the reference (exact rays) has shadow and the render does not.
    let Some(mut r) = common::renderer("shadows-contact") else { return };
    let (w, h) = (256, 256);
    let fov = 0.8f32;
    let height = 6.0;
    for (size, elevation) in [(512, 30.0f32), (2048, 30.0), (512, 45.0), (2048, 45.0)] {
        let shadow = Shadow { size, ..Shadow::default() };
        let e = elevation.to_radians();
        let mut scene = lit_plane(45.0, None);
        scene.camera = Camera {
            eye: Vec3::new(0.0, height, 0.0).as_dvec3(),
            target: Vec3::ZERO.as_dvec3(),
            up: Vec3::NEG_Z,
            fov_y: fov,
            near: 0.1,
        };
        scene.lights[0] = Light::Directional {
            direction: Vec3::new(0.0, -e.sin(), e.cos()),
            diffuse: Vec3::splat(2.0),
            specular: Vec3::ZERO,
            shadow: Some(shadow),
        };
        let floor = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        scene.objects = vec![
            Object::new(Arc::new(shapes::quad("floor", 4.0, 4.0, Vec2::ONE)), 0, floor),
            Object::new(
                Arc::new(shapes::cube("wall", 1.0)),
                0,
                Mat4::from_translation(Vec3::new(0.0, 0.4, -0.5)) * Mat4::from_scale(Vec3::new(2.0, 0.8, 0.05)),
            ),
        ];
        let gpu = common::render_checked(&mut r, &scene, w, h);
        let truth = reference::render(&scene, w, h, 1).unwrap();
        let world_per_px = 2.0 * height * (fov / 2.0).tan() / h as f32;
        // The map covers the receivers' bounding sphere (radius ≤ 2√2 · 2^(1/8)).
        let texel = 2.0 * 2.0 * 2f32.sqrt() * 2f32.powf(0.125) / size as f32;
        let lum = |img: &[u8], x: u32, y: u32| img[((y * w + x) * 4) as usize];
        let mut worst_gap = 0u32;
        for x in (w / 2 - 40)..(w / 2 + 40) {
            // Rows below the wall's foot (toward +z, the shadow side), from the foot down.
            let foot = (h as f32 / 2.0 + (-0.5 + 0.025) / world_per_px).ceil() as u32 + 1;
            let shadowed = |img: &[u8], y: u32| lum(img, x, y) < 100;
            let gap = (foot..h).take_while(|&y| shadowed(&truth.rgba8, y) && !shadowed(&gpu.rgba8, y)).count();
            worst_gap = worst_gap.max(gap as u32);
        }
        let gap_texels = worst_gap as f32 * world_per_px / texel;
        eprintln!("contact at {size}², {elevation}°: gap {worst_gap} px = {gap_texels:.2} texels");
        assert!(
            gap_texels <= 2.0,
            "peter-panning at {size}², {elevation}°: {gap_texels} texels between foot and shadow"
        );
    }
}

#[test]
fn a_point_lights_six_faces_all_shadow_right() {
    // A lamp in the middle of a closed room with a small cube on each axis: each wall shows
    // one cube's shadow. Two views from opposite corners see all six walls.
    let Some(mut r) = common::renderer("shadows-point") else { return };
    let shadow = Shadow { size: 512, filter: ShadowFilter::Pcf3, ..Shadow::default() };
    let mut scene = lit_plane(45.0, None);
    scene.lights = vec![Light::Point {
        position: Vec3::ZERO.as_dvec3(),
        diffuse: Vec3::splat(4.0),
        specular: Vec3::ZERO,
        attenuation: Vec3::new(1.0, 0.0, 0.1),
        shadow: Some(shadow),
    }];
    scene.objects.clear();
    let faces = [
        Mat4::from_rotation_y(-std::f32::consts::FRAC_PI_2),
        Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2),
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        Mat4::from_rotation_y(std::f32::consts::PI),
        Mat4::IDENTITY,
    ];
    // Wall k faces the centre from axis k (quads face +Z before rotation).
    let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    for (axis, turn) in axes.into_iter().zip(faces) {
        let wall = Mat4::from_translation(axis * 2.0) * turn;
        scene.objects.push(Object::new(Arc::new(shapes::quad("wall", 4.0, 4.0, Vec2::ONE)), 0, wall));
        let cube = Mat4::from_translation(axis * 0.8 + Vec3::splat(0.05)) * Mat4::from_rotation_y(0.3);
        scene.objects.push(Object::new(Arc::new(shapes::cube("cube", 0.3)), 0, cube));
    }
    for eye in [Vec3::new(1.7, 1.7, 1.7), Vec3::new(-1.7, -1.7, -1.7)] {
        let mut view = scene.clone();
        view.camera = Camera { fov_y: 1.6, near: 0.05, ..Camera::looking_at(eye, Vec3::ZERO) };
        view.camera.up = if eye.x > 0.0 { Vec3::Y } else { Vec3::NEG_Y };
        let flip = flip_vs_reference(&mut r, &view, 192, 192);
        eprintln!("point light seen from {eye}: FLIP vs reference {flip:.4}");
        assert!(flip <= 0.03, "point-light shadows from {eye}: FLIP {flip}");
    }
}

#[test]
fn passes_are_skipped_and_static_maps_reused() {
    let Some(mut r) = common::renderer("shadows-passes") else { return };
    // No shadow-casting light: no shadow pass at all.
    let plain = common::render_checked(&mut r, &builtin::build("lecture").unwrap(), 64, 48);
    assert!(!plain.stats.passes.iter().any(|p| p.starts_with("shadow")), "{:?}", plain.stats.passes);
    assert_eq!((plain.stats.shadow_maps_rendered, plain.stats.shadow_maps_reused), (0, 0));

    // A static scene over four frames: one map pass, three reuses, timed per pass.
    let scene = builtin::build("shadow-spot").unwrap();
    let opts = RenderOptions::new(64, 48).frames(4);
    let mut prepared = r.prepare(scene.clone(), Shading::Specialized).unwrap();
    let first = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!((first.stats.shadow_maps_rendered, first.stats.shadow_maps_reused), (1, 3));
    assert!(first.stats.pass_ms.contains_key("shadow L0") && first.stats.pass_ms.contains_key("main"));
    // Rendered again unchanged: the map is still valid.
    let again = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!((again.stats.shadow_maps_rendered, again.stats.shadow_maps_reused), (0, 4));
    assert_eq!(again.rgba8, first.rgba8);
    // A spot light's map does not depend on the camera...
    let mut cam = scene.camera;
    cam.eye += glam::DVec3::new(0.3, 0.0, 0.0);
    prepared.set_camera(cam).unwrap();
    let moved = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!(moved.stats.shadow_maps_rendered, 0, "camera moved, light and casters did not");
    // ...but a moving caster re-renders it, once.
    prepared.set_transform(2, Mat4::from_translation(Vec3::new(-1.2, 0.75, -0.2))).unwrap();
    let caster = r.render_prepared(&mut prepared, &opts).unwrap();
    assert_eq!((caster.stats.shadow_maps_rendered, caster.stats.shadow_maps_reused), (1, 3));
    common::assert_clean(&r);
    drop(prepared);
    // (Dropped resources are freed behind the frames that used them: the next render
    // collects them.)
    r.render_offscreen(&builtin::build("lecture").unwrap(), &RenderOptions::new(8, 8)).unwrap();
    assert_eq!(r.allocation_report(), (0, 0));
}

#[test]
fn casters_outside_a_layers_volume_are_not_drawn_into_it() {
    let Some(mut r) = common::renderer("shadows-culling") else { return };
    // The spot light's frustum holds the floor, three pillars and the ball: five casters.
    let scene = builtin::build("shadow-spot").unwrap();
    let base = common::render_checked(&mut r, &scene, 64, 48).stats.shadow_casters_drawn;
    assert_eq!(base, 5);
    // A cube behind the light (outside its cone) and one inside it: only the latter is drawn.
    let mut more = scene.clone();
    let cube = Arc::new(shapes::cube("cube", 0.3));
    more.objects.push(Object::new(cube.clone(), 1, Mat4::from_translation(Vec3::new(0.0, 4.5, 4.5))));
    more.objects.push(Object::new(cube, 1, Mat4::from_translation(Vec3::new(0.3, 0.15, 0.6))));
    assert_eq!(common::render_checked(&mut r, &more, 64, 48).stats.shadow_casters_drawn, base + 1);
    // A point light's six faces: each caster is drawn into the faces it touches only.
    let point = builtin::build("shadow-point").unwrap();
    let drawn = common::render_checked(&mut r, &point, 64, 48).stats.shadow_casters_drawn;
    let n = point.objects.len() as u32;
    assert!(drawn > n && drawn < 6 * n, "{drawn} draws for {n} casters over six faces");
}

#[test]
fn maps_with_displaced_casters_follow_the_camera() {
    // A displaced caster's surface is tessellated for the camera's view, so a spot map holding
    // one is rendered again when the camera moves (a plain caster's is not: see above).
    let Some(mut r) = common::renderer("shadows-displaced") else { return };
    let mut scene = builtin::build("displacement").unwrap();
    scene.lights = vec![Light::Spot {
        position: glam::DVec3::new(3.0, 2.0, 3.0),
        direction: Vec3::new(-1.0, -0.6, -1.0),
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        inner: 0.6,
        outer: 0.8,
        shadow: Some(Shadow::default()),
    }];
    let opts = RenderOptions::new(64, 48).frames(2);
    let mut prepared = r.prepare(scene.clone(), Shading::Specialized).unwrap();
    assert_eq!(r.render_prepared(&mut prepared, &opts).unwrap().stats.shadow_maps_rendered, 1);
    assert_eq!(r.render_prepared(&mut prepared, &opts).unwrap().stats.shadow_maps_rendered, 0, "nothing moved");
    let mut cam = scene.camera;
    cam.eye += glam::DVec3::new(0.4, 0.0, 0.0);
    prepared.set_camera(cam).unwrap();
    assert_eq!(r.render_prepared(&mut prepared, &opts).unwrap().stats.shadow_maps_rendered, 1, "the camera moved");
    common::assert_clean(&r);
    drop(prepared);
    r.render_offscreen(&builtin::build("lecture").unwrap(), &RenderOptions::new(8, 8)).unwrap();
    assert_eq!(r.allocation_report(), (0, 0));
}

#[test]
fn non_casters_and_non_receivers_are_honoured() {
    let Some(mut r) = common::renderer("shadows-flags") else { return };
    let scene = untextured("shadow-directional");
    let base = common::render_checked(&mut r, &scene, 128, 96);
    // Nothing casts: the image is the unshadowed one.
    let mut none_cast = scene.clone();
    none_cast.objects.iter_mut().for_each(|o| o.casts_shadows = false);
    let mut unshadowed = scene.clone();
    unshadowed.lights = unshadowed.lights.iter().map(|l| l.with_shadow(None)).collect();
    let plain = common::render_checked(&mut r, &unshadowed, 128, 96);
    assert_eq!(common::render_checked(&mut r, &none_cast, 128, 96).rgba8, plain.rgba8);
    // Nothing receives: unshadowed as well.
    let mut none_receive = scene.clone();
    none_receive.objects.iter_mut().for_each(|o| o.receives_shadows = false);
    assert_eq!(common::render_checked(&mut r, &none_receive, 128, 96).rgba8, plain.rgba8);
    assert_ne!(base.rgba8, plain.rgba8, "the scene has shadows to lose");
    // And the reference agrees with both flags.
    for s in [&none_cast, &none_receive] {
        let truth = reference::render(s, 128, 96, 1).unwrap();
        let unshadowed_truth = reference::render(&unshadowed, 128, 96, 1).unwrap();
        assert_eq!(truth.rgba8, unshadowed_truth.rgba8);
    }
}

/// `showcase`'s wall is flat, the sun is in front of it and the only other receiver, the
/// sphere, too: the wall cannot shadow anything, so the sun's pass leaves it out, and the
/// image is exactly the one where the wall casts no shadow at all. With the sun behind the
/// wall, or the sphere behind it, the wall can shadow, and is drawn.
#[test]
fn flat_casters_that_cannot_shadow_anything_are_left_out() {
    let Some(mut r) = common::renderer("shadows-idle") else { return };
    let scene = builtin::build("showcase").unwrap();
    assert_eq!(scene.objects.len(), 2, "the wall and the sphere");
    let (w, h) = (96, 72);
    let culled = common::render_checked(&mut r, &scene, w, h);
    assert_eq!(culled.stats.shadow_casters_drawn, 1, "the sphere alone");
    let mut wall_casts_none = scene.clone();
    wall_casts_none.objects[0].casts_shadows = false;
    assert_eq!(common::render_checked(&mut r, &wall_casts_none, w, h).rgba8, culled.rgba8);
    // The sphere still shadows the wall: without shadows the image differs.
    let mut unshadowed = scene.clone();
    unshadowed.lights = unshadowed.lights.iter().map(|l| l.with_shadow(None)).collect();
    assert_ne!(common::render_checked(&mut r, &unshadowed, w, h).rgba8, culled.rgba8);
    // The sun behind the wall (it lights the sphere through it, without its shadow).
    let mut behind = scene.clone();
    for l in &mut behind.lights {
        if let Light::Directional { direction, .. } = l {
            direction.z = -direction.z;
        }
    }
    assert_eq!(common::render_checked(&mut r, &behind, w, h).stats.shadow_casters_drawn, 2);
    // The sphere behind the wall, where the wall's shadow falls.
    let mut hidden = scene.clone();
    hidden.objects[1].transform = glam::DMat4::from_translation(glam::DVec3::new(0.9, -0.5, -1.5));
    assert_eq!(common::render_checked(&mut r, &hidden, w, h).stats.shadow_casters_drawn, 2);
}

fn load(test: &str, text: &str) -> lamina::Result<Scene> {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("shadows").join(test);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    lamina::scene::file::load_scene(&path, &Default::default())
}

const OBJECTS: &str = r#"
[[objects]]
shape = "quad"
size = 4
rotate_deg = [-90, 0, 0]
receives_shadows = true

[[objects]]
shape = "cube"
size = 1
translate = [0, 0.5, 0]
casts_shadows = false
receives_shadows = false
"#;

#[test]
fn scene_files_say_who_casts_and_how() {
    let s = load(
        "keys",
        &format!(
            r#"
[[lights]]
type = "directional"
direction = [0.3, -1, -0.2]
shadow = {{ size = 1024, filter = "pcf5", bias_texels = 2.0, cascades = 3 }}

[[lights]]
type = "point"
position = [0, 3, 0]
casts_shadows = true

[[lights]]
type = "spot"
position = [0, 3, 0]
direction = [0, -1, 0]
inner_deg = 20
outer_deg = 30
{OBJECTS}"#
        ),
    )
    .unwrap();
    let want = Shadow { size: 1024, filter: ShadowFilter::Pcf5, bias_texels: 2.0, cascades: 3, ..Shadow::default() };
    assert_eq!(s.lights[0].shadow(), Some(&want));
    assert_eq!(s.lights[1].shadow(), Some(&Shadow::default()), "casts_shadows alone: the defaults");
    assert_eq!(s.lights[2].shadow(), None, "lights cast no shadows unless asked");
    assert!(s.objects[0].casts_shadows && s.objects[0].receives_shadows);
    assert!(!s.objects[1].casts_shadows && !s.objects[1].receives_shadows);

    for (light, why) in [
        (
            r#"type = "directional"
direction = [0, -1, 0]
shadow = { filter = "pcf9" }"#,
            "pcf9",
        ),
        (
            r#"type = "point"
position = [0, 3, 0]
shadow = { cascades = 2 }"#,
            "cascades 2",
        ),
        (
            r#"type = "directional"
direction = [0, -1, 0]
shadow = { size = 8 }"#,
            "size 8",
        ),
        (
            r#"type = "directional"
direction = [0, -1, 0]
casts_shadows = false
shadow = { size = 512 }"#,
            "casts_shadows = false",
        ),
        (
            r#"type = "directional"
direction = [0, -1, 0]
shadow = { sise = 512 }"#,
            "sise",
        ),
    ] {
        let e = load("bad", &format!("[[lights]]\n{light}\n{OBJECTS}")).unwrap_err().to_string();
        assert!(e.contains("scene.toml") && e.contains(why), "{why}: {e}");
    }
}

/// Where along `row` (linear values, pixel centres at x + 0.5) the visibility `row / lit`
/// first reaches `level`, interpolated between pixels.
fn crossing(row: &[f64], lit: f64, level: f64) -> f64 {
    let v: Vec<f64> = row.iter().map(|c| c / lit).collect();
    let i = v.windows(2).position(|p| p[0] < level && p[1] >= level).expect("the visibility crosses the level");
    i as f64 + 0.5 + (level - v[i]) / (v[i + 1] - v[i])
}

#[test]
fn percentage_closer_kernels_ramp_a_straight_edge_over_their_width() {
    // A sun straight above a plane, and a caster over the half x < 0 just in front of the
    // camera (nearer than its near plane, so the camera does not see it): the shadow's edge
    // is a straight line at x = 0. A map texel's depth is the caster's where its centre lies
    // under it, so one hardware lookup ramps the visibility linearly over one texel, and the
    // mean of N lookups a texel apart over N texels: the 25–75 % width of the edge is N/2
    // texels, whatever the map's scale on the screen — so pcf5 and pcf7 are 5/3 and 7/3 of
    // pcf3, and one lookup 1/3. (Gathered in 2 × 2 blocks, the kernels must weigh their
    // texels exactly as the lookups did.)
    let Some(mut r) = common::renderer("shadows-kernel-width") else { return };
    let (w, h) = (256, 192);
    let mut widths = Vec::new();
    for filter in [ShadowFilter::Hardware, ShadowFilter::Pcf3, ShadowFilter::Pcf5, ShadowFilter::Pcf7] {
        let shadow = Shadow { size: 64, filter, ..Shadow::default() };
        let mut s = lit_plane(90.0, Some(shadow));
        if let Light::Directional { diffuse, direction, .. } = &mut s.lights[0] {
            *diffuse = Vec3::splat(0.5);
            *direction = Vec3::NEG_Z;
        }
        let caster = shapes::quad("caster", 4.0, 8.0, Vec2::ONE);
        s.objects.push(Object::new(Arc::new(caster), 0, Mat4::from_translation(Vec3::new(-2.0, 0.0, 2.95))));
        let frame = common::render_linear(&mut r, &s, w, h);
        let y = h as usize / 2;
        let row: Vec<f64> = (0..w as usize).map(|x| f64::from(frame.linear[(y * w as usize + x) * 4])).collect();
        let lit = row[w as usize - 8];
        assert!((row[8]).abs() < 1e-3 * lit && lit > 0.1, "not a shadow edge: {} .. {lit}", row[8]);
        let width = crossing(&row, lit, 0.75) - crossing(&row, lit, 0.25);
        eprintln!("{filter:?}: 25-75 % width {width:.2} px");
        widths.push(width);
    }
    let pcf3 = widths[1];
    for (width, n) in widths.iter().zip([1.0, 3.0, 5.0, 7.0]) {
        let ratio = width / pcf3;
        assert!((ratio - n / 3.0).abs() < 0.08 * n / 3.0, "{n}x{n}: width {width:.2} px, {ratio:.3} of pcf3's");
    }
}
