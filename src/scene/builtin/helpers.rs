//! The building blocks every scene constructor shares: the standard camera, an empty scene
//! around it, light constructors, adding materials and objects, and transform shorthands.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::scene::{Camera, Light, Material, Mesh, Object, Scene, Texture};

/// A 45° camera with +Y up.
pub(super) fn camera(eye: Vec3, target: Vec3) -> Camera {
    Camera::looking_at(eye, target)
}

/// A scene with a camera and nothing else: dim ambient, a dark blue-gray background, no
/// environment, no anisotropy.
pub(super) fn base_scene(name: &str, camera: Camera) -> Scene {
    Scene { ambient_light: Vec3::splat(0.06), background: Vec3::new(0.02, 0.025, 0.035), ..Scene::new(name, camera) }
}

/// A white-specular directional light travelling along `direction`.
pub(super) fn sun(direction: Vec3, diffuse: Vec3) -> Light {
    Light::Directional { direction: direction.normalize(), diffuse, specular: Vec3::ONE, shadow: None }
}

pub(super) fn point(position: Vec3, diffuse: Vec3, specular: Vec3, attenuation: Vec3) -> Light {
    Light::Point { position: position.as_dvec3(), diffuse, specular, attenuation, shadow: None }
}

pub(super) fn add_material(scene: &mut Scene, m: Material) -> usize {
    scene.materials.push(m);
    scene.materials.len() - 1
}

pub(super) fn add_object(scene: &mut Scene, mesh: Mesh, material: usize, transform: Mat4) {
    scene.objects.push(Object::new(Arc::new(mesh), material, transform));
}

pub(super) fn tex(t: Texture) -> Arc<Texture> {
    Arc::new(t)
}

pub(super) fn translate(x: f32, y: f32, z: f32) -> Mat4 {
    Mat4::from_translation(Vec3::new(x, y, z))
}

/// Turned `yaw` degrees about Y, then tipped `pitch` degrees toward the viewer about X, so
/// a box shows three faces.
pub(super) fn tilt(yaw: f32, pitch: f32) -> Mat4 {
    Mat4::from_rotation_x(pitch.to_radians()) * Mat4::from_rotation_y(yaw.to_radians())
}
