//! Scenes that ship with lamina, built entirely in code (procedural textures, primitive
//! meshes), so a render needs no asset files and is byte-for-byte reproducible.
//!
//! A built-in scene is a complete [`Scene`]: camera, lights and materials are fixed, and the
//! camera is framed for a 4:3 image. Colours are linear RGB; texture bytes are sRGB (colour
//! maps) or linear (data maps) as their [`ColorSpace`](super::ColorSpace) says.
//!
//! Besides the default `showcase`, which combines most maps, there is one *teaching scene*
//! per technique — `diffuse`, `emission`, `specular`, `gloss`, `normal-tangent`,
//! `normal-object`, `bump`, `alpha-mask`, `alpha-blend`, `lightmap`, `envmap-reflect`,
//! `envmap-refract`, the four `uv-*` projector scenes and `wrap-modes` — each with a
//! one-line description of what to look at ([`list`]).
//!
//! # What a renderer needs for them
//!
//! * `alpha-mask` materials and the `alpha-blend` panes are `double_sided` (no back-face
//!   culling). The blended panes overlap in depth and must be drawn after the opaque
//!   objects, sorted back to front (by object distance to the eye).
//! * `lightmap` has **no lights**: all light is baked into light maps read through uv set
//!   1, and `ambient_light` is 1, so with the material's `(ambient + diffuse) × texel` rule
//!   a surface shows `k_a × light-map texel` (`k_a` = its albedo). The floor and walls share
//!   one float atlas, the sphere has an sRGB one.
//! * `showcase`, `envmap-reflect` and `envmap-refract` have an environment cube map and
//!   `sky = true` (the sky pass draws the background).
//! * `wrap-modes` needs the four wrap modes with `Filter::Nearest` and per-map uv
//!   transforms; `showcase` maps its emission sign once across a wall whose other maps
//!   tile, also through a per-map transform.

use std::collections::HashMap;
use std::f32::consts::TAU;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::procedural::{self, Bake, BakeSurface};
use super::projector::Projector;
use super::{
    AlphaMode, BumpMode, Camera, EnvironmentMode, Filter, Light, MapKind, Material, Mesh, Object, Scene, SpecularModel,
    Texture, TextureMap, UvTransform, Wrap, shapes,
};
use crate::Error;

/// A built-in scene's name (as typed on the command line) and a one-line description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuiltinInfo {
    /// The name [`build`] accepts.
    pub name: &'static str,
    /// What the scene shows and what to look at.
    pub description: &'static str,
}

/// The scene rendered when none is named.
pub const DEFAULT: &str = "showcase";

const fn info(name: &'static str, description: &'static str) -> BuiltinInfo {
    BuiltinInfo { name, description }
}

static BUILTINS: [BuiltinInfo; 19] = [
    info(
        "showcase",
        "brick wall (colour, normal, specular maps, a neon emission sign) and a dimpled enamel sphere \
         (normal + gloss maps, Fresnel sky reflection) under a warm sun: bevels lit on their upper left",
    ),
    info(
        "diffuse",
        "colour maps only, a brick quad and a planet sphere under one sun: texture detail with Lambert \
         shading, no relief, no highlights",
    ),
    info(
        "emission",
        "emission maps on dark objects lit from behind: the glowing letters are as bright on the unlit \
         front as on the lit rim, since k_e ignores lights",
    ),
    info(
        "specular",
        "a specular-colour map (white-glazed and gold tiles, dull grout) on two spheres, Phong left and \
         Blinn-Phong right at one exponent: highlights stop at the grout, gold glints gold, Blinn's is wider",
    ),
    info(
        "gloss",
        "a gloss map of 8 bands on a cylinder, each band's exponent (2 to 1024) printed on it: the \
         vertical highlight narrows and sharpens band by band",
    ),
    info(
        "normal-tangent",
        "a tangent-space normal map of bevelled tiles on a cube and a sphere: every tile bulges \
         outward, lit on its upper-left edges, on every face",
    ),
    info(
        "normal-object",
        "an object-space normal map (left, no tangents) and the tangent-space map of the same dimples \
         (right): the two spheres should look identical",
    ),
    info(
        "bump",
        "a height map of raised letters, TexelDifferences (left, tangent frame) vs SurfaceGradient \
         (right, screen derivatives): both show raised letters lit from the upper left",
    ),
    info(
        "alpha-mask",
        "alpha-tested cut-outs in front of a brick wall: a chain-link fence (alpha map) and leaves \
         (diffuse alpha), double-sided; hard edges, the wall shows through the holes",
    ),
    info(
        "alpha-blend",
        "three overlapping translucent panes (red, green, blue, 50 % opaque) in front of an opaque \
         sphere: overlaps mix both tints; needs back-to-front sorting",
    ),
    info(
        "lightmap",
        "a room corner lit only by baked light maps on uv set 1 (a float atlas for floor and walls, \
         sRGB for the sphere): soft sphere shadow, darker corners, no dynamic lights",
    ),
    info(
        "envmap-reflect",
        "environment reflection of the procedural sky: a chrome-like sphere (left, high ior, \
         Fresnel ~0.85) and red lacquer (right, ior 1.5, reflects mostly at the rim)",
    ),
    info(
        "envmap-refract",
        "environment refraction at ior 1.5: a glass sphere shows sky and ground grid upside down, a \
         glass cube shifts them (only the environment is refracted)",
    ),
    info(
        "uv-planar",
        "planar projector (along -Z) on a sphere and a cube without authored uvs: faces toward the \
         projector read the grid cleanly, faces along it smear into streaks",
    ),
    info(
        "uv-spherical",
        "spherical projector on a lumpy blob and a cube: labels upright, cells pinch toward the poles, \
         one clean seam at the back (split vertices, no zipper)",
    ),
    info(
        "uv-cylindrical",
        "cylindrical projector on a capped cylinder and a blob: an undistorted grid on the side, \
         radial smears on the caps, the seam at the back",
    ),
    info(
        "uv-box",
        "box projector on a cube (one upright grid per face) and a sphere (six planar patches meeting \
         at visible seams)",
    ),
    info(
        "wrap-modes",
        "one asymmetric 'F' texture at uv -0.5..1.5 with Repeat, MirroredRepeat, ClampToEdge and \
         ClampToBorder, left to right, nearest filtering: copies, mirrors, smears, black border",
    ),
    info(
        "many-objects",
        "benchmark: 1,536 small objects (512 behind the camera), 4 shared meshes, 24 materials; \
         sorting and instancing collapse 1,024 visible objects into a few dozen draws",
    ),
];

/// All built-in scenes, the default first.
pub fn list() -> &'static [BuiltinInfo] {
    &BUILTINS
}

/// Builds the built-in scene called `name`; an unknown name is an error listing the known
/// ones.
pub fn build(name: &str) -> crate::Result<Scene> {
    let scene = match name {
        "showcase" => showcase(),
        "diffuse" => diffuse(),
        "emission" => emission(),
        "specular" => specular(),
        "gloss" => gloss(),
        "normal-tangent" => normal_tangent(),
        "normal-object" => normal_object(),
        "bump" => bump(),
        "alpha-mask" => alpha_mask(),
        "alpha-blend" => alpha_blend(),
        "lightmap" => lightmap(),
        "envmap-reflect" => envmap_reflect(),
        "envmap-refract" => envmap_refract(),
        "uv-planar" => uv_planar(),
        "uv-spherical" => uv_spherical(),
        "uv-cylindrical" => uv_cylindrical(),
        "uv-box" => uv_box(),
        "wrap-modes" => wrap_modes(),
        "many-objects" => super::many_objects::many_objects(),
        _ => {
            let known: Vec<String> = list().iter().map(|b| format!("`{}`", b.name)).collect();
            let msg =
                format!("unknown built-in scene `{name}` (known: {}); `lamina scenes` lists them", known.join(", "));
            return Err(Error::invalid("scene", msg));
        }
    }?;
    scene.validate()?;
    Ok(scene)
}

// ─── showcase ───────────────────────────────────────────────────────────────────────────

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
fn showcase() -> crate::Result<Scene> {
    let wall = shapes::quad("brick wall", 6.0, 4.0, Vec2::new(3.0, 2.0)).with_tangents()?;
    let sphere = shapes::uv_sphere("dimpled sphere", 1.0, 64, 32).with_tangents()?;
    let mut scene = base_scene("showcase", camera(Vec3::new(0.0, 0.6, 6.5), Vec3::ZERO));
    scene.lights.push(sun(-procedural::sky_sun_direction(), Vec3::new(1.0, 0.97, 0.9)));
    scene.ambient_light = Vec3::splat(0.08);
    scene.environment = Some(Arc::new(procedural::sky_cube(128)?));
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
    let height = procedural::brick_height(SIZE, SIZE);
    let normal = procedural::normal_map_from_height("brick normal", &height, SIZE, SIZE, 5.0)?;
    let sign = procedural::emission_text(
        "neon sign",
        384,
        256,
        &["LAMINA"],
        Vec3::new(1.0, 0.3, 0.55),
        [0.06, 0.1, 0.46, 0.3],
        true,
    )?;
    let mut m = Material {
        name: "brick".into(),
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.5),
        emission_color: Vec3::ONE,
        shininess: 16.0,
        ..Material::named("brick")
    }
    .with_map(MapKind::Diffuse, tex(procedural::brick_diffuse(SIZE, SIZE)?))
    .with_map(MapKind::Normal, tex(normal))
    .with_map(MapKind::Specular, tex(procedural::brick_specular(SIZE, SIZE)?));
    let once = UvTransform { scale: Vec2::new(1.0 / 3.0, 0.5), ..Default::default() };
    m.set_map(MapKind::Emission, Some(TextureMap::new(tex(sign)).wrap(Wrap::ClampToBorder).transform(once)));
    Ok(m)
}

/// Glossy enamel with rougher dimples (gloss map) and a Fresnel reflection of the sky. The
/// maps are 2:1 like the sphere's uv layout (u spans the circumference, twice the
/// pole-to-pole length), so the dimples come out round at the equator.
fn dimple_material() -> crate::Result<Material> {
    const W: u32 = 512;
    const H: u32 = 256;
    let height = procedural::dimple_height(W, H);
    let normal = procedural::normal_map_from_height("dimple normal", &height, W, H, 4.0)?;
    Ok(Material {
        diffuse_color: Vec3::ONE,
        specular_color: Vec3::splat(0.5),
        shininess: 48.0,
        ior: 1.5,
        environment: Some(EnvironmentMode::Reflect { strength: 0.8 }),
        ..Material::named("enamel")
    }
    .with_map(MapKind::Diffuse, tex(procedural::dimple_diffuse(W, H)?))
    .with_map(MapKind::Normal, tex(normal))
    .with_map(MapKind::Gloss, tex(procedural::dimple_gloss(W, H)?)))
}

// ─── one technique each ─────────────────────────────────────────────────────────────────

/// Colour maps alone: a brick quad (left, turned a little toward the centre) and a planet
/// sphere (right) under one sun from the upper left, no specular.
fn diffuse() -> crate::Result<Scene> {
    let mut scene = base_scene("diffuse", camera(Vec3::new(0.0, 0.4, 6.2), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.45, -0.75), Vec3::new(1.0, 0.97, 0.92)));
    let bricks = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("brick colour") }
            .with_map(MapKind::Diffuse, tex(procedural::brick_diffuse(256, 256)?)),
    );
    let planet = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("planet") }
            .with_map(MapKind::Diffuse, tex(procedural::planet_diffuse(512, 256)?)),
    );
    let quad = shapes::quad("brick quad", 2.8, 2.8, Vec2::splat(2.0));
    let at = Mat4::from_translation(Vec3::new(-1.6, 0.0, 0.0)) * Mat4::from_rotation_y(15f32.to_radians());
    add_object(&mut scene, quad, bricks, at);
    add_object(&mut scene, shapes::uv_sphere("planet", 1.2, 64, 32), planet, translate(1.6, 0.0, 0.0));
    Ok(scene)
}

/// Emission maps on dark, barely reflective objects lit from behind and to the right: the
/// fronts the camera sees are unlit, yet the lettering glows at full strength.
fn emission() -> crate::Result<Scene> {
    let mut scene = base_scene("emission", camera(Vec3::new(0.0, 0.6, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(-0.5, -0.35, 0.8), Vec3::splat(1.0)));
    scene.ambient_light = Vec3::splat(0.02);
    let glowing = |name: &str, map: Texture| {
        Material {
            diffuse_color: Vec3::splat(0.12),
            specular_color: Vec3::splat(0.2),
            emission_color: Vec3::ONE,
            ..Material::named(name)
        }
        .with_map(MapKind::Emission, tex(map))
    };
    let lines = ["LAMINA", "EMISSION"];
    let sphere_map = procedural::emission_text(
        "sphere glyphs",
        512,
        256,
        &lines,
        Vec3::new(0.3, 0.95, 1.0),
        [0.3, 0.3, 0.7, 0.7],
        true,
    )?;
    let cube_map = procedural::emission_text(
        "cube glyphs",
        256,
        256,
        &["K-E", "GLOW"],
        Vec3::new(1.0, 0.55, 0.15),
        [0.05, 0.05, 0.95, 0.95],
        true,
    )?;
    let sphere = add_material(&mut scene, glowing("cyan glyphs", sphere_map));
    let cube = add_material(&mut scene, glowing("amber glyphs", cube_map));
    add_object(&mut scene, shapes::uv_sphere("glyph sphere", 1.1, 64, 32), sphere, translate(-1.4, 0.0, 0.0));
    add_object(&mut scene, shapes::cube("glyph cube", 1.6), cube, translate(1.5, 0.0, 0.0) * tilt(35.0, 20.0));
    Ok(scene)
}

/// A specular-colour map on two identical tiled spheres under a point light: Phong on the
/// left, Blinn-Phong on the right, both with exponent 48.
fn specular() -> crate::Result<Scene> {
    let mut scene = base_scene("specular", camera(Vec3::new(0.0, 0.3, 6.0), Vec3::ZERO));
    scene.lights.push(point(Vec3::new(0.0, 2.6, 3.2), Vec3::splat(0.9), Vec3::ONE, Vec3::new(1.0, 0.0, 0.01)));
    let diffuse = tex(procedural::tile_diffuse(512, 512)?);
    let spec = tex(procedural::tile_specular(512, 512)?);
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
/// square texels): horizontal bands of exponent 2 … 1024 under a sun from the upper left,
/// so the highlight is a vertical line crossing every band.
fn gloss() -> crate::Result<Scene> {
    let mut scene = base_scene("gloss", camera(Vec3::new(0.0, 0.4, 5.8), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.55, -0.25, -0.8), Vec3::ONE));
    let labels = procedural::gloss_band_labels(512, 256, &GLOSS_BANDS, Vec3::new(0.36, 0.09, 0.07))?;
    let m = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, specular_color: Vec3::splat(0.9), ..Material::named("gloss bands") }
            .with_map(MapKind::Diffuse, tex(labels))
            .with_map(MapKind::Gloss, tex(procedural::gloss_bands(512, 256, &GLOSS_BANDS)?)),
    );
    add_object(&mut scene, cylinder("gloss cylinder", 0.95, 3.0, 96, 8), m, Mat4::IDENTITY);
    Ok(scene)
}

/// A tangent-space normal map of bevelled tiles on a tilted cube (each face its own tangent
/// frame) and a sphere, lit from the upper left.
fn normal_tangent() -> crate::Result<Scene> {
    let mut scene = base_scene("normal-tangent", camera(Vec3::new(0.0, 0.5, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.55, -0.67), Vec3::new(1.0, 0.97, 0.92)));
    let height = procedural::tile_height(512, 512);
    let normal = tex(procedural::normal_map_from_height("tile normal", &height, 512, 512, 6.0)?);
    let diffuse = tex(procedural::tile_diffuse(512, 512)?);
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
fn normal_object() -> crate::Result<Scene> {
    const W: u32 = 512;
    const H: u32 = 256;
    let mut scene = base_scene("normal-object", camera(Vec3::new(0.0, 0.3, 6.0), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.45, -0.5, -0.74), Vec3::new(1.0, 0.97, 0.92)));
    let height = procedural::dimple_height(W, H);
    let object = procedural::sphere_object_normal_map("dimple object normal", &height, W, H, 4.0)?;
    let tangent = procedural::normal_map_from_height("dimple normal", &height, W, H, 4.0)?;
    let copper = |name: &str| Material {
        diffuse_color: Vec3::new(0.55, 0.3, 0.12),
        specular_color: Vec3::splat(0.5),
        shininess: 40.0,
        ..Material::named(name)
    };
    let left = add_material(&mut scene, copper("object-space normals").with_map(MapKind::ObjectNormal, tex(object)));
    let right = add_material(&mut scene, copper("tangent-space normals").with_map(MapKind::Normal, tex(tangent)));
    add_object(&mut scene, shapes::uv_sphere("object-space sphere", 1.15, 64, 32), left, translate(-1.35, 0.0, 0.0));
    let sphere = shapes::uv_sphere("tangent-space sphere", 1.15, 64, 32).with_tangents()?;
    add_object(&mut scene, sphere, right, translate(1.35, 0.0, 0.0));
    Ok(scene)
}

/// One height map of raised letters, two bump modes: texel differences along the tangent
/// frame (left column, quad over sphere) and the surface gradient from screen-space
/// derivatives (right column, meshes without tangents).
fn bump() -> crate::Result<Scene> {
    const SIZE: u32 = 256;
    let mut scene = base_scene("bump", camera(Vec3::new(0.0, 0.0, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.5, -0.5, -0.7), Vec3::new(1.0, 0.97, 0.92)));
    let height = procedural::emboss_height(SIZE, SIZE, &["BUMP", "MAP"]);
    let map = tex(procedural::height_texture("letters height", &height, SIZE, SIZE)?);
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

/// Alpha-tested cut-outs: a chain-link fence (opacity from an alpha map) on the left and
/// three leaves (opacity from the colour map's alpha) on the right, both double-sided, in
/// front of a brick wall.
fn alpha_mask() -> crate::Result<Scene> {
    let mut scene = base_scene("alpha-mask", camera(Vec3::new(0.0, 0.3, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.3, -0.5, -0.8), Vec3::new(1.0, 0.97, 0.92)));
    let wall = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("wall") }
            .with_map(MapKind::Diffuse, tex(procedural::brick_diffuse(256, 256)?)),
    );
    let fence = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::new(0.6, 0.62, 0.65),
            specular_color: Vec3::splat(0.5),
            shininess: 30.0,
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            double_sided: true,
            ..Material::named("chain-link fence")
        }
        .with_map(MapKind::Alpha, tex(procedural::fence_alpha(128)?)),
    );
    let leaf = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::ONE,
            specular_color: Vec3::splat(0.1),
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            double_sided: true,
            ..Material::named("leaf")
        }
        .with_map(MapKind::Diffuse, tex(procedural::leaf_diffuse(256)?)),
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

/// Three coloured panes, 50 % opaque, staggered in depth and overlapping on screen, in front
/// of an opaque uv-grid sphere and a tiled back wall.
fn alpha_blend() -> crate::Result<Scene> {
    let mut scene = base_scene("alpha-blend", camera(Vec3::new(0.0, 0.3, 6.5), Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.35, -0.5, -0.8), Vec3::new(1.0, 0.97, 0.92)));
    let wall = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("tiled wall") }
            .with_map(MapKind::Diffuse, tex(procedural::tile_diffuse(256, 256)?)),
    );
    let grid = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, specular_color: Vec3::splat(0.2), ..Material::named("uv grid") }
            .with_map(MapKind::Diffuse, tex(procedural::uv_grid(256)?)),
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

/// A light-map chart of the `lightmap` room: one rectangle, its uv-0 tiling and its place
/// in the shared atlas (uv set 1).
struct Chart {
    /// World position of the top-left corner (seen from the front).
    origin: Vec3,
    /// Along the top edge.
    u_edge: Vec3,
    /// Down the left edge.
    v_edge: Vec3,
    /// uv 0 at the bottom-right corner (uv 0 runs from (0, 0) at the top-left).
    uv0_max: Vec2,
    /// The chart's rectangle in the atlas.
    atlas_min: Vec2,
    /// The chart's rectangle in the atlas.
    atlas_max: Vec2,
}

impl Chart {
    fn surface(&self) -> BakeSurface {
        BakeSurface::Rect {
            atlas_min: self.atlas_min,
            atlas_max: self.atlas_max,
            origin: self.origin,
            u_edge: self.u_edge,
            v_edge: self.v_edge,
        }
    }

    /// Appends the chart as a 4-vertex rectangle, CCW seen from the front, with uv 0
    /// tiling in metres and uv 1 in the atlas.
    fn push_to(&self, mesh: &mut Mesh) {
        let normal = self.v_edge.cross(self.u_edge).normalize();
        let base = mesh.positions.len() as u32;
        for st in [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0)] {
            mesh.positions.push(self.origin + st.x * self.u_edge + st.y * self.v_edge);
            mesh.normals.push(normal);
            mesh.uvs.push(st * self.uv0_max);
            mesh.uvs1.push(self.atlas_min + st * (self.atlas_max - self.atlas_min));
        }
        mesh.indices.extend([0, 2, 3, 0, 3, 1].map(|i| base + i));
    }
}

/// A room corner (a 4 × 4 m floor, 3 m walls at the back and on the left) and a sphere,
/// lit only by light maps baked from one point light near the ceiling: the floor and walls
/// share a float atlas (uv set 1 laid out unlike their tiling uv set 0), the sphere has its
/// own sRGB light map. The scene has no lights; `ambient_light` = 1 lets the material's
/// `(ambient + diffuse) × texel` rule show `k_a × texel`.
fn lightmap() -> crate::Result<Scene> {
    const ATLAS: u32 = 256;
    let mut scene = base_scene("lightmap", camera(Vec3::new(3.0, 2.5, 3.6), Vec3::new(-0.6, 0.8, -0.6)));
    scene.ambient_light = Vec3::ONE;
    scene.anisotropy = 8;
    let floor = Chart {
        origin: Vec3::new(-2.0, 0.0, -2.0),
        u_edge: Vec3::new(4.0, 0.0, 0.0),
        v_edge: Vec3::new(0.0, 0.0, 4.0),
        uv0_max: Vec2::splat(4.0),
        atlas_min: Vec2::new(0.02, 0.52),
        atlas_max: Vec2::new(0.48, 0.98),
    };
    let back = Chart {
        origin: Vec3::new(-2.0, 3.0, -2.0),
        u_edge: Vec3::new(4.0, 0.0, 0.0),
        v_edge: Vec3::new(0.0, -3.0, 0.0),
        uv0_max: Vec2::new(4.0, 3.0),
        atlas_min: Vec2::new(0.02, 0.02),
        atlas_max: Vec2::new(0.48, 0.365),
    };
    let left = Chart {
        origin: Vec3::new(-2.0, 3.0, 2.0),
        u_edge: Vec3::new(0.0, 0.0, -4.0),
        v_edge: Vec3::new(0.0, -3.0, 0.0),
        uv0_max: Vec2::new(4.0, 3.0),
        atlas_min: Vec2::new(0.52, 0.02),
        atlas_max: Vec2::new(0.98, 0.365),
    };
    let (ball_centre, ball_radius) = (Vec3::new(0.35, 0.6, 0.45), 0.6);
    let bake = Bake {
        light_position: Vec3::new(-0.9, 2.6, 0.9),
        light_color: Vec3::new(2.4, 2.1, 1.65),
        attenuation: Vec3::new(1.0, 0.1, 0.25),
        light_radius: 0.25,
        ambient: Vec3::new(0.10, 0.12, 0.16),
        spheres: vec![(ball_centre, ball_radius)],
        planes: vec![(Vec3::ZERO, Vec3::Y), (Vec3::new(0.0, 0.0, -2.0), Vec3::Z), (Vec3::new(-2.0, 0.0, 0.0), Vec3::X)],
    };
    let room = procedural::bake_light_map(ATLAS, ATLAS, &[floor.surface(), back.surface(), left.surface()], &bake)?;
    let room_map = tex(procedural::light_map_float("room light map", ATLAS, ATLAS, &room)?);
    let ball = procedural::bake_light_map(
        128,
        64,
        &[BakeSurface::Sphere { center: ball_centre, radius: ball_radius }],
        &bake,
    )?;
    let ball_map = tex(procedural::light_map_srgb("sphere light map", 128, 64, &ball)?);

    // Clamped, not repeated: a light map is an atlas, not a tile, and repeating would let
    // filtering at the sphere's north pole (v = 0) blend in its south pole (v = 1).
    let baked = |name: &str, albedo: Vec3, light_map: &Arc<Texture>| {
        let mut m = Material { diffuse_color: albedo, ambient_color: albedo, ..Material::named(name) };
        m.set_map(MapKind::LightMap, Some(TextureMap::new(light_map.clone()).wrap(Wrap::ClampToEdge)));
        m
    };
    let mut floor_material = baked("tiled floor", Vec3::ONE, &room_map);
    let tiles = TextureMap::new(tex(procedural::tile_diffuse(256, 256)?)).filter(Filter::Anisotropic);
    floor_material.set_map(MapKind::Diffuse, Some(tiles));
    let floor_m = add_material(&mut scene, floor_material);
    let walls_m = add_material(&mut scene, baked("plaster", Vec3::new(0.85, 0.82, 0.76), &room_map));
    let ball_m = add_material(&mut scene, baked("white sphere", Vec3::new(0.8, 0.78, 0.74), &ball_map));

    let mut floor_mesh = Mesh { name: "floor".into(), ..Default::default() };
    floor.push_to(&mut floor_mesh);
    let mut walls_mesh = Mesh { name: "walls".into(), ..Default::default() };
    back.push_to(&mut walls_mesh);
    left.push_to(&mut walls_mesh);
    let mut ball_mesh = shapes::uv_sphere("light-mapped sphere", ball_radius, 48, 24);
    ball_mesh.uvs1 = ball_mesh.uvs.clone();
    add_object(&mut scene, floor_mesh, floor_m, Mat4::IDENTITY);
    add_object(&mut scene, walls_mesh, walls_m, Mat4::IDENTITY);
    add_object(&mut scene, ball_mesh, ball_m, Mat4::from_translation(ball_centre));
    Ok(scene)
}

/// Reflections of the procedural sky: a chrome-like sphere (Schlick's Fresnel is for
/// dielectrics, so a metal is faked with ior 25, F0 ≈ 0.85) and a red lacquer sphere at ior
/// 1.5 (F0 = 0.04: reflections mostly at grazing angles).
fn envmap_reflect() -> crate::Result<Scene> {
    let mut scene = base_scene("envmap-reflect", camera(Vec3::new(0.0, 0.3, 5.5), Vec3::ZERO));
    sky_lit(&mut scene, 256)?;
    let chrome = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::splat(0.02),
            specular_color: Vec3::ONE,
            shininess: 512.0,
            ior: 25.0,
            environment: Some(EnvironmentMode::Reflect { strength: 1.0 }),
            ..Material::named("chrome")
        },
    );
    let lacquer = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::new(0.5, 0.04, 0.03),
            specular_color: Vec3::splat(0.5),
            shininess: 96.0,
            ior: 1.5,
            environment: Some(EnvironmentMode::Reflect { strength: 1.0 }),
            ..Material::named("red lacquer")
        },
    );
    add_object(&mut scene, shapes::uv_sphere("chrome sphere", 1.1, 96, 48), chrome, translate(-1.3, 0.0, 0.0));
    add_object(&mut scene, shapes::uv_sphere("lacquer sphere", 1.1, 96, 48), lacquer, translate(1.3, 0.0, 0.0));
    Ok(scene)
}

/// Refraction of the procedural sky through glass (ior 1.5): a sphere, which turns the
/// view upside down like a lens, and a tilted cube, whose flat faces shift it. 92 % of each
/// surface's look is the environment, the rest its own highlight.
fn envmap_refract() -> crate::Result<Scene> {
    let mut scene = base_scene("envmap-refract", camera(Vec3::new(0.0, 0.3, 5.5), Vec3::ZERO));
    sky_lit(&mut scene, 256)?;
    let glass = add_material(
        &mut scene,
        Material {
            diffuse_color: Vec3::splat(0.02),
            specular_color: Vec3::ONE,
            shininess: 256.0,
            ior: 1.5,
            environment: Some(EnvironmentMode::Refract { strength: 0.92 }),
            ..Material::named("glass")
        },
    );
    add_object(&mut scene, shapes::uv_sphere("glass sphere", 1.1, 96, 48), glass, translate(-1.3, 0.0, 0.0));
    add_object(&mut scene, shapes::cube("glass cube", 1.5), glass, translate(1.4, 0.0, 0.0) * tilt(30.0, 15.0));
    Ok(scene)
}

/// The sky as environment and background, with a matching sun and a bluish ambient.
fn sky_lit(scene: &mut Scene, size: u32) -> crate::Result<()> {
    scene.environment = Some(Arc::new(procedural::sky_cube(size)?));
    scene.sky = true;
    scene.lights.push(sun(-procedural::sky_sun_direction(), Vec3::new(1.0, 0.95, 0.85)));
    scene.ambient_light = Vec3::new(0.08, 0.1, 0.14);
    Ok(())
}

/// Planar projection along −Z, one grid tile over a 2.2 × 2.2 square in object space: a sphere
/// (left) and a tilted cube (right). The cube's side faces fall inside grid cells (not on
/// the grid's border line), so their streaks show the cells' colours.
fn uv_planar() -> crate::Result<Scene> {
    let p = Projector::Planar { origin: Vec3::new(-1.1, 1.1, 0.0), u_axis: Vec3::X * 2.2, v_axis: Vec3::NEG_Y * 2.2 };
    let (sphere, cube) = (p, p);
    projected_pair(
        "uv-planar",
        Vec3::new(0.0, 0.6, 6.0),
        [
            (sphere.apply(&without_uvs(shapes::uv_sphere("planar sphere", 1.0, 64, 32)))?, Vec3::new(-1.4, 0.0, 0.0)),
            (cube.apply(&without_uvs(shapes::cube("planar cube", 1.5)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Spherical projection about +Y on a lumpy blob (left) and a tilted cube (right), seen a
/// little from above so the top pole shows.
fn uv_spherical() -> crate::Result<Scene> {
    let p = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y };
    projected_pair(
        "uv-spherical",
        Vec3::new(0.0, 1.6, 5.6),
        [
            (p.apply(&without_uvs(blob("spherical blob")))?, Vec3::new(-1.4, 0.0, 0.0)),
            (p.apply(&without_uvs(shapes::cube("spherical cube", 1.5)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Cylindrical projection about the Y axis on a capped cylinder (left) and a lumpy blob
/// (right), seen from above so the caps show. The projector's axis reaches a little past
/// the 3-unit column, so the caps (all at one height, one v) smear a row of coloured cells
/// rather than the grid's border line.
fn uv_cylindrical() -> crate::Result<Scene> {
    let column = Projector::Cylindrical { a_b: Vec3::new(0.0, -1.6, 0.0), a_t: Vec3::new(0.0, 1.6, 0.0) };
    let lump = Projector::Cylindrical { a_b: Vec3::new(0.0, -1.0, 0.0), a_t: Vec3::new(0.0, 1.0, 0.0) };
    projected_pair(
        "uv-cylindrical",
        Vec3::new(0.0, 1.8, 6.0),
        [
            (column.apply(&without_uvs(cylinder("cylindrical column", 0.6, 3.0, 64, 6)))?, Vec3::new(-1.3, 0.0, 0.0)),
            (lump.apply(&without_uvs(blob("cylindrical blob")))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Box projection on a cube (left, one tile per face) and a sphere (right).
fn uv_box() -> crate::Result<Scene> {
    let cube = Projector::Box { center: Vec3::ZERO, size: 1.8 };
    let sphere = Projector::Box { center: Vec3::ZERO, size: 2.0 };
    projected_pair(
        "uv-box",
        Vec3::new(0.0, 1.5, 5.8),
        [
            (cube.apply(&without_uvs(shapes::cube("box cube", 1.8)))?, Vec3::new(-1.4, 0.0, 0.0)),
            (sphere.apply(&without_uvs(shapes::uv_sphere("box sphere", 1.0, 64, 32)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Two projector-mapped meshes with the uv grid, each turned by the same rotation (the
/// projection is in object space, so it turns with them) and lit from the upper left.
fn projected_pair(name: &str, eye: Vec3, meshes: [(Mesh, Vec3); 2]) -> crate::Result<Scene> {
    let mut scene = base_scene(name, camera(eye, Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.45, -0.5, -0.74), Vec3::splat(0.85)));
    scene.ambient_light = Vec3::splat(0.2);
    let grid = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("uv grid") }
            .with_map(MapKind::Diffuse, tex(procedural::uv_grid(512)?)),
    );
    for (mesh, at) in meshes {
        add_object(&mut scene, mesh, grid, Mat4::from_translation(at) * tilt(30.0, 15.0));
    }
    Ok(scene)
}

/// The four wrap modes side by side, each quad showing uv −0.5..1.5 of one asymmetric 16²
/// texture with nearest filtering, each labelled below; a headlight plus ambient adding to
/// 1 shows the texels' own colours.
fn wrap_modes() -> crate::Result<Scene> {
    let mut scene = base_scene("wrap-modes", camera(Vec3::new(0.0, 0.0, 7.0), Vec3::new(0.0, -0.1, 0.0)));
    scene.lights.push(sun(Vec3::NEG_Z, Vec3::splat(0.8)));
    scene.ambient_light = Vec3::splat(0.2);
    let image = tex(procedural::wrap_test(16)?);
    let widen = UvTransform { scale: Vec2::splat(2.0), offset: Vec2::splat(-0.5), rotation: 0.0 };
    let modes = [
        (Wrap::Repeat, &["PLAIN", "REPEAT"][..]),
        (Wrap::MirroredRepeat, &["MIRRORED", "REPEAT"][..]),
        (Wrap::ClampToEdge, &["CLAMP TO", "EDGE"][..]),
        (Wrap::ClampToBorder, &["CLAMP TO", "BORDER"][..]),
    ];
    for (i, (wrap, label)) in modes.into_iter().enumerate() {
        let x = -2.7 + 1.8 * i as f32;
        let mut m = Material::named(format!("{wrap:?}"));
        m.diffuse_color = Vec3::ONE;
        m.set_map(
            MapKind::Diffuse,
            Some(TextureMap::new(image.clone()).wrap(wrap).filter(Filter::Nearest).transform(widen)),
        );
        let quad = add_material(&mut scene, m);
        add_object(
            &mut scene,
            shapes::quad(&format!("{wrap:?} quad"), 1.7, 1.7, Vec2::ONE),
            quad,
            translate(x, 0.25, 0.0),
        );
        let text =
            procedural::text_label(&format!("{wrap:?} label"), 256, 64, label, Vec3::splat(0.95), Vec3::splat(0.12))?;
        let tag = add_material(
            &mut scene,
            Material { diffuse_color: Vec3::ONE, ..Material::named(format!("{wrap:?} label")) }
                .with_map(MapKind::Diffuse, tex(text)),
        );
        add_object(
            &mut scene,
            shapes::quad(&format!("{wrap:?} label"), 1.7, 0.425, Vec2::ONE),
            tag,
            translate(x, -1.0, 0.0),
        );
    }
    Ok(scene)
}

// ─── helpers ────────────────────────────────────────────────────────────────────────────

/// A 45° camera with +Y up.
fn camera(eye: Vec3, target: Vec3) -> Camera {
    Camera { eye, target, up: Vec3::Y, fov_y: 45f32.to_radians(), near: 0.1 }
}

/// A scene with a camera and nothing else: dim ambient, a dark blue-gray background, no
/// environment, no anisotropy.
fn base_scene(name: &str, camera: Camera) -> Scene {
    Scene {
        name: name.into(),
        camera,
        lights: Vec::new(),
        ambient_light: Vec3::splat(0.06),
        background: Vec3::new(0.02, 0.025, 0.035),
        materials: Vec::new(),
        objects: Vec::new(),
        environment: None,
        sky: false,
        anisotropy: 1,
    }
}

/// A white-specular directional light travelling along `direction`.
fn sun(direction: Vec3, diffuse: Vec3) -> Light {
    Light::Directional { direction: direction.normalize(), diffuse, specular: Vec3::ONE }
}

fn point(position: Vec3, diffuse: Vec3, specular: Vec3, attenuation: Vec3) -> Light {
    Light::Point { position, diffuse, specular, attenuation }
}

fn add_material(scene: &mut Scene, m: Material) -> usize {
    scene.materials.push(m);
    scene.materials.len() - 1
}

fn add_object(scene: &mut Scene, mesh: Mesh, material: usize, transform: Mat4) {
    scene.objects.push(Object { mesh: Arc::new(mesh), material, transform });
}

fn tex(t: Texture) -> Arc<Texture> {
    Arc::new(t)
}

fn translate(x: f32, y: f32, z: f32) -> Mat4 {
    Mat4::from_translation(Vec3::new(x, y, z))
}

/// Turned `yaw` degrees about Y, then tipped `pitch` degrees toward the viewer about X, so
/// a box shows three faces.
fn tilt(yaw: f32, pitch: f32) -> Mat4 {
    Mat4::from_rotation_x(pitch.to_radians()) * Mat4::from_rotation_y(yaw.to_radians())
}

/// The mesh with every uv zeroed: geometry that has no meaningful texture coordinates
/// until a projector assigns them.
fn without_uvs(mut mesh: Mesh) -> Mesh {
    mesh.uvs = vec![Vec2::ZERO; mesh.positions.len()];
    mesh.tangents.clear();
    mesh
}

/// A closed cylinder around the Y axis, centred at the origin: the side as `rings` bands of
/// `segments` quads (the seam column duplicated, u = 0 at −Z growing to the right seen from
/// outside, v = 0 at the top, like [`shapes::uv_sphere`]) and two flat caps (uvs planar, as
/// the top and bottom faces of [`shapes::cube`]). CCW from outside.
fn cylinder(name: &str, radius: f32, height: f32, segments: u32, rings: u32) -> Mesh {
    let (segments, rings) = (segments.max(3), rings.max(1));
    let mut mesh = Mesh { name: name.into(), ..Default::default() };
    let around = |j: u32| {
        let phi = TAU * (j % segments) as f32 / segments as f32;
        Vec3::new(-phi.sin(), 0.0, -phi.cos())
    };
    for i in 0..=rings {
        let y = height * (0.5 - i as f32 / rings as f32);
        for j in 0..=segments {
            let d = around(j);
            mesh.positions.push(d * radius + Vec3::Y * y);
            mesh.normals.push(d);
            mesh.uvs.push(Vec2::new(j as f32 / segments as f32, i as f32 / rings as f32));
        }
    }
    let row = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (tl, tr, bl, br) = (i * row + j, i * row + j + 1, (i + 1) * row + j, (i + 1) * row + j + 1);
            mesh.indices.extend([tl, bl, br, tl, br, tr]);
        }
    }
    for (y, n) in [(0.5 * height, Vec3::Y), (-0.5 * height, Vec3::NEG_Y)] {
        let centre = mesh.positions.len() as u32;
        let cap_uv = |p: Vec3| Vec2::new(0.5 + p.x / (2.0 * radius), 0.5 + n.y * p.z / (2.0 * radius));
        mesh.positions.push(Vec3::Y * y);
        mesh.normals.push(n);
        mesh.uvs.push(Vec2::splat(0.5));
        for j in 0..segments {
            let p = around(j) * radius + Vec3::Y * y;
            mesh.positions.push(p);
            mesh.normals.push(n);
            mesh.uvs.push(cap_uv(p));
        }
        for j in 0..segments {
            let (a, b) = (centre + 1 + j, centre + 1 + (j + 1) % segments);
            mesh.indices.extend(if n.y > 0.0 { [centre, a, b] } else { [centre, b, a] });
        }
    }
    mesh
}

/// A lumpy unit sphere: [`shapes::uv_sphere`] with its radius modulated by a few smooth
/// waves (±15 %), normals recomputed smooth across the uv seam and the poles.
fn blob(name: &str) -> Mesh {
    let mut mesh = shapes::uv_sphere(name, 1.0, 96, 48);
    for p in &mut mesh.positions {
        let d = p.normalize_or(Vec3::Y);
        let r = 1.0
            + 0.09 * (3.0 * d.x + 0.5).sin() * (2.5 * d.y + 1.0).sin() * (3.5 * d.z + 2.0).sin()
            + 0.06 * (5.0 * d.y).cos()
            + 0.04 * (4.0 * (d.x + d.z) + 1.0).sin();
        *p = d * r;
    }
    smooth_normals(&mut mesh);
    mesh
}

/// Replaces the normals by area-weighted averages of the face normals around each
/// *position*, so vertices duplicated along uv seams (and the pole fans) share one normal.
fn smooth_normals(mesh: &mut Mesh) {
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut sums: HashMap<[u32; 3], Vec3> = HashMap::new();
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
        let n = (b - a).cross(c - a);
        for p in [a, b, c] {
            *sums.entry(key(p)).or_insert(Vec3::ZERO) += n;
        }
    }
    mesh.normals = mesh
        .positions
        .iter()
        .map(|&p| sums.get(&key(p)).copied().unwrap_or(Vec3::ZERO).normalize_or(p.normalize_or(Vec3::Y)))
        .collect();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ColorSpace;

    /// The teaching scenes the renderer and the docs rely on, in `list()` order.
    const REQUIRED: [&str; 19] = [
        "showcase",
        "diffuse",
        "emission",
        "specular",
        "gloss",
        "normal-tangent",
        "normal-object",
        "bump",
        "alpha-mask",
        "alpha-blend",
        "lightmap",
        "envmap-reflect",
        "envmap-refract",
        "uv-planar",
        "uv-spherical",
        "uv-cylindrical",
        "uv-box",
        "wrap-modes",
        "many-objects",
    ];

    fn all_scenes() -> Vec<Scene> {
        list().iter().map(|i| build(i.name).unwrap_or_else(|e| panic!("{}: {e}", i.name))).collect()
    }

    #[test]
    fn showcase_is_valid_and_the_default() {
        let scene = build(DEFAULT).unwrap();
        scene.validate().unwrap();
        assert_eq!(list()[0].name, DEFAULT);
        assert_eq!(scene.objects.len(), 2);
        assert!(scene.objects.iter().all(|o| !o.mesh.tangents.is_empty()));
        assert!(scene.sky && scene.environment.as_ref().is_some_and(|e| e.is_cube()));
        let used: usize = scene.materials.iter().map(|m| m.maps.iter().flatten().count()).sum();
        assert!(used >= 7, "showcase uses most maps, got {used}");
    }

    #[test]
    fn names_are_unique_and_exactly_the_required_ones() {
        let names: Vec<&str> = list().iter().map(|b| b.name).collect();
        assert_eq!(names, REQUIRED);
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "duplicate names");
        for b in list() {
            assert!(!b.description.is_empty() && !b.description.contains('\n'), "{}", b.name);
            assert!(!b.description.contains("  "), "{}: description has a double space", b.name);
        }
    }

    #[test]
    fn every_listed_scene_builds_and_validates() {
        for (info, scene) in list().iter().zip(all_scenes()) {
            scene.validate().unwrap();
            assert_eq!(scene.name, info.name);
            assert!(!scene.objects.is_empty(), "{}", info.name);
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

    /// Every object's centre is in front of the camera and on screen at 4:3; for the
    /// objects meant to be seen whole (not backdrops or the room), every vertex too.
    #[test]
    fn every_scene_frames_its_objects_at_4_3() {
        let mut cut = Vec::new();
        // many-objects puts a third of its objects behind the camera on purpose (culling).
        for scene in all_scenes().into_iter().filter(|s| s.name != "many-objects") {
            let view = scene.camera.view();
            let clip = scene.camera.projection(4.0 / 3.0) * view;
            for (i, o) in scene.objects.iter().enumerate() {
                let (lo, hi) = o.mesh.bounds();
                let centre = o.transform.transform_point3((lo + hi) * 0.5);
                assert!(view.transform_point3(centre).z < -scene.camera.near, "{} object {i} is behind", scene.name);
                let p = clip.project_point3(centre);
                assert!(p.x.abs() < 1.0 && p.y.abs() < 1.0, "{} object {i} centre at {p}", scene.name);
                let backdrop = (hi - lo).max_element() > 4.5;
                if scene.name != "lightmap" && !backdrop {
                    let ndc = o.mesh.positions.iter().map(|v| clip.project_point3(o.transform.transform_point3(*v)));
                    let extent = ndc.fold(Vec2::ZERO, |e, p| e.max(p.truncate().abs()));
                    if extent.max_element() > 0.98 {
                        cut.push(format!("{} `{}` reaches {extent}", scene.name, o.mesh.name));
                    }
                }
            }
        }
        assert!(cut.is_empty(), "cut off at the frame edge: {cut:#?}");
    }

    #[test]
    fn textures_stay_modest() {
        for scene in all_scenes() {
            for m in &scene.materials {
                for map in m.maps.iter().flatten() {
                    let t = &map.texture;
                    assert!(
                        t.width * t.height <= 512 * 512,
                        "{}: `{}` is {}x{}",
                        scene.name,
                        t.name,
                        t.width,
                        t.height
                    );
                    assert!(t.width <= 512 && t.height <= 512, "{}: `{}`", scene.name, t.name);
                }
            }
            if let Some(env) = &scene.environment {
                assert!(env.is_cube() && env.width <= 256, "{}: environment {}", scene.name, env.width);
            }
        }
    }

    fn materials_of(name: &str) -> Vec<Material> {
        build(name).unwrap().materials
    }

    #[test]
    fn each_scene_exercises_its_technique() {
        let has = |name: &str, kind: MapKind| materials_of(name).iter().any(|m| m.map(kind).is_some());
        assert!(has("diffuse", MapKind::Diffuse));
        assert!(has("emission", MapKind::Emission));
        assert!(
            materials_of("emission")
                .iter()
                .all(|m| m.emission_color == Vec3::ONE && m.diffuse_color.max_element() < 0.2)
        );
        assert!(has("specular", MapKind::Specular));
        let models: Vec<SpecularModel> = materials_of("specular").iter().map(|m| m.specular_model).collect();
        assert!(models.contains(&SpecularModel::Phong) && models.contains(&SpecularModel::BlinnPhong));
        assert!(has("gloss", MapKind::Gloss));
        assert!(has("normal-tangent", MapKind::Normal));
        assert!(has("normal-object", MapKind::ObjectNormal) && has("normal-object", MapKind::Normal));
        let bump = materials_of("bump");
        assert!(bump.iter().all(|m| m.map(MapKind::Bump).is_some()));
        assert!(bump.iter().any(|m| m.bump_mode == BumpMode::TexelDifferences));
        assert!(bump.iter().any(|m| m.bump_mode == BumpMode::SurfaceGradient));
        let mask = materials_of("alpha-mask");
        assert!(mask.iter().any(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. }) && m.map(MapKind::Alpha).is_some()));
        assert!(mask.iter().filter(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. })).all(|m| m.double_sided));
        let blend = build("alpha-blend").unwrap();
        let panes: Vec<&Object> =
            blend.objects.iter().filter(|o| blend.materials[o.material].alpha_mode == AlphaMode::Blend).collect();
        assert_eq!(panes.len(), 3);
        assert!(blend.objects.iter().any(|o| blend.materials[o.material].alpha_mode == AlphaMode::Opaque));
        let reflect = build("envmap-reflect").unwrap();
        assert!(reflect.sky && reflect.environment.is_some());
        assert!(reflect.materials.iter().any(|m| matches!(m.environment, Some(EnvironmentMode::Reflect { .. }))));
        let refract = build("envmap-refract").unwrap();
        assert!(
            refract.sky
                && refract.materials.iter().all(|m| matches!(m.environment, Some(EnvironmentMode::Refract { .. })))
        );
        assert!(refract.materials.iter().all(|m| (m.ior - 1.5).abs() < 0.1));
    }

    #[test]
    fn lightmap_reads_uv_set_1_with_its_own_layout() {
        let scene = build("lightmap").unwrap();
        assert!(scene.lights.is_empty(), "all light is baked");
        let mut spaces = Vec::new();
        for o in &scene.objects {
            let m = &scene.materials[o.material];
            let map = m.map(MapKind::LightMap).unwrap();
            assert_eq!((map.uv_set, map.wrap), (1, Wrap::ClampToEdge));
            spaces.push(map.texture.color_space);
            assert_eq!(o.mesh.uvs1.len(), o.mesh.positions.len());
        }
        assert!(spaces.contains(&ColorSpace::Float) && spaces.contains(&ColorSpace::Srgb));
        let floor = &scene.objects[0].mesh;
        assert!(floor.uvs.iter().zip(&floor.uvs1).any(|(a, b)| (*a - *b).length() > 0.1), "uv 1 differs from uv 0");
        assert!(floor.uvs1.iter().all(|uv| uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all()));
        // The two walls' charts do not overlap in the atlas.
        let walls = &scene.objects[1].mesh;
        let (a, b) = (&walls.uvs1[0..4], &walls.uvs1[4..8]);
        let max_x = a.iter().map(|v| v.x).fold(f32::MIN, f32::max);
        let min_x = b.iter().map(|v| v.x).fold(f32::MAX, f32::min);
        assert!(max_x < min_x);
    }

    #[test]
    fn wrap_modes_shows_each_mode_over_minus_half_to_one_and_a_half() {
        let scene = build("wrap-modes").unwrap();
        let quads: Vec<&TextureMap> = scene
            .materials
            .iter()
            .filter_map(|m| m.map(MapKind::Diffuse))
            .filter(|m| m.filter == Filter::Nearest)
            .collect();
        let wraps: Vec<Wrap> = quads.iter().map(|m| m.wrap).collect();
        assert_eq!(wraps, [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder]);
        for m in quads {
            assert_eq!(m.transform.apply(Vec2::ZERO), Vec2::splat(-0.5));
            assert_eq!(m.transform.apply(Vec2::ONE), Vec2::splat(1.5));
        }
    }

    #[test]
    fn projector_scenes_have_real_uvs() {
        for name in ["uv-planar", "uv-spherical", "uv-cylindrical", "uv-box"] {
            let scene = build(name).unwrap();
            for o in &scene.objects {
                let spread = o.mesh.uvs.iter().fold((Vec2::MAX, Vec2::MIN), |(lo, hi), uv| (lo.min(*uv), hi.max(*uv)));
                assert!((spread.1 - spread.0).min_element() > 0.3, "{name}: `{}` uvs span {spread:?}", o.mesh.name);
            }
        }
    }

    fn assert_ccw_outside(mesh: &Mesh) {
        mesh.validate().unwrap();
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
            let geometric = (b - a).cross(c - a);
            assert!(geometric.length() > 0.0, "{}: degenerate triangle {tri:?}", mesh.name);
            for &i in tri {
                let n = mesh.normals[i as usize];
                assert!((n.length() - 1.0).abs() < 1e-4, "{}: normal {n}", mesh.name);
                assert!(geometric.dot(n) > 0.0, "{}: triangle {tri:?} winds against {n}", mesh.name);
            }
        }
    }

    #[test]
    fn helper_meshes_wind_outward() {
        assert_ccw_outside(&cylinder("c", 0.8, 2.0, 12, 3));
        assert_ccw_outside(&blob("b"));
        let mut room = Mesh::default();
        let chart = Chart {
            origin: Vec3::new(-2.0, 3.0, 2.0),
            u_edge: Vec3::new(0.0, 0.0, -4.0),
            v_edge: Vec3::new(0.0, -3.0, 0.0),
            uv0_max: Vec2::ONE,
            atlas_min: Vec2::ZERO,
            atlas_max: Vec2::ONE,
        };
        chart.push_to(&mut room);
        assert_ccw_outside(&room);
        assert_eq!(room.normals[0], Vec3::X);
    }

    #[test]
    fn cylinder_uvs_follow_the_sphere_convention() {
        let mesh = cylinder("c", 1.0, 2.0, 16, 2);
        let at = |uv: Vec2| mesh.positions[mesh.uvs.iter().position(|&q| q == uv).unwrap()];
        assert!(at(Vec2::new(0.5, 0.5)).abs_diff_eq(Vec3::Z, 1e-6), "u = 0.5 faces +Z");
        assert!(at(Vec2::new(0.5 + 1.0 / 16.0, 0.5)).x > 0.0, "u grows to the right");
        assert!(at(Vec2::new(0.5, 0.0)).y > 0.0, "v = 0 at the top");
    }
}
