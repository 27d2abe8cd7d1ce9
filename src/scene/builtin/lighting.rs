//! Teaching scenes for light that does not come from the scene's lights: `lightmap` (a
//! room lit only by baked light maps on uv set 1, with the charts that lay out its atlas),
//! `ambient` (ambient light alone, with and without an ambient-occlusion map) and
//! `envmap-reflect` / `envmap-refract` (the procedural sky reflected and refracted).

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{add_material, add_object, base_scene, camera, generated, generated_call, sun, tilt, translate};
use crate::scene::procedural::{self, Bake, BakeSurface};
use crate::scene::{EnvironmentMode, Filter, MapKind, Material, Mesh, Scene, Texture, TextureMap, Wrap, shapes};

/// A light-map chart of the `lightmap` room: one rectangle, its uv-0 tiling and its place
/// in the shared atlas (uv set 1).
pub(super) struct Chart {
    /// World position of the top-left corner (seen from the front).
    pub(super) origin: Vec3,
    /// Along the top edge.
    pub(super) u_edge: Vec3,
    /// Down the left edge.
    pub(super) v_edge: Vec3,
    /// uv 0 at the bottom-right corner (uv 0 runs from (0, 0) at the top-left).
    pub(super) uv0_max: Vec2,
    /// The chart's rectangle in the atlas.
    pub(super) atlas_min: Vec2,
    /// The chart's rectangle in the atlas.
    pub(super) atlas_max: Vec2,
}

impl Chart {
    pub(super) fn surface(&self) -> BakeSurface {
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
    pub(super) fn push_to(&self, mesh: &mut Mesh) {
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
/// own sRGB light map. The scene has no lights and no ambient light: what shows is the light
/// map's term `k_d × L_map` alone (the bake already holds the ambient fill).
pub(super) fn lightmap() -> crate::Result<Scene> {
    const ATLAS: u32 = 256;
    let mut scene = base_scene("lightmap", camera(Vec3::new(3.0, 2.5, 3.6), Vec3::new(-0.6, 0.8, -0.6)));
    scene.ambient_light = Vec3::ZERO;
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
    let room_map = generated(&format!("lightmap scene: room light map {ATLAS}"), || {
        let room = procedural::bake_light_map(ATLAS, ATLAS, &[floor.surface(), back.surface(), left.surface()], &bake)?;
        procedural::light_map_float("room light map", ATLAS, ATLAS, &room)
    })?;
    let ball_map = generated("lightmap scene: sphere light map 128x64", || {
        let sphere = [BakeSurface::Sphere { center: ball_centre, radius: ball_radius }];
        procedural::light_map_srgb("sphere light map", 128, 64, &procedural::bake_light_map(128, 64, &sphere, &bake)?)
    })?;

    // Clamped, not repeated: a light map is an atlas, not a tile, and repeating would let
    // filtering at the sphere's north pole (v = 0) blend in its south pole (v = 1).
    let baked = |name: &str, albedo: Vec3, light_map: &Arc<Texture>| {
        let mut m = Material { diffuse_color: albedo, ambient_color: albedo, ..Material::named(name) };
        m.set_map(MapKind::LightMap, Some(TextureMap::new(light_map.clone()).wrap(Wrap::ClampToEdge)));
        m
    };
    let mut floor_material = baked("tiled floor", Vec3::ONE, &room_map);
    let tiles = TextureMap::new(generated_call!(tile_diffuse(256, 256))?).filter(Filter::Anisotropic);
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

/// Ambient light alone, `I = k_a L_a`, in two identical room corners with a ball: the left
/// one's materials carry an ambient map — occlusion baked from the floor, the walls and the
/// ball (uv set 1) — the right one's do not. Without the map every surface is one flat
/// colour and the ball a disc; with it the corners darken, the ball sits in its contact
/// shadow and gains its round shape. No lights at all.
pub(super) fn ambient() -> crate::Result<Scene> {
    const ATLAS: u32 = 128;
    let mut scene = base_scene("ambient", camera(Vec3::new(0.0, 2.1, 5.1), Vec3::new(0.0, 0.6, -0.2)));
    scene.ambient_light = Vec3::ONE;
    // One corner in local space: the floor, the back wall (z = −1) and the left wall (x = −1).
    let floor = Chart {
        origin: Vec3::new(-1.0, 0.0, -1.0),
        u_edge: Vec3::new(2.0, 0.0, 0.0),
        v_edge: Vec3::new(0.0, 0.0, 2.0),
        uv0_max: Vec2::ONE,
        atlas_min: Vec2::new(0.02, 0.52),
        atlas_max: Vec2::new(0.48, 0.98),
    };
    let back = Chart {
        origin: Vec3::new(-1.0, 1.5, -1.0),
        u_edge: Vec3::new(2.0, 0.0, 0.0),
        v_edge: Vec3::new(0.0, -1.5, 0.0),
        uv0_max: Vec2::ONE,
        atlas_min: Vec2::new(0.02, 0.02),
        atlas_max: Vec2::new(0.48, 0.365),
    };
    let left = Chart {
        origin: Vec3::new(-1.0, 1.5, 1.0),
        u_edge: Vec3::new(0.0, 0.0, -2.0),
        v_edge: Vec3::new(0.0, -1.5, 0.0),
        uv0_max: Vec2::ONE,
        atlas_min: Vec2::new(0.52, 0.02),
        atlas_max: Vec2::new(0.98, 0.365),
    };
    let (ball_centre, ball_radius) = (Vec3::new(-0.3, 0.42, -0.25), 0.42);
    // Occlusion only: no light, unit ambient, so the bake is the fraction of sky each point sees.
    let occlusion = Bake {
        light_position: Vec3::Y,
        light_color: Vec3::ZERO,
        attenuation: Vec3::X,
        light_radius: 0.1,
        ambient: Vec3::ONE,
        spheres: vec![(ball_centre, ball_radius)],
        planes: vec![(Vec3::ZERO, Vec3::Y), (Vec3::new(0.0, 0.0, -1.0), Vec3::Z), (Vec3::new(-1.0, 0.0, 0.0), Vec3::X)],
    };
    let room_ao = generated(&format!("ambient scene: corner occlusion {ATLAS}"), || {
        let surfaces = [floor.surface(), back.surface(), left.surface()];
        procedural::light_map_srgb(
            "corner occlusion",
            ATLAS,
            ATLAS,
            &procedural::bake_light_map(ATLAS, ATLAS, &surfaces, &occlusion)?,
        )
    })?;
    let ball_ao = generated("ambient scene: ball occlusion 64x32", || {
        let sphere = [BakeSurface::Sphere { center: ball_centre, radius: ball_radius }];
        procedural::light_map_srgb("ball occlusion", 64, 32, &procedural::bake_light_map(64, 32, &sphere, &occlusion)?)
    })?;

    let surfaces = [
        ("floor", Vec3::new(0.78, 0.72, 0.62)),
        ("walls", Vec3::new(0.86, 0.85, 0.82)),
        ("ball", Vec3::new(0.9, 0.55, 0.3)),
    ];
    let mut plain = Vec::new();
    let mut occluded = Vec::new();
    for (i, (name, albedo)) in surfaces.into_iter().enumerate() {
        let m = Material {
            diffuse_color: albedo,
            ambient_color: albedo,
            specular_color: Vec3::ZERO,
            ..Material::named(name)
        };
        plain.push(add_material(&mut scene, m.clone()));
        let ao = if i == 2 { &ball_ao } else { &room_ao };
        let map = TextureMap::new(ao.clone()).wrap(Wrap::ClampToEdge).uv_set(1);
        let mut m = Material { name: format!("{name}, ambient map"), ..m };
        m.set_map(MapKind::Ambient, Some(map));
        occluded.push(add_material(&mut scene, m));
    }
    let mut floor_mesh = Mesh { name: "corner floor".into(), ..Default::default() };
    floor.push_to(&mut floor_mesh);
    let mut walls_mesh = Mesh { name: "corner walls".into(), ..Default::default() };
    back.push_to(&mut walls_mesh);
    left.push_to(&mut walls_mesh);
    let mut ball_mesh = shapes::uv_sphere("corner ball", ball_radius, 48, 24);
    ball_mesh.uvs1 = ball_mesh.uvs.clone();
    let meshes = [Arc::new(floor_mesh), Arc::new(walls_mesh), Arc::new(ball_mesh)];
    let offsets = [Mat4::IDENTITY, Mat4::IDENTITY, Mat4::from_translation(ball_centre)];
    // Left: with the map. Right: the mirror image (walls at the back and on the right), without.
    let left_corner = translate(-1.2, 0.0, 0.0);
    let right_corner = translate(1.2, 0.0, 0.0) * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    for (corner, materials) in [(left_corner, &occluded), (right_corner, &plain)] {
        for ((mesh, offset), &material) in meshes.iter().zip(offsets).zip(materials.iter()) {
            scene.objects.push(crate::scene::Object::new(mesh.clone(), material, corner * offset));
        }
    }
    Ok(scene)
}

/// Reflections of the procedural sky: a chrome-like sphere (Schlick's Fresnel is for
/// dielectrics, so a metal is faked with ior 25, F0 ≈ 0.85) and a red lacquer sphere at ior
/// 1.5 (F0 = 0.04: reflections mostly at grazing angles).
pub(super) fn envmap_reflect() -> crate::Result<Scene> {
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
pub(super) fn envmap_refract() -> crate::Result<Scene> {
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
    scene.environment = Some(generated_call!(sky_cube(size))?);
    scene.sky = true;
    scene.lights.push(sun(-procedural::sky_sun_direction(), Vec3::new(1.0, 0.95, 0.85)));
    scene.ambient_light = Vec3::new(0.08, 0.1, 0.14);
    Ok(())
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use crate::scene::builtin::build;
    use crate::scene::{ColorSpace, MapKind, Wrap};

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
}
