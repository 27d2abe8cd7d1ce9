//! The default scene, `showcase`: most maps at once on a brick wall and a dimpled enamel
//! sphere under a sky that is also reflected, with the two materials it is built from.

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{add_material, add_object, base_scene, brick_normal, camera, generated, generated_call, sun};
use crate::scene::{EnvironmentMode, MapKind, Material, Scene, TextureMap, UvTransform, Wrap, procedural, shapes};

/// The default scene: a 6 × 4 brick wall in the z = 0 plane, a radius-1 sphere in front of
/// it at the lower right, lit from the upper left front so every brick bevel and dimple rim
/// catches light on one side and falls into shade on the other — a wrong tangent frame or a
/// flipped normal-map channel is visible at a glance.
///
/// Most maps at once: the wall has colour, normal and specular maps plus a neon "LAMINA"
/// sign as an emission map mapped once across the wall (its own uv transform) while the
/// other maps tile 3 × 2; the sphere has colour, normal and gloss maps (rougher dimples)
/// and a Fresnel-weighted reflection of the sky, which is also the background. The sun of
/// the sky and the light agree in direction.
pub(super) fn showcase() -> crate::Result<Scene> {
    let wall = shapes::quad("brick wall", 6.0, 4.0, Vec2::new(3.0, 2.0)).with_tangents()?;
    let sphere = shapes::uv_sphere("dimpled sphere", 1.0, 64, 32).with_tangents()?;
    let mut scene = base_scene("showcase", camera(Vec3::new(0.0, 0.6, 6.5), Vec3::ZERO));
    // The sun casts shadows (the sphere's falls on the wall), through the default map.
    let shadow = Some(crate::scene::Shadow::default());
    scene.lights.push(sun(-procedural::sky_sun_direction(), Vec3::new(1.0, 0.97, 0.9)).with_shadow(shadow));
    scene.ambient_light = Vec3::splat(0.08);
    scene.environment = Some(generated_call!(sky_cube(128))?);
    scene.sky = true;
    scene.anisotropy = 4;
    let brick = add_material(&mut scene, brick_material()?);
    let enamel = add_material(&mut scene, dimple_material()?);
    add_object(&mut scene, wall, brick, Mat4::IDENTITY);
    add_object(&mut scene, sphere, enamel, Mat4::from_translation(Vec3::new(0.9, -0.5, 1.5)));
    Ok(scene)
}

/// Rough fired clay: the colour comes from the map (factor 1), a faint broad highlight on
/// the brick faces only (specular map), and a neon sign (emission map, one copy across the
/// 3 × 2 tiled wall through its own uv transform).
fn brick_material() -> crate::Result<Material> {
    const SIZE: u32 = 512;
    let normal = brick_normal(SIZE)?;
    let sign = generated("showcase neon sign", || {
        procedural::emission_text(
            "neon sign",
            384,
            256,
            &["LAMINA"],
            Vec3::new(1.0, 0.3, 0.55),
            [0.06, 0.1, 0.46, 0.3],
            true,
        )
    })?;
    let mut m = Material {
        name: "brick".into(),
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.5),
        emission_color: Vec3::ONE,
        shininess: 16.0,
        ..Material::named("brick")
    }
    .with_map(MapKind::Diffuse, generated_call!(brick_diffuse(SIZE, SIZE))?)
    .with_map(MapKind::Normal, normal)
    .with_map(MapKind::Specular, generated_call!(brick_specular(SIZE, SIZE))?);
    let once = UvTransform { scale: Vec2::new(1.0 / 3.0, 0.5), ..Default::default() };
    m.set_map(MapKind::Emission, Some(TextureMap::new(sign).wrap(Wrap::ClampToBorder).transform(once)));
    Ok(m)
}

/// Glossy enamel with rougher dimples (gloss map) and a Fresnel reflection of the sky. The
/// maps are 2:1 like the sphere's uv layout (u spans the circumference, twice the
/// pole-to-pole length), so the dimples come out round at the equator.
fn dimple_material() -> crate::Result<Material> {
    const W: u32 = 512;
    const H: u32 = 256;
    let normal = generated(&format!("dimple normal {W}x{H} 4"), || {
        procedural::normal_map_from_height("dimple normal", &procedural::dimple_height(W, H), W, H, 4.0)
    })?;
    Ok(Material {
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.5),
        shininess: 48.0,
        ior: 1.5,
        environment: Some(EnvironmentMode::Reflect { strength: 0.8 }),
        ..Material::named("enamel")
    }
    .with_map(MapKind::Diffuse, generated_call!(dimple_diffuse(W, H))?)
    .with_map(MapKind::Normal, normal)
    .with_map(MapKind::Gloss, generated_call!(dimple_gloss(W, H))?))
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::scene::builtin::build;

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
