//! Teaching scenes for the colour and shading maps, one map each: `diffuse` (colour maps
//! under Lambert shading), `emission` (glow that ignores the lights), `specular`
//! (specular-colour map, Phong against Blinn-Phong) and `gloss` (per-texel exponents).

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{add_material, add_object, base_scene, camera, generated_call, point, sun, tilt, translate};
use super::meshes::cylinder;
use crate::scene::{MapKind, Material, Scene, SpecularModel, Texture, TextureMap, UvTransform, shapes};

/// Colour maps alone: a brick quad (left, turned a little toward the centre) and a planet
/// sphere (right) under one sun from the upper left, no specular.
pub(super) fn diffuse() -> crate::Result<Scene> {
    let mut scene = base_scene("diffuse", camera(Vec3::new(0.0, 0.4, 6.2), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.45, -0.75), Vec3::new(1.0, 0.97, 0.92)));
    let bricks = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("brick colour") }
            .with_map(MapKind::Diffuse, generated_call!(brick_diffuse(256, 256))?),
    );
    let planet = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("planet") }
            .with_map(MapKind::Diffuse, generated_call!(planet_diffuse(512, 256))?),
    );
    let quad = shapes::quad("brick quad", 2.8, 2.8, Vec2::splat(2.0));
    let at = Mat4::from_translation(Vec3::new(-1.6, 0.0, 0.0)) * Mat4::from_rotation_y(15f32.to_radians());
    add_object(&mut scene, quad, bricks, at);
    add_object(&mut scene, shapes::uv_sphere("planet", 1.2, 64, 32), planet, translate(1.6, 0.0, 0.0));
    Ok(scene)
}

/// Emission maps on dark, barely reflective objects lit from behind and to the right: the
/// fronts the camera sees are unlit, yet the lettering glows at full strength.
pub(super) fn emission() -> crate::Result<Scene> {
    let mut scene = base_scene("emission", camera(Vec3::new(0.0, 0.6, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(-0.5, -0.35, 0.8), Vec3::splat(1.0)));
    scene.ambient_light = Vec3::splat(0.02);
    let glowing = |name: &str, map: Arc<Texture>| {
        Material {
            diffuse_color: Vec3::splat(0.12),
            specular_color: Vec3::splat(0.2),
            emission_color: Vec3::ONE,
            ..Material::named(name)
        }
        .with_map(MapKind::Emission, map)
    };
    let lines = ["LAMINA", "EMISSION"];
    let sphere_map = generated_call!(emission_text(
        "sphere glyphs",
        512,
        256,
        &lines,
        Vec3::new(0.3, 0.95, 1.0),
        [0.3, 0.3, 0.7, 0.7],
        true,
    ))?;
    let cube_map = generated_call!(emission_text(
        "cube glyphs",
        256,
        256,
        &["K-E", "GLOW"],
        Vec3::new(1.0, 0.55, 0.15),
        [0.05, 0.05, 0.95, 0.95],
        true,
    ))?;
    let sphere = add_material(&mut scene, glowing("cyan glyphs", sphere_map));
    let cube = add_material(&mut scene, glowing("amber glyphs", cube_map));
    add_object(&mut scene, shapes::uv_sphere("glyph sphere", 1.1, 64, 32), sphere, translate(-1.4, 0.0, 0.0));
    add_object(&mut scene, shapes::cube("glyph cube", 1.6), cube, translate(1.5, 0.0, 0.0) * tilt(35.0, 20.0));
    Ok(scene)
}

/// A specular-colour map on two identical tiled spheres under a point light: Phong on the
/// left, Blinn-Phong on the right, both with exponent 48.
pub(super) fn specular() -> crate::Result<Scene> {
    let mut scene = base_scene("specular", camera(Vec3::new(0.0, 0.3, 6.0), Vec3::ZERO));
    scene.lights.push(point(Vec3::new(0.0, 2.6, 3.2), Vec3::splat(0.9), Vec3::ONE, Vec3::new(1.0, 0.0, 0.01)));
    let diffuse = generated_call!(tile_diffuse(512, 512))?;
    let spec = generated_call!(tile_specular(512, 512))?;
    let sphere_uv = UvTransform { scale: Vec2::new(2.0, 1.0), ..Default::default() };
    for (name, model, x) in
        [("tiles, Phong", SpecularModel::Phong, -1.35), ("tiles, Blinn-Phong", SpecularModel::BlinnPhong, 1.35)]
    {
        let mut m = Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::ONE,
            shininess: 48.0,
            specular_model: model,
            ..Material::named(name)
        };
        m.set_map(MapKind::Diffuse, Some(TextureMap::new(diffuse.clone()).transform(sphere_uv)));
        m.set_map(MapKind::Specular, Some(TextureMap::new(spec.clone()).transform(sphere_uv)));
        let i = add_material(&mut scene, m);
        add_object(&mut scene, shapes::uv_sphere(name, 1.15, 64, 32), i, translate(x, 0.0, 0.0));
    }
    Ok(scene)
}

/// log₂ of the Phong exponents of the `gloss` scene's bands, top to bottom.
const GLOSS_BANDS: [f32; 8] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0];

/// A gloss map on a cylinder whose circumference is twice its height (so the 2:1 maps have
/// square texels): horizontal bands of exponent 2 … 1024, top to bottom, each band's
/// exponent printed on it, under a sun from the front left.
///
/// Why the set-up is what it is: a highlight on a cylinder sits where the mirror direction of
/// the light meets the eye. The sun is horizontal, so the mirror direction has no vertical
/// part, and a band at height y then peaks at `cos(β)^α`, β the eye's elevation seen from
/// the band. A nearby eye makes β large for bands far from eye level, and `cos(β)^1024`
/// vanishes — the highlight would fade out band by band instead of narrowing. So the camera
/// stands far away (22 units, a 10° lens: nearly orthographic) at the height of the sharpest
/// band: every band then peaks above 0.9 of full strength, all on one vertical line, and
/// only the lobe's width changes with the exponent.
pub(super) fn gloss() -> crate::Result<Scene> {
    // Eye level at the centre of the bottom (sharpest) band.
    let band = GLOSS_HEIGHT / GLOSS_BANDS.len() as f32;
    let eye_height = -0.5 * GLOSS_HEIGHT + 0.5 * band;
    let mut cam = camera(Vec3::new(0.0, eye_height, 22.0), Vec3::ZERO);
    cam.fov_y = 10f32.to_radians();
    let mut scene = base_scene("gloss", cam);
    scene.lights.push(sun(Vec3::new(0.55, 0.0, -0.8), Vec3::ONE));
    let labels = generated_call!(gloss_band_labels(512, 256, &GLOSS_BANDS, Vec3::new(0.36, 0.09, 0.07)))?;
    let m = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, specular_color: Vec3::splat(0.9), ..Material::named("gloss bands") }
            .with_map(MapKind::Diffuse, labels)
            .with_map(MapKind::Gloss, generated_call!(gloss_bands(512, 256, &GLOSS_BANDS))?),
    );
    add_object(&mut scene, cylinder("gloss cylinder", 0.95, GLOSS_HEIGHT, 192, 8), m, Mat4::IDENTITY);
    Ok(scene)
}

/// Height of the `gloss` cylinder (its circumference is about twice this).
const GLOSS_HEIGHT: f32 = 3.0;
