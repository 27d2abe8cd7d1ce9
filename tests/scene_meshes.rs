//! Every object of a scene file keeps its own mesh, whatever its shape, its material (with or
//! without tangents or a second uv set) and its uv changes — the regression guard for a
//! derived-mesh cache that was keyed by the address of a mesh already dropped, so a later
//! shape reused an earlier one's geometry.

mod common;

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use lamina::scene::file::load_scene;
use lamina::scene::obj::ObjOptions;
use lamina::scene::{Mesh, Scene, shapes};
use proptest::prelude::*;

fn temp_dir(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("scene_meshes").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A flat normal map, a light map, and a tetrahedron OBJ with uvs.
fn write_assets(dir: &Path) {
    image::RgbaImage::from_pixel(4, 4, image::Rgba([128, 128, 255, 255])).save(dir.join("flat_n.png")).unwrap();
    image::RgbaImage::from_pixel(4, 4, image::Rgba([200, 180, 160, 255])).save(dir.join("light.png")).unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n\
               f 1/1 3/3 2/2\nf 1/1 2/2 4/3\nf 1/1 4/3 3/2\nf 2/1 3/2 4/3\n";
    std::fs::write(dir.join("tetra.obj"), obj).unwrap();
}

#[derive(Clone, Copy, Debug)]
enum Shape {
    Quad,
    Sphere,
    Cube,
    Obj,
}

impl Shape {
    fn toml(self) -> &'static str {
        match self {
            Shape::Quad => "shape = \"quad\"\nsize = [1.5, 0.5]",
            Shape::Sphere => "shape = \"sphere\"\nradius = 0.6\nsegments = 12\nrings = 6",
            Shape::Cube => "shape = \"cube\"\nsize = 0.8",
            Shape::Obj => "mesh = \"tetra.obj\"",
        }
    }

    /// The mesh the object must end up with, up to vertex splitting.
    fn expected(self) -> Mesh {
        match self {
            Shape::Quad => shapes::quad("q", 1.5, 0.5, Vec2::ONE),
            Shape::Sphere => shapes::uv_sphere("s", 0.6, 12, 6),
            Shape::Cube => shapes::cube("c", 0.8),
            Shape::Obj => Mesh {
                positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
                indices: vec![0; 12],
                ..Default::default()
            },
        }
    }
}

const MATERIALS: &str = "
[materials.plain]
diffuse = [0.8, 0.8, 0.8]
[materials.normal]
[materials.normal.maps.normal]
file = \"flat_n.png\"
[materials.light]
[materials.light.maps.light]
file = \"light.png\"
[materials.both]
[materials.both.maps.normal]
file = \"flat_n.png\"
[materials.both.maps.light]
file = \"light.png\"
";

const MATERIAL_NAMES: [&str; 4] = ["plain", "normal", "light", "both"];

#[derive(Clone, Debug)]
struct ObjectSpec {
    shape: Shape,
    material: usize,
    projector: Option<&'static str>,
    uv_repeat: bool,
}

fn scene_text(objects: &[ObjectSpec]) -> String {
    let mut t = String::from("[camera]\neye = [0, 0, 8]\ntarget = [0, 0, 0]\n");
    t.push_str("[[lights]]\ntype = \"directional\"\ndirection = [0.3, -0.4, -1]\n");
    for (i, o) in objects.iter().enumerate() {
        t.push_str(&format!("[[objects]]\n{}\nmaterial = \"{}\"\n", o.shape.toml(), MATERIAL_NAMES[o.material]));
        t.push_str(&format!("translate = [{}, 0, 0]\n", i as f32 * 3.0));
        if let Some(p) = o.projector {
            t.push_str(&format!("uv_projector = {p}\n"));
        }
        if o.uv_repeat {
            t.push_str("uv_repeat = [2, 3]\n");
        }
    }
    t.push_str(MATERIALS);
    t
}

fn load(dir: &Path, text: &str) -> Scene {
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    load_scene(&path, &ObjOptions::default()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Object `i` of `scene` has the triangles and the object-space bounds of `shape`.
fn assert_own_mesh(scene: &Scene, i: usize, shape: Shape) -> Result<(), TestCaseError> {
    let (mesh, want) = (&scene.objects[i].mesh, shape.expected());
    prop_assert_eq!(mesh.triangle_count(), want.triangle_count(), "object {} ({:?}) triangle count", i, shape);
    let ((lo, hi), (wlo, whi)) = (mesh.bounds(), want.bounds());
    prop_assert!(
        lo.abs_diff_eq(wlo, 1e-5) && hi.abs_diff_eq(whi, 1e-5),
        "object {} ({:?}) bounds {:?} instead of {:?}",
        i,
        shape,
        (lo, hi),
        (wlo, whi)
    );
    Ok(())
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![Just(Shape::Quad), Just(Shape::Sphere), Just(Shape::Cube), Just(Shape::Obj)]
}

fn object() -> impl Strategy<Value = ObjectSpec> {
    let projector = prop_oneof![
        Just(None),
        Just(Some("{ type = \"spherical\" }")),
        Just(Some("{ type = \"planar\", origin = [-1, 1, 0], u_axis = [2, 0, 0], v_axis = [0, -2, 0] }")),
        Just(Some("{ type = \"box\", size = 2 }")),
    ];
    (shape(), 0..MATERIAL_NAMES.len(), projector, any::<bool>())
        .prop_map(|(shape, material, projector, uv_repeat)| ObjectSpec { shape, material, projector, uv_repeat })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_object_of_a_scene_file_keeps_its_own_mesh(objects in prop::collection::vec(object(), 1..7)) {
        let dir = temp_dir("property");
        write_assets(&dir);
        let scene = load(&dir, &scene_text(&objects));
        prop_assert_eq!(scene.objects.len(), objects.len());
        for (i, o) in objects.iter().enumerate() {
            assert_own_mesh(&scene, i, o.shape)?;
            let m = &scene.materials[scene.objects[i].material];
            prop_assert!(!m.needs_tangents() || !scene.objects[i].mesh.tangents.is_empty());
            prop_assert!(!m.needs_uv1() || !scene.objects[i].mesh.uvs1.is_empty());
        }
    }
}

/// The scene the bug report named: three normal-mapped objects, each a different shape; its
/// files in a folder of `test`'s own (tests run in parallel: a shared folder is removed and
/// rewritten under another test's loader).
fn quad_sphere_cube(test: &str) -> (PathBuf, Scene) {
    let dir = temp_dir(&format!("quad_sphere_cube-{test}"));
    write_assets(&dir);
    let spec = |shape| ObjectSpec { shape, material: 1, projector: None, uv_repeat: false };
    let scene = load(&dir, &scene_text(&[spec(Shape::Quad), spec(Shape::Sphere), spec(Shape::Cube)]));
    (dir, scene)
}

#[test]
fn normal_mapped_quad_sphere_and_cube_load_as_three_meshes() {
    let (_, scene) = quad_sphere_cube("load");
    for (i, shape) in [Shape::Quad, Shape::Sphere, Shape::Cube].into_iter().enumerate() {
        assert_own_mesh(&scene, i, shape).unwrap();
    }
    // Sphere first, then quad: the order that drew two spheres.
    let dir = temp_dir("sphere_quad");
    write_assets(&dir);
    let spec = |shape| ObjectSpec { shape, material: 1, projector: None, uv_repeat: false };
    let scene = load(&dir, &scene_text(&[spec(Shape::Sphere), spec(Shape::Quad)]));
    assert_own_mesh(&scene, 0, Shape::Sphere).unwrap();
    assert_own_mesh(&scene, 1, Shape::Quad).unwrap();
}

#[test]
fn each_object_rendered_alone_matches_its_pixels_in_the_whole_scene() {
    let Some(mut r) = common::renderer("scene_meshes") else { return };
    let (_, mut scene) = quad_sphere_cube("render");
    scene.camera.eye = glam::DVec3::new(3.0, 0.0, 9.0);
    scene.camera.target = glam::DVec3::new(3.0, 0.0, 0.0);
    let (w, h) = (240, 90);
    let whole = common::render_checked(&mut r, &scene, w, h);
    assert!(whole.stats.vertex_streams.contains(&"positionx3".to_string()), "{:?}", whole.stats.vertex_streams);
    let background = common::pixel(&whole, 0, 0);
    for i in 0..3 {
        let mut alone = scene.clone();
        alone.objects = vec![scene.objects[i].clone()];
        let frame = common::render_checked(&mut r, &alone, w, h);
        let mut covered = 0;
        for y in 0..h {
            for x in 0..w {
                let p = common::pixel(&frame, x, y);
                if p != background {
                    covered += 1;
                    assert_eq!(p, common::pixel(&whole, x, y), "object {i} at ({x}, {y})");
                }
            }
        }
        assert!(covered > 100, "object {i} covers only {covered} pixels");
    }
}
