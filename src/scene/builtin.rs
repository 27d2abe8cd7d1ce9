//! Scenes that ship with lamina, built entirely in code (procedural textures, primitive
//! meshes), so a render needs no asset files and is byte-for-byte reproducible.
//!
//! A built-in scene is a complete [`Scene`]: camera, lights and materials are fixed, and the
//! camera is framed for a 4:3 image. Colours are linear RGB; texture bytes are sRGB (colour
//! maps) or linear (normal maps) as their [`ColorSpace`](super::ColorSpace) says.

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::{Camera, Light, Material, Object, Scene, procedural, shapes};
use crate::Error;

/// A built-in scene's name (as typed on the command line) and a one-line description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltinInfo {
    /// The name [`build`] accepts.
    pub name: &'static str,
    /// What the scene shows and what it exercises.
    pub description: &'static str,
}

/// The scene rendered when none is named.
pub const DEFAULT: &str = "showcase";

static BUILTINS: [BuiltinInfo; 1] = [BuiltinInfo {
    name: "showcase",
    description: "a normal-mapped brick wall and a dimpled enamel sphere under one warm \
                  directional light from the upper left (procedural maps, MikkTSpace tangents)",
}];

/// All built-in scenes, the default first.
pub fn list() -> &'static [BuiltinInfo] {
    &BUILTINS
}

/// Builds the built-in scene called `name`; an unknown name is an error listing the known
/// ones.
pub fn build(name: &str) -> crate::Result<Scene> {
    match name {
        "showcase" => showcase(),
        _ => {
            let known: Vec<String> = list().iter().map(|b| format!("`{}`", b.name)).collect();
            let msg =
                format!("unknown built-in scene `{name}` (known: {}); `lamina scenes` lists them", known.join(", "));
            Err(Error::invalid("scene", msg))
        }
    }
}

/// The default scene: a 6 × 4 brick wall in the z = 0 plane, a radius-1 sphere in front of
/// it at the lower right, lit from the upper left front so every brick bevel and dimple rim
/// catches light on one side and falls into shade on the other — a wrong tangent frame or a
/// flipped normal-map channel is visible at a glance.
fn showcase() -> crate::Result<Scene> {
    let wall = shapes::quad("brick wall", 6.0, 4.0, Vec2::new(3.0, 2.0)).with_tangents()?;
    let sphere = shapes::uv_sphere("dimpled sphere", 1.0, 64, 32).with_tangents()?;
    let objects = vec![
        Object { mesh: Arc::new(wall), material: 0, transform: Mat4::IDENTITY },
        Object { mesh: Arc::new(sphere), material: 1, transform: Mat4::from_translation(Vec3::new(0.9, -0.5, 1.5)) },
    ];
    let scene = Scene {
        name: "showcase".into(),
        camera: Camera {
            eye: Vec3::new(0.0, 0.6, 6.5),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 45f32.to_radians(),
            near: 0.1,
        },
        lights: vec![Light::Directional {
            direction: Vec3::new(0.4, -0.5, -0.75).normalize(),
            diffuse: Vec3::new(1.0, 0.97, 0.9),
            specular: Vec3::ONE,
        }],
        ambient_light: Vec3::splat(0.08),
        background: Vec3::new(0.02, 0.025, 0.035),
        materials: vec![brick_material()?, dimple_material()?],
        objects,
    };
    scene.validate()?;
    Ok(scene)
}

/// Rough fired clay: the colour comes from the map (factor 1), a faint broad highlight.
fn brick_material() -> crate::Result<Material> {
    const SIZE: u32 = 512;
    let height = procedural::brick_height(SIZE, SIZE);
    let normal = procedural::normal_map_from_height("brick normal", &height, SIZE, SIZE, 5.0)?;
    Ok(Material {
        name: "brick".into(),
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.06),
        ambient_color: Vec3::ONE,
        shininess: 12.0,
        diffuse_map: Some(Arc::new(procedural::brick_diffuse(SIZE, SIZE)?)),
        normal_map: Some(Arc::new(normal)),
    })
}

/// Glossy enamel. The maps are 2:1 like the sphere's uv layout (u spans the circumference,
/// twice the pole-to-pole length), so the dimples come out round at the equator.
fn dimple_material() -> crate::Result<Material> {
    const W: u32 = 1024;
    const H: u32 = 512;
    let height = procedural::dimple_height(W, H);
    let normal = procedural::normal_map_from_height("dimple normal", &height, W, H, 4.0)?;
    Ok(Material {
        name: "enamel".into(),
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.4),
        ambient_color: Vec3::ONE,
        shininess: 48.0,
        diffuse_map: Some(Arc::new(procedural::dimple_diffuse(W, H)?)),
        normal_map: Some(Arc::new(normal)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn showcase_is_valid_and_the_default() {
        let scene = build(DEFAULT).unwrap();
        scene.validate().unwrap();
        assert_eq!(list()[0].name, DEFAULT);
        assert_eq!(scene.objects.len(), 2);
        assert!(scene.objects.iter().all(|o| !o.mesh.tangents.is_empty()));
    }

    #[test]
    fn every_listed_scene_builds() {
        for info in list() {
            build(info.name).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn unknown_name_is_an_error_naming_it() {
        let message = build("nope").unwrap_err().to_string();
        assert!(message.contains("nope"), "{message}");
        assert!(message.contains("showcase"), "{message}");
    }

    #[test]
    fn camera_frames_the_wall_at_4_3() {
        let scene = build("showcase").unwrap();
        let clip = scene.camera.projection(4.0 / 3.0) * scene.camera.view();
        for corner in [(-3.0, -2.0), (3.0, -2.0), (-3.0, 2.0), (3.0, 2.0)] {
            let p = clip.project_point3(Vec3::new(corner.0, corner.1, 0.0));
            assert!(p.x.abs() < 1.0 && p.y.abs() < 1.0, "wall corner {corner:?} at {p}");
        }
        let sphere_centre = clip.project_point3(Vec3::new(0.9, -0.5, 1.5));
        assert!(sphere_centre.x.abs() < 0.6 && sphere_centre.y.abs() < 0.6);
    }
}
