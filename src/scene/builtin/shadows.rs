//! The visibility scenes: shadow mapping (one per light type and one each for alpha-tested
//! casters and cascades), parallax mapping (`parallax`) and displacement (`displacement`).
//!
//! The shadow scenes: Every one has a floor that receives the shadows, casters that stand
//! on it (so the contact, where peter-panning would show, is in view) and surfaces facing the
//! light at grazing angles (where acne would show).

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{
    add_material, add_object, base_scene, brick_height, brick_normal, camera, generated_call, point, sun, tilt,
    translate,
};
use crate::scene::{
    AlphaMode, Light, MapKind, Material, Parallax, ParallaxMode, Scene, Shadow, ShadowFilter, TextureMap, shapes,
};

/// A tiled floor quad lying in y = `y`, `size` across.
fn floor(scene: &mut Scene, size: f32, repeat: f32, y: f32) -> crate::Result<()> {
    let tiles = add_material(
        scene,
        Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.15),
            shininess: 32.0,
            ..Material::named("floor")
        }
        .with_map(MapKind::Diffuse, generated_call!(tile_diffuse(256, 256))?),
    );
    let lie_flat = translate(0.0, y, 0.0) * Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    add_object(scene, shapes::quad("floor", size, size, Vec2::splat(repeat)), tiles, lie_flat);
    Ok(())
}

/// Plain coloured materials for casters.
fn paint(scene: &mut Scene, name: &str, colour: Vec3) -> usize {
    add_material(
        scene,
        Material { diffuse_color: colour, specular_color: Vec3::splat(0.3), shininess: 48.0, ..Material::named(name) },
    )
}

/// A cube, a sphere and a leaning slab on the floor under one sun at 40° elevation: PCF 3×3
/// shadows on the floor and on each other.
pub(super) fn shadow_directional() -> crate::Result<Scene> {
    let mut scene = base_scene("shadow-directional", camera(Vec3::new(0.0, 3.2, 6.8), Vec3::new(0.0, 0.3, 0.0)));
    let shadow = Shadow { size: 2048, ..Shadow::default() };
    scene.lights.push(sun(Vec3::new(-0.55, -0.64, -0.53), Vec3::new(1.0, 0.96, 0.9)).with_shadow(Some(shadow)));
    scene.ambient_light = Vec3::splat(0.12);
    floor(&mut scene, 12.0, 6.0, 0.0)?;
    let (red, blue, sand) = (
        paint(&mut scene, "red", Vec3::new(0.75, 0.18, 0.12)),
        paint(&mut scene, "blue", Vec3::new(0.15, 0.3, 0.75)),
        paint(&mut scene, "sand", Vec3::new(0.8, 0.7, 0.5)),
    );
    add_object(&mut scene, shapes::cube("cube", 1.2), red, translate(-1.0, 0.6, 0.0) * Mat4::from_rotation_y(0.5));
    add_object(&mut scene, shapes::uv_sphere("sphere", 0.7, 64, 32), blue, translate(1.1, 0.7, 0.6));
    // A slab leaning at 70°, its upper face nearly edge-on to the light: acne's worst case.
    let slab = translate(0.4, 0.9, -1.6) * Mat4::from_rotation_x(-0.35) * Mat4::from_scale(Vec3::new(2.6, 1.8, 0.12));
    add_object(&mut scene, shapes::cube("slab", 1.0), sand, slab);
    Ok(scene)
}

/// A spot light above and in front of three pillars: perspective shadows fanning out inside
/// the cone, soft-edged by a rotated Poisson disk.
pub(super) fn shadow_spot() -> crate::Result<Scene> {
    let mut scene = base_scene("shadow-spot", camera(Vec3::new(0.0, 3.6, 7.0), Vec3::new(0.0, 0.2, -0.5)));
    scene.ambient_light = Vec3::splat(0.05);
    let shadow = Shadow { size: 1024, filter: ShadowFilter::Poisson, ..Shadow::default() };
    scene.lights.push(Light::Spot {
        position: glam::DVec3::new(0.0, 4.0, 2.5),
        direction: Vec3::new(0.0, -1.0, -0.9),
        diffuse: Vec3::new(1.6, 1.5, 1.3),
        specular: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.02),
        inner: 30f32.to_radians(),
        outer: 40f32.to_radians(),
        shadow: Some(shadow),
    });
    floor(&mut scene, 12.0, 6.0, 0.0)?;
    let colours = [Vec3::new(0.8, 0.25, 0.15), Vec3::new(0.85, 0.8, 0.7), Vec3::new(0.2, 0.5, 0.8)];
    for (i, c) in colours.into_iter().enumerate() {
        let m = paint(&mut scene, &format!("pillar {i}"), c);
        let x = (i as f32 - 1.0) * 1.5;
        let pillar =
            translate(x, 0.75, -0.5 - (i as f32 - 1.0).abs() * 0.4) * Mat4::from_scale(Vec3::new(0.5, 1.5, 0.5));
        add_object(&mut scene, shapes::cube(&format!("pillar {i}"), 1.0), m, pillar);
    }
    let ball = paint(&mut scene, "ball", Vec3::new(0.9, 0.75, 0.2));
    add_object(&mut scene, shapes::uv_sphere("ball", 0.35, 48, 24), ball, translate(0.7, 0.35, 1.0));
    Ok(scene)
}

/// A point light (a lantern) in a room corner surrounded by cubes above, below and on every
/// side: its cube map's six faces throw shadows outward onto the floor and both walls.
pub(super) fn shadow_point() -> crate::Result<Scene> {
    let mut scene = base_scene("shadow-point", camera(Vec3::new(2.6, 2.6, 6.2), Vec3::new(0.0, 1.1, 0.0)));
    scene.ambient_light = Vec3::splat(0.04);
    let shadow = Shadow { size: 1024, filter: ShadowFilter::Pcf5, ..Shadow::default() };
    let lamp = Vec3::new(0.0, 1.4, 0.0);
    scene
        .lights
        .push(point(lamp, Vec3::new(2.2, 1.9, 1.5), Vec3::ONE, Vec3::new(1.0, 0.0, 0.15)).with_shadow(Some(shadow)));
    let wall = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("wall") }
            .with_map(MapKind::Diffuse, generated_call!(brick_diffuse(256, 256))?),
    );
    floor(&mut scene, 6.0, 3.0, 0.0)?;
    add_object(&mut scene, shapes::quad("back wall", 6.0, 4.0, Vec2::new(3.0, 2.0)), wall, translate(0.0, 2.0, -3.0));
    let left = translate(-3.0, 2.0, 0.0) * Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
    add_object(&mut scene, shapes::quad("left wall", 6.0, 4.0, Vec2::new(3.0, 2.0)), wall, left);
    // One small cube on each of the six axes around the lamp, one per cube-map face.
    let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    let colours = [
        Vec3::new(0.8, 0.2, 0.2),
        Vec3::new(0.2, 0.7, 0.3),
        Vec3::new(0.2, 0.35, 0.85),
        Vec3::new(0.85, 0.75, 0.2),
        Vec3::new(0.75, 0.3, 0.75),
        Vec3::new(0.2, 0.75, 0.8),
    ];
    for (i, (axis, c)) in axes.into_iter().zip(colours).enumerate() {
        let m = paint(&mut scene, &format!("cube {i}"), c);
        let at = lamp + axis * 0.75;
        add_object(
            &mut scene,
            shapes::cube(&format!("cube {i}"), 0.3),
            m,
            Mat4::from_translation(at) * tilt(25.0, 15.0),
        );
    }
    Ok(scene)
}

/// An alpha-tested chain-link fence and a leaf between a sun and a wall: the shadows are cut
/// out by the same alpha map, hole by hole; an opaque quad of the same size beside it casts
/// a solid shadow for contrast.
pub(super) fn shadow_alpha() -> crate::Result<Scene> {
    let mut scene = base_scene("shadow-alpha", camera(Vec3::new(0.8, 2.2, 6.5), Vec3::new(0.0, 0.8, -0.5)));
    scene.ambient_light = Vec3::splat(0.1);
    let shadow = Shadow { size: 2048, filter: ShadowFilter::Pcf3, ..Shadow::default() };
    scene.lights.push(sun(Vec3::new(0.3, -0.35, -0.88), Vec3::new(1.0, 0.97, 0.92)).with_shadow(Some(shadow)));
    floor(&mut scene, 12.0, 6.0, 0.0)?;
    // A plain wall, so the cut-out shadows read clearly.
    let wall = paint(&mut scene, "plaster", Vec3::new(0.85, 0.82, 0.76));
    add_object(&mut scene, shapes::quad("wall", 10.0, 5.0, Vec2::new(4.0, 2.0)), wall, translate(0.0, 2.5, -2.5));
    let fence = add_material(&mut scene, super::alpha::chain_link_fence()?);
    add_object(&mut scene, shapes::quad("fence", 2.4, 1.8, Vec2::new(4.0, 3.0)), fence, translate(-1.0, 1.3, -0.6));
    let leaf = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::ONE,
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            double_sided: true,
            ..Material::named("leaf")
        }
        .with_map(MapKind::Diffuse, generated_call!(leaf_diffuse(256))?),
    );
    add_object(
        &mut scene,
        shapes::quad("leaf", 1.2, 1.2, Vec2::ONE),
        leaf,
        translate(1.6, 1.5, -0.4) * Mat4::from_rotation_z(0.4),
    );
    let solid = paint(&mut scene, "solid panel", Vec3::new(0.7, 0.3, 0.2));
    add_object(&mut scene, shapes::quad("panel", 0.9, 0.9, Vec2::ONE), solid, translate(-2.7, 0.9, 0.2));
    Ok(scene)
}

/// A long colonnade seen from a low camera under a low sun, shadowed through three cascades:
/// the near pillars' shadows are as sharp as the far ones' are complete, and the seams
/// between cascades are blended (no visible step in sharpness along the floor).
pub(super) fn shadow_cascades() -> crate::Result<Scene> {
    let mut cam = camera(Vec3::new(-1.0, 3.0, 6.0), Vec3::new(0.4, 0.0, -8.0));
    cam.fov_y = 55f32.to_radians();
    let mut scene = base_scene("shadow-cascades", cam);
    scene.ambient_light = Vec3::splat(0.12);
    let shadow = Shadow { size: 1024, cascades: 3, ..Shadow::default() };
    scene.lights.push(sun(Vec3::new(-0.7, -0.42, -0.35), Vec3::new(1.0, 0.93, 0.82)).with_shadow(Some(shadow)));
    floor(&mut scene, 120.0, 60.0, 0.0)?;
    let stone = paint(&mut scene, "stone", Vec3::new(0.8, 0.76, 0.68));
    for row in 0..12 {
        for side in [-1.0f32, 1.0] {
            let pillar =
                translate(side * 2.0, 1.5, 4.0 - row as f32 * 4.0) * Mat4::from_scale(Vec3::new(0.5, 3.0, 0.5));
            add_object(&mut scene, shapes::cube(&format!("pillar {row}{side}"), 1.0), stone, pillar);
        }
    }
    Ok(scene)
}

/// One brick wall in four quadrants, one parallax mode each, seen at a grazing angle under a
/// low sun: offset (top left), steep (top right), occlusion (bottom left) and relief (bottom
/// right), the last two with self-shadowing. The height map moves the lookup; the normal
/// map derived from it gives the normal.
pub(super) fn parallax() -> crate::Result<Scene> {
    const SIZE: u32 = 512;
    let mut scene = base_scene("parallax", camera(Vec3::new(-5.2, 0.3, 4.4), Vec3::new(0.2, 0.0, 0.0)));
    scene.ambient_light = Vec3::splat(0.1);
    scene.lights.push(sun(Vec3::new(0.8, -0.45, -0.4), Vec3::new(1.0, 0.96, 0.9)));
    let height_map = brick_height(SIZE)?;
    let normal = brick_normal(SIZE)?;
    let diffuse = generated_call!(brick_diffuse(SIZE, SIZE))?;
    let tiles = crate::scene::UvTransform { scale: Vec2::splat(2.0), ..Default::default() };
    let modes = [ParallaxMode::Offset, ParallaxMode::Steep, ParallaxMode::Occlusion, ParallaxMode::Relief];
    for (i, mode) in modes.into_iter().enumerate() {
        let mut m = Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.15),
            shininess: 24.0,
            parallax: Some(Parallax {
                self_shadow: matches!(mode, ParallaxMode::Occlusion | ParallaxMode::Relief),
                ..Parallax::new(mode)
            }),
            ..Material::named(format!("brick ({})", mode.name()))
        };
        for (kind, t) in [(MapKind::Diffuse, &diffuse), (MapKind::Normal, &normal), (MapKind::Bump, &height_map)] {
            m.set_map(kind, Some(TextureMap::new(t.clone()).transform(tiles)));
        }
        let material = add_material(&mut scene, m);
        let (x, y) = ((i % 2) as f32 * 2.0 - 1.0, 1.0 - (i / 2) as f32 * 2.0);
        let quad = shapes::quad(&format!("quadrant {}", mode.name()), 2.0, 2.0, Vec2::ONE).with_tangents()?;
        add_object(&mut scene, quad, material, translate(x, y, 0.0));
    }
    Ok(scene)
}

/// The same brick wall three times, stacked, seen at a grazing angle under a low sun: a normal
/// map alone (top), parallax occlusion (middle) and tessellated displacement (bottom). Only
/// displacement changes the silhouette: its top and bottom edges are crenellated by the
/// bricks, whose shadows (the sun's map renders the displaced surface too) fall on the mortar.
pub(super) fn displacement() -> crate::Result<Scene> {
    const SIZE: u32 = 512;
    let mut cam = camera(Vec3::new(5.6, 0.4, 3.0), Vec3::new(0.5, 0.0, 0.0));
    cam.fov_y = 50f32.to_radians();
    let mut scene = base_scene("displacement", cam);
    scene.ambient_light = Vec3::splat(0.1);
    let shadow = Shadow { size: 2048, ..Shadow::default() };
    scene.lights.push(sun(Vec3::new(0.55, -0.6, -0.58), Vec3::new(1.0, 0.96, 0.9)).with_shadow(Some(shadow)));
    let height_map = brick_height(SIZE)?;
    let normal = brick_normal(SIZE)?;
    let diffuse = generated_call!(brick_diffuse(SIZE, SIZE))?;
    // One texture repeat per world unit, so depths in uv units (parallax) and in object units
    // (displacement) are the same 0.06.
    let (w, h, depth) = (4.0, 1.1, 0.06);
    let base = Material {
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.15),
        shininess: 24.0,
        ..Material::named("brick")
    };
    let variants = [
        Material { name: "brick (normal map)".into(), ..base.clone() },
        Material {
            name: "brick (parallax occlusion)".into(),
            parallax: Some(Parallax { scale: depth, ..Parallax::default() }),
            ..base.clone()
        },
        Material {
            name: "brick (displacement)".into(),
            displacement: Some(crate::scene::Displacement { scale: depth, ..Default::default() }),
            ..base
        },
    ];
    for (i, mut m) in variants.into_iter().enumerate() {
        m.set_map(MapKind::Diffuse, Some(TextureMap::new(diffuse.clone())));
        m.set_map(MapKind::Normal, Some(TextureMap::new(normal.clone())));
        if i > 0 {
            m.set_map(MapKind::Bump, Some(TextureMap::new(height_map.clone())));
        }
        let material = add_material(&mut scene, m);
        let wall = shapes::grid(&format!("wall {i}"), w, h, Vec2::new(w, h), [32, 8]).with_tangents()?;
        add_object(&mut scene, wall, material, translate(0.0, 1.3 - i as f32 * 1.3, 0.0));
    }
    Ok(scene)
}
