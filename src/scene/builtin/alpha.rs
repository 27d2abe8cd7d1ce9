//! Teaching scenes for opacity: `alpha-mask` (alpha-tested, double-sided cut-outs) and
//! `alpha-blend` (translucent panes that must be sorted back to front).

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{add_material, add_object, base_scene, camera, generated_call, sun, translate};
use crate::scene::{AlphaMode, MapKind, Material, Scene, shapes};

/// Alpha-tested cut-outs: a chain-link fence (opacity from an alpha map) on the left and
/// three leaves (opacity from the colour map's alpha) on the right, both double-sided, in
/// front of a brick wall.
pub(super) fn alpha_mask() -> crate::Result<Scene> {
    let mut scene = base_scene("alpha-mask", camera(Vec3::new(0.0, 0.3, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.3, -0.5, -0.8), Vec3::new(1.0, 0.97, 0.92)));
    let wall = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("wall") }
            .with_map(MapKind::Diffuse, generated_call!(brick_diffuse(256, 256))?),
    );
    let fence = add_material(&mut scene, chain_link_fence()?);
    let leaf = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.1),
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            double_sided: true,
            ..Material::named("leaf")
        }
        .with_map(MapKind::Diffuse, generated_call!(leaf_diffuse(256))?),
    );
    add_object(&mut scene, shapes::quad("brick wall", 7.5, 5.5, Vec2::new(3.0, 2.2)), wall, translate(0.0, 0.0, -1.5));
    add_object(&mut scene, shapes::quad("fence", 3.4, 2.6, Vec2::new(6.0, 4.6)), fence, translate(-1.3, -0.2, 0.3));
    let leaves = [(1.5, 0.7, 0.6, -20.0, 25.0), (1.85, -0.45, 0.9, 35.0, -30.0), (1.1, -0.9, 1.2, -60.0, 10.0)];
    for (i, (x, y, z, roll, yaw)) in leaves.into_iter().enumerate() {
        let place = translate(x, y, z)
            * Mat4::from_rotation_y(f32::to_radians(yaw))
            * Mat4::from_rotation_z(f32::to_radians(roll));
        add_object(&mut scene, shapes::quad(&format!("leaf {i}"), 1.3, 1.3, Vec2::ONE), leaf, place);
    }
    Ok(scene)
}

/// The chain-link fence: alpha-tested (an alpha map), double-sided, metallic grey. Also a
/// shadow caster in `shadow-alpha`.
pub(super) fn chain_link_fence() -> crate::Result<Material> {
    Ok(Material {
        diffuse_color: Vec3::new(0.6, 0.62, 0.65),
        specular_color: Vec3::splat(0.5),
        shininess: 30.0,
        alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
        double_sided: true,
        ..Material::named("chain-link fence")
    }
    .with_map(MapKind::Alpha, generated_call!(fence_alpha(128))?))
}

/// Three coloured panes, 50 % opaque, staggered in depth and overlapping on screen, in front
/// of an opaque uv-grid sphere and a tiled back wall.
pub(super) fn alpha_blend() -> crate::Result<Scene> {
    let mut scene = base_scene("alpha-blend", camera(Vec3::new(0.0, 0.3, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.35, -0.5, -0.8), Vec3::new(1.0, 0.97, 0.92)));
    let wall = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("tiled wall") }
            .with_map(MapKind::Diffuse, generated_call!(tile_diffuse(256, 256))?),
    );
    let grid = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, specular_color: Vec3::splat(0.2), ..Material::named("uv grid") }
            .with_map(MapKind::Diffuse, generated_call!(uv_grid(256))?),
    );
    add_object(&mut scene, shapes::quad("back wall", 9.0, 6.0, Vec2::new(3.0, 2.0)), wall, translate(0.0, 0.0, -3.0));
    add_object(&mut scene, shapes::uv_sphere("opaque sphere", 1.3, 64, 32), grid, translate(0.0, 0.0, -1.5));
    let panes = [
        ("red pane", Vec3::new(0.8, 0.05, 0.05), Vec3::new(-0.9, 0.5, 0.0), -15.0),
        ("green pane", Vec3::new(0.05, 0.7, 0.1), Vec3::new(0.0, -0.2, 0.6), 0.0),
        ("blue pane", Vec3::new(0.05, 0.15, 0.85), Vec3::new(0.9, 0.4, 1.2), 15.0),
    ];
    for (name, colour, at, yaw) in panes {
        let m = add_material(
            &mut scene,
            Material {
                diffuse_color: colour,
                specular_color: Vec3::splat(0.6),
                shininess: 96.0,
                opacity: 0.5,
                alpha_mode: AlphaMode::Blend,
                double_sided: true,
                ..Material::named(name)
            },
        );
        let place = Mat4::from_translation(at) * Mat4::from_rotation_y(f32::to_radians(yaw));
        add_object(&mut scene, shapes::quad(name, 1.8, 1.8, Vec2::ONE), m, place);
    }
    Ok(scene)
}
