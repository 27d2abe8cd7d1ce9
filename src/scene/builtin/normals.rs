//! Teaching scenes for surface relief without geometry: `lecture` (the set-up of the
//! lecture's tangent-space bump shader), `normal-tangent` (a tangent-space normal map),
//! `normal-object` (an object-space map beside the tangent-space map of the same height),
//! `bump` (a height map through both bump modes) and `specular-aa` (a normal map seen from
//! near to far, without and with Toksvig's specular anti-aliasing).

use glam::{Vec2, Vec3};

use super::helpers::{
    add_material, add_object, base_scene, brick_normal, camera, generated, generated_call, sun, tilt, translate,
};
use crate::scene::{
    BumpMode, MapKind, Material, Scene, SpecularAa, SpecularModel, TextureMap, UvTransform, procedural, shapes,
};

/// The lecture's own set-up for its tangent-space bump shader (Surface Mapping One): one
/// directional light, a diffuse map and a tangent-space normal map, Phong. A brick wall,
/// turned a little, and a dimpled sphere in front of it. Everything the lecture's shader
/// (`--shading lecture`) knows and nothing more — the wall's tiling is in its mesh uvs, not in
/// a map transform — so both that shader and the general path render it.
pub(super) fn lecture() -> crate::Result<Scene> {
    let mut scene = base_scene("lecture", camera(Vec3::new(0.0, 0.5, 6.2), Vec3::new(0.0, -0.1, 0.0)));
    scene.lights.push(sun(Vec3::new(0.55, -0.5, -0.67), Vec3::new(1.0, 0.96, 0.9)));
    scene.ambient_light = Vec3::splat(0.08);
    let phong = |name: &str, diffuse, normal| {
        Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.35),
            shininess: 24.0,
            ..Material::named(name)
        }
        .with_map(MapKind::Diffuse, diffuse)
        .with_map(MapKind::Normal, normal)
    };
    let brick = add_material(&mut scene, phong("brick", generated_call!(brick_diffuse(512, 512))?, brick_normal(512)?));
    let enamel = add_material(
        &mut scene,
        phong(
            "dimpled enamel",
            generated_call!(dimple_diffuse(512, 256))?,
            generated("dimple normal 512x256 4", || {
                procedural::normal_map_from_height("dimple normal", &procedural::dimple_height(512, 256), 512, 256, 4.0)
            })?,
        ),
    );
    let wall = shapes::quad("brick wall", 5.0, 3.4, Vec2::new(2.5, 1.7)).with_tangents()?;
    add_object(&mut scene, wall, brick, translate(-0.4, 0.0, -0.6) * tilt(18.0, 0.0));
    let ball = shapes::uv_sphere("dimpled sphere", 0.9, 96, 48).with_tangents()?;
    add_object(&mut scene, ball, enamel, translate(1.1, -0.55, 1.0));
    Ok(scene)
}

/// A tangent-space normal map of bevelled tiles on a tilted cube (each face its own tangent
/// frame) and a sphere, lit from the upper left.
pub(super) fn normal_tangent() -> crate::Result<Scene> {
    let mut scene = base_scene("normal-tangent", camera(Vec3::new(0.0, 0.5, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.55, -0.67), Vec3::new(1.0, 0.97, 0.92)));
    let normal = generated("tile normal 512x512 6", || {
        procedural::normal_map_from_height("tile normal", &procedural::tile_height(512, 512), 512, 512, 6.0)
    })?;
    let diffuse = generated_call!(tile_diffuse(512, 512))?;
    let tiled = |name: &str, t: UvTransform| {
        let mut m = Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.3),
            shininess: 40.0,
            ..Material::named(name)
        };
        m.set_map(MapKind::Diffuse, Some(TextureMap::new(diffuse.clone()).transform(t)));
        m.set_map(MapKind::Normal, Some(TextureMap::new(normal.clone()).transform(t)));
        m
    };
    let cube = add_material(&mut scene, tiled("tile cube", UvTransform::default()));
    let sphere_uv = UvTransform { scale: Vec2::new(2.0, 1.0), ..Default::default() };
    let sphere = add_material(&mut scene, tiled("tile sphere", sphere_uv));
    add_object(
        &mut scene,
        shapes::cube("tile cube", 1.8).with_tangents()?,
        cube,
        translate(-1.5, 0.0, 0.0) * tilt(35.0, 20.0),
    );
    add_object(
        &mut scene,
        shapes::uv_sphere("tile sphere", 1.1, 64, 32).with_tangents()?,
        sphere,
        translate(1.5, 0.0, 0.0),
    );
    Ok(scene)
}

/// An object-space normal map (left sphere, no tangents) generated from the same dimple
/// height as the tangent-space map of the right sphere: the two must look alike.
pub(super) fn normal_object() -> crate::Result<Scene> {
    const W: u32 = 512;
    const H: u32 = 256;
    let mut scene = base_scene("normal-object", camera(Vec3::new(0.0, 0.3, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.45, -0.5, -0.74), Vec3::new(1.0, 0.97, 0.92)));
    let object = generated(&format!("dimple object normal {W}x{H} 4"), || {
        procedural::sphere_object_normal_map("dimple object normal", &procedural::dimple_height(W, H), W, H, 4.0)
    })?;
    let tangent = generated(&format!("dimple normal {W}x{H} 4"), || {
        procedural::normal_map_from_height("dimple normal", &procedural::dimple_height(W, H), W, H, 4.0)
    })?;
    let copper = |name: &str| Material {
        diffuse_color: Vec3::new(0.55, 0.3, 0.12),
        specular_color: Vec3::splat(0.5),
        shininess: 40.0,
        ..Material::named(name)
    };
    let left = add_material(&mut scene, copper("object-space normals").with_map(MapKind::ObjectNormal, object));
    let right = add_material(&mut scene, copper("tangent-space normals").with_map(MapKind::Normal, tangent));
    add_object(&mut scene, shapes::uv_sphere("object-space sphere", 1.15, 64, 32), left, translate(-1.35, 0.0, 0.0));
    let sphere = shapes::uv_sphere("tangent-space sphere", 1.15, 64, 32).with_tangents()?;
    add_object(&mut scene, sphere, right, translate(1.35, 0.0, 0.0));
    Ok(scene)
}

/// One height map of raised letters, two bump modes: texel differences along the tangent
/// frame (left column, quad over sphere) and the surface gradient from screen-space
/// derivatives (right column, meshes without tangents).
pub(super) fn bump() -> crate::Result<Scene> {
    const SIZE: u32 = 256;
    let mut scene = base_scene("bump", camera(Vec3::new(0.0, 0.0, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.5, -0.7), Vec3::new(1.0, 0.97, 0.92)));
    let map = generated(&format!("letters height {SIZE} BUMP MAP"), || {
        procedural::height_texture(
            "letters height",
            &procedural::emboss_height(SIZE, SIZE, &["BUMP", "MAP"]),
            SIZE,
            SIZE,
        )
    })?;
    let stone = |name: &str, mode: BumpMode, t: UvTransform| {
        let mut m = Material {
            diffuse_color: Vec3::new(0.7, 0.68, 0.62),
            specular_color: Vec3::splat(0.2),
            shininess: 24.0,
            bump_mode: mode,
            bump_scale: 3.0,
            ..Material::named(name)
        };
        m.set_map(MapKind::Bump, Some(TextureMap::new(map.clone()).transform(t)));
        m
    };
    let sphere_uv = UvTransform { scale: Vec2::new(2.0, 1.0), ..Default::default() };
    for (mode, x) in [(BumpMode::TexelDifferences, -1.5), (BumpMode::SurfaceGradient, 1.5)] {
        let label = if mode == BumpMode::TexelDifferences { "texel differences" } else { "surface gradient" };
        let flat = add_material(&mut scene, stone(&format!("{label} quad"), mode, UvTransform::default()));
        let round = add_material(&mut scene, stone(&format!("{label} sphere"), mode, sphere_uv));
        let quad = shapes::quad(&format!("{label} quad"), 2.0, 2.0, Vec2::ONE);
        let sphere = shapes::uv_sphere(&format!("{label} sphere"), 0.75, 64, 32);
        let (quad, sphere) = if mode == BumpMode::TexelDifferences {
            (quad.with_tangents()?, sphere.with_tangents()?)
        } else {
            (quad, sphere)
        };
        add_object(&mut scene, quad, flat, translate(x, 0.9, 0.0));
        add_object(&mut scene, sphere, round, translate(x, -1.3, 0.0));
    }
    Ok(scene)
}

/// Peened metal to the horizon under two low suns ahead: each highlight runs from near (every
/// bump a glint) to far, where a pixel covers many bumps and the mipmapped normal map averages
/// them flat. The left half shades the averaged normal as it is (the streak narrows into a
/// bright, mirror-like line); the right half has Toksvig's specular anti-aliasing, which keeps
/// the far highlight as wide and dim as the bumps' spread says — the glow a supersampled
/// render gives (`lamina reference --mode truth`).
pub(super) fn specular_aa() -> crate::Result<Scene> {
    const SIZE: u32 = 256;
    let mut scene = base_scene("specular-aa", camera(Vec3::new(0.0, 1.1, 6.0), Vec3::new(0.0, 0.2, -8.0)));
    // Two suns ahead, 14° above the horizon and 17° either side of the view: the floor mirrors
    // each in a streak running out to the horizon, one on each half.
    for x in [-0.3, 0.3] {
        scene.lights.push(sun(Vec3::new(x, -0.25, 1.0), Vec3::new(1.0, 0.93, 0.82) * 0.6));
    }
    scene.ambient_light = Vec3::splat(0.05);
    let normal = generated(&format!("peened normal {SIZE} 3"), || {
        procedural::normal_map_from_height("peened normal", &procedural::peened_height(SIZE, SIZE), SIZE, SIZE, 3.0)
    })?;
    let metal = |name: &str, aa: SpecularAa| {
        let mut m = Material {
            diffuse_color: Vec3::new(0.06, 0.065, 0.07),
            specular_color: Vec3::splat(0.9),
            shininess: 256.0,
            specular_model: SpecularModel::BlinnPhong,
            ..Material::named(name)
        };
        m.set_specular_aa(aa);
        m.set_map(MapKind::Normal, Some(TextureMap::new(normal.clone())));
        m
    };
    // Two halves of one floor, 36 × 64 units each (to the frame's edges), the bump tile every 0.25 units.
    let (w, d) = (36.0, 64.0);
    for (aa, x) in [(SpecularAa::Off, -w / 2.0), (SpecularAa::Toksvig, w / 2.0)] {
        let m = add_material(&mut scene, metal(&format!("peened metal, specular AA {}", aa.name()), aa));
        let floor =
            shapes::quad(&format!("floor ({})", aa.name()), w, d, Vec2::new(w / 2.0, d / 2.0) * 2.0).with_tangents()?;
        add_object(&mut scene, floor, m, translate(x, 0.0, 6.0 - d / 2.0) * tilt(0.0, -90.0));
    }
    Ok(scene)
}
