//! Adversarial scenes for `lamina stress`: degenerate geometry and frames, extreme scales and
//! depth ranges, lights and cameras in impossible places, and the same scene far from the
//! origin. Each is rendered through the float path (every render counts the non-finite values
//! of its float target) with its check: none beyond finiteness, the f64 reference, or the same
//! scene at the origin.

use std::sync::Arc;

use glam::{DMat4, DVec3, Mat4, Vec2, Vec3};

use super::{RowKind, StressRow};
use crate::error::Result;
use crate::render::{RenderOptions, Renderer};
use crate::scene::{Camera, Light, MapKind, Material, Mesh, Object, Scene, Shadow, procedural, shapes};
use crate::{metrics, reference};

/// What an adversarial scene's image is checked against, beyond zero non-finite pixels and
/// zero validation messages.
pub enum Check {
    /// Nothing more: the scene has no closed form the table states (its test does).
    Finite,
    /// The f64 reference (one sample per pixel): mean FLIP at most the bound.
    Reference(f64),
    /// The same scene at the origin: mean FLIP at most the bound.
    Like(Box<Scene>, f64),
}

/// One adversarial scene.
pub struct StressScene {
    /// The row's name.
    pub name: String,
    /// The scene.
    pub scene: Scene,
    /// Its size.
    pub width: u32,
    /// Its size.
    pub height: u32,
    /// Its check.
    pub check: Check,
}

/// A scene of `objects` (mesh, material, transform) under `lights` with a dim ambient term
/// and a blue background.
pub fn scene_of(name: &str, objects: Vec<(Mesh, Material, Mat4)>, camera: Camera, lights: Vec<Light>) -> Scene {
    let mut s = Scene {
        lights,
        ambient_light: Vec3::splat(0.1),
        background: Vec3::new(0.0, 0.0, 0.3),
        ..Scene::new(name, camera)
    };
    for (mesh, material, t) in objects {
        s.materials.push(material);
        s.objects.push(Object::new(Arc::new(mesh), s.materials.len() - 1, t));
    }
    s
}

/// A camera 3 units in front of the origin, looking at it.
pub fn front_camera() -> Camera {
    Camera { eye: DVec3::new(0.0, 0.0, 3.0), target: DVec3::ZERO, up: Vec3::Y, fov_y: 0.8, near: 0.1 }
}

/// A white directional light shining along `direction`.
pub fn sun(direction: Vec3) -> Light {
    Light::Directional { direction, diffuse: Vec3::ONE, specular: Vec3::ONE, shadow: None }
}

/// A grey Blinn-Phong material with a sharp highlight.
pub fn shiny() -> Material {
    Material { specular_color: Vec3::splat(0.5), shininess: 64.0, ..Material::named("shiny") }
}

/// [`shiny`] with a tiled normal map.
pub fn normal_mapped() -> Result<Material> {
    let h = procedural::tile_height(64, 64);
    let n = procedural::normal_map_from_height("n", &h, 64, 64, 4.0)?;
    Ok(shiny().with_map(MapKind::Normal, Arc::new(n)))
}

/// A white point light at `position` with constant attenuation.
pub fn bulb(position: DVec3) -> Light {
    Light::Point {
        position,
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        shadow: None,
    }
}

/// A normal-mapped sphere on a tiled plane under a point light and a shadow-casting sun,
/// everything moved by `offset` (in f64): the large-world scene.
pub fn large_world(offset: DVec3) -> Result<Scene> {
    let h = procedural::tile_height(128, 128);
    let normal = Arc::new(procedural::normal_map_from_height("n", &h, 128, 128, 4.0)?);
    let sphere_m = Material { specular_color: Vec3::splat(0.5), shininess: 48.0, ..Material::named("sphere") }
        .with_map(MapKind::Normal, normal);
    let floor_m = Material { diffuse_color: Vec3::ONE, ..Material::named("floor") }
        .with_map(MapKind::Diffuse, Arc::new(procedural::tile_diffuse(128, 128)?));
    let at = |p: DVec3| DMat4::from_translation(offset + p);
    let floor = shapes::quad("floor", 6.0, 6.0, Vec2::splat(3.0));
    let lie = at(DVec3::new(0.0, -1.0, 0.0)) * DMat4::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    let camera = Camera {
        eye: offset + DVec3::new(0.5, 1.0, 4.0),
        target: offset + DVec3::new(0.0, -0.3, 0.0),
        up: Vec3::Y,
        fov_y: 0.8,
        near: 0.05,
    };
    Ok(Scene {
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
        materials: vec![sphere_m, floor_m],
        objects: vec![
            Object::new_f64(Arc::new(shapes::uv_sphere("s", 1.0, 64, 32).with_tangents()?), 0, at(DVec3::ZERO)),
            Object::new_f64(Arc::new(floor), 1, lie),
        ],
        ..Scene::new(format!("offset {offset}"), camera)
    })
}

/// The mean FLIP a large-world scene may differ from the origin one by.
pub const LARGE_WORLD_FLIP: f64 = 0.005;

/// Every adversarial scene of the table.
pub fn all() -> Result<Vec<StressScene>> {
    let (w, h) = (96, 72);
    let mut out = Vec::new();
    let mut add = |name: &str, scene: Scene, check: Check| {
        out.push(StressScene { name: name.into(), scene, width: w, height: h, check });
    };
    let lights = || vec![sun(Vec3::new(0.3, -0.5, -0.8))];
    let quad = || shapes::quad("q", 2.0, 2.0, Vec2::ONE);

    let mut flat_uv = quad();
    flat_uv.uvs.iter_mut().for_each(|uv| *uv = Vec2::splat(0.5));
    let objects = vec![(flat_uv.with_tangents()?, normal_mapped()?, Mat4::IDENTITY)];
    add(
        "scene: zero-area uv triangles, normal map",
        scene_of("zero-area uvs", objects, front_camera(), lights()),
        Check::Finite,
    );
    let mut mirrored = quad();
    mirrored.uvs.iter_mut().for_each(|uv| uv.x = 1.0 - uv.x);
    let objects = vec![(mirrored.with_tangents()?, normal_mapped()?, Mat4::IDENTITY)];
    add("scene: mirrored uvs, normal map", scene_of("mirrored uvs", objects, front_camera(), lights()), Check::Finite);
    for (label, scale) in [("non-unit (x3)", 3.0), ("zero-length", 0.0)] {
        let mut m = quad();
        m.normals.iter_mut().for_each(|n| *n *= scale);
        let objects = vec![(m, shiny(), Mat4::IDENTITY)];
        add(
            &format!("scene: {label} normals"),
            scene_of(label, objects, front_camera(), lights()),
            Check::Reference(0.01),
        );
    }
    let mut degenerate = quad();
    degenerate.positions.push(Vec3::new(-0.5, 0.5, 0.0));
    degenerate.normals.push(Vec3::Z);
    degenerate.uvs.push(Vec2::ZERO);
    let n = degenerate.positions.len() as u32 - 1;
    degenerate.indices.extend([0, 0, 0, 0, 1, 1, 0, n, 1]);
    let objects = vec![(degenerate, shiny(), Mat4::IDENTITY)];
    add(
        "scene: collinear and repeated-index triangles",
        scene_of("degenerate", objects, front_camera(), lights()),
        Check::Reference(0.01),
    );
    let tiny = Camera { eye: DVec3::new(0.0, 0.0, 3e-4), target: DVec3::ZERO, up: Vec3::Y, fov_y: 0.8, near: 1e-5 };
    let objects = vec![(shapes::uv_sphere("tiny", 5e-5, 48, 24), shiny(), Mat4::IDENTITY)];
    add("scene: sphere 1e-4 across", scene_of("tiny", objects, tiny, lights()), Check::Reference(0.02));
    let far = Camera { eye: DVec3::ZERO, target: DVec3::NEG_Z, up: Vec3::Y, fov_y: 0.8, near: 1e-4 };
    let emissive = |c: Vec3| Material { diffuse_color: Vec3::ZERO, emission_color: c, ..Material::named("c") };
    let d = 1e4f32;
    let objects = vec![
        (
            shapes::quad("near", 2.0 * d, 2.0 * d, Vec2::ONE),
            emissive(Vec3::X),
            Mat4::from_translation(Vec3::new(0.0, 0.0, -d)),
        ),
        (
            shapes::quad("far", 2.0 * d, 2.0 * d, Vec2::ONE),
            emissive(Vec3::Z),
            Mat4::from_translation(Vec3::new(0.0, 0.0, -d * 1.001)),
        ),
    ];
    add(
        "scene: near/far 1e8, surfaces 1e-3 apart",
        scene_of("depth range", objects, far, vec![]),
        Check::Reference(0.001),
    );
    for (label, elevation) in [("exactly tangent", 0.0f32), ("at 89.99 deg", 0.01f32.to_radians())] {
        let l = sun(-Vec3::new(elevation.cos(), 0.0, elevation.sin()));
        let objects = vec![(quad().with_tangents()?, normal_mapped()?, Mat4::IDENTITY)];
        add(
            &format!("scene: light {label}, normal map"),
            scene_of(label, objects, front_camera(), vec![l]),
            Check::Finite,
        );
    }
    let sphere = || shapes::uv_sphere("s", 1.0, 32, 16);
    let objects = vec![(sphere(), shiny(), Mat4::IDENTITY)];
    add(
        "scene: point light inside a sphere",
        scene_of("light inside", objects, front_camera(), vec![bulb(DVec3::ZERO)]),
        Check::Finite,
    );
    let inside = Camera {
        eye: DVec3::new(0.1, 0.2, 0.3),
        target: DVec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y: 1.2,
        near: 0.01,
    };
    let two_sided = Material { double_sided: true, ..shiny() };
    let objects = vec![(sphere(), two_sided, Mat4::IDENTITY)];
    add(
        "scene: camera and light inside a sphere",
        scene_of("eye inside", objects, inside, vec![bulb(inside.eye)]),
        Check::Finite,
    );
    // (Shininess 0 is refused by material validation, >= 1; the function rows cover it.)
    // A spot light on the ceiling, pointing down: the ceiling lies in the light's own plane
    // (clip w = 0 in its shadow map), and the floor receives its shadow.
    let spot = Light::Spot {
        position: DVec3::new(0.0, 1.0, 0.0),
        direction: Vec3::NEG_Y,
        diffuse: Vec3::splat(2.0),
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
        inner: 0.5,
        outer: 0.7,
        shadow: Some(Shadow { size: 256, ..Shadow::default() }),
    };
    let room = Camera {
        eye: DVec3::new(0.0, 0.2, 3.0),
        target: DVec3::new(0.0, 0.2, 0.0),
        up: Vec3::Y,
        fov_y: 1.2,
        near: 0.05,
    };
    let ceiling = Mat4::from_translation(Vec3::Y) * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let floor = Mat4::from_translation(Vec3::NEG_Y) * Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let objects = vec![
        (shapes::quad("ceiling", 6.0, 6.0, Vec2::ONE), shiny(), ceiling),
        (shapes::quad("floor", 6.0, 6.0, Vec2::ONE), shiny(), floor),
        (shapes::uv_sphere("ball", 0.3, 24, 12), shiny(), Mat4::IDENTITY),
    ];
    add(
        "scene: spot light in the ceiling's plane, shadows",
        scene_of("ceiling spot", objects, room, vec![spot]),
        Check::Finite,
    );

    let origin = large_world(DVec3::ZERO)?;
    let offsets = [
        ("(1e5, 1e5, 1e5)", DVec3::splat(1e5)),
        ("(1e6, 1e6, 1e6)", DVec3::splat(1e6)),
        ("1e6 + 0.3 (not an f32)", DVec3::new(1e6 + 0.3, -1e6 - 0.3, 1e6 + 0.3)),
    ];
    for (label, offset) in offsets {
        out.push(StressScene {
            name: format!("scene: large world at {label} vs origin"),
            scene: large_world(offset)?,
            width: 256,
            height: 192,
            check: Check::Like(Box::new(origin.clone()), LARGE_WORLD_FLIP),
        });
    }
    Ok(out)
}

/// Renders each scene and applies its check; one row per scene.
pub fn run(renderer: &mut Renderer, scenes: &[StressScene]) -> Result<Vec<StressRow>> {
    let mut rows = Vec::new();
    for s in scenes {
        let counters = renderer.validation().clone();
        let before = counters.errors() + counters.warnings();
        let opts = RenderOptions::new(s.width, s.height);
        let frame = renderer.render_offscreen(&s.scene, &opts)?;
        let (max_abs, bound) = match &s.check {
            Check::Finite => (0.0, 0.0),
            Check::Reference(bound) => {
                let truth = reference::render(&s.scene, s.width, s.height, 1)?;
                (f64::from(metrics::compare(&truth.rgba8, &frame.rgba8, s.width, s.height)?.flip_mean), *bound)
            }
            Check::Like(other, bound) => {
                let o = renderer.render_offscreen(other, &opts)?;
                (f64::from(metrics::compare(&o.rgba8, &frame.rgba8, s.width, s.height)?.flip_mean), *bound)
            }
        };
        let pixels = u64::from(s.width) * u64::from(s.height);
        rows.push(StressRow {
            name: s.name.clone(),
            kind: RowKind::Scene,
            inputs: pixels,
            non_finite: frame.stats.nonfinite_pixels,
            conditioned: if matches!(s.check, Check::Finite) { 0 } else { pixels },
            max_abs,
            max_rel: 0.0,
            bound,
            validation_messages: counters.errors() + counters.warnings() - before,
            worst: None,
        });
    }
    Ok(rows)
}
