//! The building blocks every scene constructor shares: the standard camera, an empty scene
//! around it, light constructors, adding materials and objects, and transform shorthands.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::scene::{Camera, Light, Material, Mesh, Object, Scene, Texture, procedural};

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

/// A procedural texture through the disk cache ([`crate::cache::generated_texture`]): made
/// by `make` the first time, read back on later builds of the same code. `key` names the
/// generator and every argument it is given (a test builds every scene with and without the
/// cache and compares each texel, so two calls that share a key but not their output fail).
pub(super) fn generated(key: &str, make: impl FnOnce() -> crate::Result<Texture>) -> crate::Result<Arc<Texture>> {
    let (t, hit) = crate::cache::generated_texture(cache_dir().as_deref(), key, make)?;
    #[cfg(test)]
    TEST_CACHE_HITS.with(|c| c.set(if hit { (c.get().0 + 1, c.get().1) } else { (c.get().0, c.get().1 + 1) }));
    log::debug!("procedural texture `{}`: {}", t.name, if hit { "read from the cache" } else { "generated" });
    Ok(Arc::new(t))
}

/// The bricks' tangent-space normal map at `size`² (bevel strength 5), which four scenes
/// share: one generator call and one cache key for all of them.
pub(super) fn brick_normal(size: u32) -> crate::Result<Arc<Texture>> {
    generated(&format!("brick normal {size}x{size} 5"), || {
        procedural::normal_map_from_height("brick normal", &procedural::brick_height(size, size), size, size, 5.0)
    })
}

/// The bricks' height map at `size`² (the parallax and displacement scenes).
pub(super) fn brick_height(size: u32) -> crate::Result<Arc<Texture>> {
    generated(&format!("brick height {size}"), || {
        procedural::height_texture("brick height", &procedural::brick_height(size, size), size, size)
    })
}

/// `generated_call!(f(a, b))`: `procedural::f(a, b)` through [`generated`], keyed by the
/// call's text and its arguments' values (for generators whose arguments are small; they are
/// evaluated for the key and again on a miss, so they must be plain values).
macro_rules! generated_call {
    ($f:ident($($arg:expr),* $(,)?)) => {
        super::helpers::generated(
            &format!(concat!(stringify!($f), "{:?}"), ($(&$arg,)*)),
            || crate::scene::procedural::$f($($arg),*),
        )
    };
}
pub(super) use generated_call;

#[cfg(not(test))]
fn cache_dir() -> Option<std::path::PathBuf> {
    crate::cache::default_cache_dir()
}

// Unit tests never touch the user's cache: off unless a test names a folder.
#[cfg(test)]
thread_local! {
    pub(super) static TEST_CACHE_DIR: std::cell::RefCell<Option<std::path::PathBuf>> = const { std::cell::RefCell::new(None) };
    /// (read from the cache, generated) by this thread's builds.
    pub(super) static TEST_CACHE_HITS: std::cell::Cell<(usize, usize)> = const { std::cell::Cell::new((0, 0)) };
}

#[cfg(test)]
fn cache_dir() -> Option<std::path::PathBuf> {
    TEST_CACHE_DIR.with(|d| d.borrow().clone())
}

pub(super) fn translate(x: f32, y: f32, z: f32) -> Mat4 {
    Mat4::from_translation(Vec3::new(x, y, z))
}

/// Turned `yaw` degrees about Y, then tipped `pitch` degrees toward the viewer about X, so
/// a box shows three faces.
pub(super) fn tilt(yaw: f32, pitch: f32) -> Mat4 {
    Mat4::from_rotation_x(pitch.to_radians()) * Mat4::from_rotation_y(yaw.to_radians())
}
