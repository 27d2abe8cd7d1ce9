//! The `many-objects` benchmark scene: 1,536 small objects (a 32 × 32 grid in view plus
//! 512 behind the camera, for culling to skip), 4 shared meshes and 24 materials, so the
//! per-draw cost of the driver can be measured with and without sorting and instancing.

use std::sync::Arc;

use glam::{Mat4, Quat, Vec2, Vec3};

use super::{Camera, ColorSpace, Light, MapKind, Material, Mesh, Object, Scene, Texture, procedural, shapes};

const GRID: usize = 32;
const MATERIALS: usize = 24;

/// A deterministic hash of `i` into [0, 1).
fn hash01(i: u32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    x ^= x >> 15;
    x = x.wrapping_mul(0x2C1B_3C6D);
    x ^= x >> 12;
    (x & 0x00FF_FFFF) as f32 / 16_777_216.0
}

fn materials() -> crate::Result<Vec<Material>> {
    let n = 64;
    let bricks = Arc::new(procedural::brick_diffuse(n, n)?);
    let h = procedural::dimple_height(n, n);
    let dimples = Arc::new(procedural::normal_map_from_height("dimples", &h, n, n, 3.0)?);
    let white = Arc::new(Texture::solid("white", [255; 4], ColorSpace::Srgb));
    let mut out = Vec::with_capacity(MATERIALS);
    for i in 0..MATERIALS {
        let hue = i as f32 / MATERIALS as f32 * std::f32::consts::TAU;
        let color = Vec3::new(0.55 + 0.4 * hue.cos(), 0.55 + 0.4 * (hue + 2.1).cos(), 0.55 + 0.4 * (hue + 4.2).cos());
        let mut m = Material {
            diffuse_color: color,
            specular_color: Vec3::splat(0.3),
            shininess: 16.0 + 4.0 * i as f32,
            ..Material::named(format!("many {i}"))
        };
        // Three kinds of surface, so the scene needs several variants.
        m = match i % 3 {
            0 => m.with_map(MapKind::Diffuse, bricks.clone()),
            1 => m.with_map(MapKind::Diffuse, white.clone()).with_map(MapKind::Normal, dimples.clone()),
            _ => m,
        };
        out.push(m);
    }
    Ok(out)
}

fn meshes() -> crate::Result<[Arc<Mesh>; 4]> {
    Ok([
        Arc::new(shapes::cube("many cube", 0.6).with_tangents()?),
        Arc::new(shapes::uv_sphere("many sphere", 0.35, 16, 8).with_tangents()?),
        Arc::new(shapes::uv_sphere("many pebble", 0.3, 8, 6).with_tangents()?),
        Arc::new(shapes::quad("many tile", 0.7, 0.7, Vec2::ONE).with_tangents()?),
    ])
}

/// The scene: objects in scene order are deliberately interleaved (material and mesh change
/// from one object to the next), which is the worst case for unsorted drawing.
pub fn many_objects() -> crate::Result<Scene> {
    let materials = materials()?;
    let meshes = meshes()?;
    let mut objects = Vec::new();
    for i in 0..GRID * GRID + 512 {
        let (gx, gy) = ((i % GRID) as f32, ((i / GRID) % GRID) as f32);
        let behind = i >= GRID * GRID;
        let mut pos = Vec3::new((gx - 15.5) * 0.9, (gy - 15.5) * 0.9, -2.0 + hash01(i as u32) * 1.5);
        if behind {
            pos.z = 30.0 + hash01(i as u32 + 7) * 10.0; // behind the camera: culled
        }
        let rot = Quat::from_euler(glam::EulerRot::XYZ, hash01(i as u32 * 3) * 3.0, hash01(i as u32 * 5) * 3.0, 0.0);
        objects.push(Object::new(
            meshes[(i * 7 + i / 5) % meshes.len()].clone(),
            (i * 5 + i / 3) % MATERIALS,
            Mat4::from_rotation_translation(rot, pos),
        ));
    }
    Ok(Scene {
        name: "many-objects".into(),
        camera: Camera { fov_y: 1.2, ..Camera::looking_at(Vec3::new(0.0, 0.0, 22.0), Vec3::ZERO) },
        lights: vec![Light::Directional {
            direction: Vec3::new(0.3, -0.5, -0.8),
            diffuse: Vec3::splat(0.9),
            specular: Vec3::ONE,
            shadow: None,
        }],
        ambient_light: Vec3::splat(0.15),
        background: Vec3::new(0.02, 0.025, 0.035),
        materials,
        objects,
        environment: None,
        sky: false,
        anisotropy: 1,
        lod_bias: super::DEFAULT_LOD_BIAS,
        pack_maps: true,
        srgb_storage: Default::default(),
        texel_aa: true,
        warnings: Vec::new(),
    })
}
