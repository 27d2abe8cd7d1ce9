//! OBJ/MTL and TOML scene loading, without a GPU: every file is written by the test into a
//! fresh temporary folder, so the fixtures are visible right next to the assertions.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3};
use lamina::scene::file::{load, load_scene, scene_from_obj};
use lamina::scene::obj::{MissingTextures, ObjOptions, load_obj};
use lamina::scene::{
    AlphaMode, BumpMode, ColorSpace, EnvironmentMode, Filter, Light, MapKind, Material, SpecularModel, Wrap,
};

/// A fresh, empty folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("loaders").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&path, text).unwrap();
    path
}

/// A 2 × 2 PNG of one colour.
fn png(dir: &Path, name: &str, rgba: [u8; 4]) {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    image::RgbaImage::from_pixel(2, 2, image::Rgba(rgba)).save(path).unwrap();
}

fn err(r: lamina::Result<impl std::fmt::Debug>) -> String {
    r.unwrap_err().to_string()
}

fn opts() -> ObjOptions {
    ObjOptions::default()
}

/// One textured, normalled quad (z = 0, facing +Z) in two halves with two materials.
const QUAD_OBJ: &str = "\
mtllib all.mtl
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
o left
usemtl colours
f 1/1/1 2/2/1 3/3/1
o right
usemtl bumpy
f 1/1/1 3/3/1 4/4/1
";

const CUBE_FACES: [&str; 6] = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"];

/// MTL with every supported statement and option.
const ALL_MTL: &str = "\
# every statement lamina reads
newmtl colours
Kd 0.5 0.25 0.125
Ka 0.1
Ks 0.3 0.3 0.3
Ke 0.01 0.02 0.03
Ns 64
Ni 1.33
d 0.75
illum 3
Pr 0.5
map_Kd -s 2 3 1 -o 0.25 0.5 0 -clamp on textures/diffuse map.png
map_Ka -blendu on -blendv off -boost 2 -mm 0 1 -texres 512 -imfchan r ambient.png
map_Ks specular.png
map_Ns gloss.png
map_Ke emission.png
map_d -cc off alpha.png
refl -type cube_right px.png
refl -type cube_left nx.png
refl -type cube_top py.png
refl -type cube_bottom ny.png
refl -type cube_front pz.png
refl -type cube_back nz.png

newmtl bumpy
Kd 1 1 1
Tr 0.0
illum 1
map_bump -bm 0.5 -imfchan l height.png
norm normal.png

newmtl unlit
Kd 0.2 0.4 0.6
map_Kd ambient.png
illum 0

newmtl displaced
disp -bm 2 height.png
illum 2

newmtl glass
Ks 1 1 1
d 0.2
illum 7
refl -type cube_right px.png
refl -type cube_left nx.png
refl -type cube_top py.png
refl -type cube_bottom ny.png
refl -type cube_front pz.png
refl -type cube_back nz.png
";

/// Writes QUAD_OBJ, ALL_MTL and every texture they name.
fn write_all(dir: &Path) -> PathBuf {
    let obj = write(dir, "quad.obj", QUAD_OBJ);
    write(dir, "all.mtl", ALL_MTL);
    for name in ["textures/diffuse map.png", "ambient.png", "specular.png", "gloss.png", "emission.png", "alpha.png"] {
        png(dir, name, [200, 100, 50, 255]);
    }
    png(dir, "height.png", [128, 128, 128, 255]);
    png(dir, "normal.png", [128, 128, 255, 255]);
    for (i, f) in CUBE_FACES.iter().enumerate() {
        png(dir, f, [i as u8 * 40, 0, 0, 255]);
    }
    obj
}

fn material<'a>(materials: &'a [Material], name: &str) -> &'a Material {
    materials.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no material `{name}`"))
}

fn map_kind(m: &Material, kind: MapKind) -> (ColorSpace, String) {
    let map = m.map(kind).unwrap_or_else(|| panic!("`{}` has no {} map", m.name, kind.name()));
    (map.texture.color_space, map.texture.name.clone())
}

#[test]
fn every_mtl_statement_lands_in_the_material() {
    let dir = temp_dir("every_mtl_statement");
    let scene = load_obj(&write_all(&dir), &opts()).unwrap();
    let m = material(&scene.materials, "colours");
    assert_eq!(m.diffuse_color, Vec3::new(0.5, 0.25, 0.125), "Kd is taken as linear, as written");
    assert_eq!(m.ambient_color, Vec3::splat(0.1), "one value is grey");
    assert_eq!(m.specular_color, Vec3::splat(0.3));
    assert_eq!(m.emission_color, Vec3::new(0.01, 0.02, 0.03));
    assert_eq!((m.shininess, m.ior, m.opacity), (64.0, 1.33, 0.75));
    assert_eq!(m.alpha_mode, AlphaMode::Blend, "d < 1 and map_d blend");
    assert_eq!(m.specular_model, SpecularModel::BlinnPhong);
    assert_eq!(m.environment, Some(EnvironmentMode::Reflect { strength: 0.3 }), "illum 3 + refl reflects by Ks");

    for (kind, cs) in [
        (MapKind::Diffuse, ColorSpace::Srgb),
        (MapKind::Ambient, ColorSpace::Srgb),
        (MapKind::Specular, ColorSpace::Srgb),
        (MapKind::Gloss, ColorSpace::Linear),
        (MapKind::Emission, ColorSpace::Srgb),
        (MapKind::Alpha, ColorSpace::Linear),
    ] {
        assert_eq!(map_kind(m, kind).0, cs, "{} map colour space", kind.name());
    }
    let diffuse = m.map(MapKind::Diffuse).unwrap();
    assert!(map_kind(m, MapKind::Diffuse).1.ends_with("diffuse map.png"), "file names may hold spaces");
    assert_eq!(diffuse.wrap, Wrap::ClampToEdge);
    assert_eq!(diffuse.transform.scale, Vec2::new(2.0, 3.0));
    // MTL's v-up offset 0.5 with scale 3 is lamina's v-down offset 1 − 3 − 0.5.
    assert_eq!(diffuse.transform.offset, Vec2::new(0.25, -2.5));
    let ambient = m.map(MapKind::Ambient).unwrap();
    assert_eq!(
        (ambient.wrap, ambient.transform.scale, ambient.transform.offset),
        (Wrap::Repeat, Vec2::ONE, Vec2::ZERO)
    );
    let same_texel = |uv_obj: Vec2| {
        let ours = diffuse.transform.apply(Vec2::new(uv_obj.x, 1.0 - uv_obj.y));
        let theirs = uv_obj * Vec2::new(2.0, 3.0) + Vec2::new(0.25, 0.5);
        assert!((ours - Vec2::new(theirs.x, 1.0 - theirs.y)).length() < 1e-5, "{uv_obj}: {ours} vs {theirs}");
    };
    same_texel(Vec2::new(0.1, 0.7));
    same_texel(Vec2::new(0.9, 0.2));

    let env = scene.environment.as_ref().expect("six refl faces make an environment");
    assert_eq!((env.layers, env.width, env.color_space), (6, 2, ColorSpace::Srgb));
    for i in 0..6 {
        assert_eq!(env.rgba8[i * 16], i as u8 * 40, "face {i} in +X −X +Y −Y +Z −Z order");
    }
}

#[test]
fn illum_and_bump_statements_map_as_documented() {
    let dir = temp_dir("illum_and_bump");
    let scene = load_obj(&write_all(&dir), &opts()).unwrap();

    let bumpy = material(&scene.materials, "bumpy");
    assert_eq!(bumpy.specular_color, Vec3::ZERO, "illum 1: no specular");
    assert_eq!((bumpy.opacity, bumpy.alpha_mode), (1.0, AlphaMode::Opaque), "Tr 0 is opaque");
    assert_eq!(map_kind(bumpy, MapKind::Bump).0, ColorSpace::Linear);
    assert_eq!(map_kind(bumpy, MapKind::Normal).0, ColorSpace::Linear);
    assert_eq!((bumpy.bump_scale, bumpy.bump_mode), (0.5, BumpMode::TexelDifferences));

    let unlit = material(&scene.materials, "unlit");
    assert_eq!(unlit.emission_color, Vec3::new(0.2, 0.4, 0.6), "illum 0: Kd becomes the emission");
    assert!(unlit.map(MapKind::Emission).is_some(), "illum 0: map_Kd becomes the emission map");
    assert_eq!((unlit.diffuse_color, unlit.ambient_color, unlit.specular_color), (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO));

    let displaced = material(&scene.materials, "displaced");
    assert!(displaced.map(MapKind::Bump).is_some(), "disp is a bump map");
    assert_eq!(displaced.bump_scale, 2.0);
    assert_eq!(displaced.environment, None);

    let glass = material(&scene.materials, "glass");
    assert_eq!(glass.environment, Some(EnvironmentMode::Refract { strength: 0.8 }), "illum 7: refraction by 1 − d");
    assert_eq!((glass.opacity, glass.alpha_mode), (1.0, AlphaMode::Opaque), "refraction carries the see-through");

    // The mesh using the normal-mapped material has tangents, the other does not need them.
    for lamina::scene::obj::ObjMesh { mesh, material: mi, .. } in &scene.meshes {
        assert_eq!(!mesh.tangents.is_empty(), scene.materials[*mi].needs_tangents(), "{}", mesh.name);
        mesh.validate().unwrap();
    }
    assert_eq!(scene.meshes.len(), 2);
}

#[test]
fn obj_v_is_flipped_to_lamina_convention() {
    let dir = temp_dir("v_flip");
    let scene = load_obj(&write_all(&dir), &opts()).unwrap();
    let mesh = &scene.meshes[0].mesh;
    let at = |p: Vec3| mesh.uvs[mesh.positions.iter().position(|q| *q == p).unwrap()];
    assert_eq!(at(Vec3::new(-1.0, -1.0, 0.0)), Vec2::new(0.0, 1.0), "vt 0 0 (image bottom) is v = 1");
    assert_eq!(at(Vec3::new(1.0, 1.0, 0.0)), Vec2::new(1.0, 0.0), "vt 1 1 (image top) is v = 0");
    assert!(mesh.normals.iter().all(|n| *n == Vec3::Z));
}

#[test]
fn missing_texture_error_names_mtl_line_and_texture() {
    let dir = temp_dir("missing_texture");
    write(&dir, "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    write(&dir, "m.mtl", "newmtl a\nKd 1 1 1\n\nmap_Kd -s 2 2 gone/missing.png\n");
    let msg = err(load_obj(&dir.join("m.obj"), &opts()));
    assert!(msg.contains("m.mtl:4"), "names the MTL file and line: {msg}");
    assert!(msg.contains("gone/missing.png"), "names the texture: {msg}");
}

#[test]
fn checker_replaces_missing_textures_when_asked() {
    let dir = temp_dir("checker");
    write(&dir, "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    write(&dir, "m.mtl", "newmtl a\nmap_Kd missing.png\nnorm missing_normal.png\n");
    let scene =
        load_obj(&dir.join("m.obj"), &ObjOptions { missing_textures: MissingTextures::Checker, ..Default::default() })
            .unwrap();
    let m = &scene.materials[0];
    let t = &m.map(MapKind::Diffuse).unwrap().texture;
    assert_eq!((t.width, t.height, t.color_space), (8, 8, ColorSpace::Srgb));
    assert_eq!((t.texel(0, 0), t.texel(1, 0)), ([255, 0, 255, 255], [0, 0, 0, 255]));
    assert_eq!(m.map(MapKind::Normal).unwrap().texture.color_space, ColorSpace::Linear);
    assert!(!scene.meshes[0].mesh.tangents.is_empty());
}

#[test]
fn malformed_mtl_statements_error_with_file_and_line() {
    let dir = temp_dir("malformed_mtl");
    write(&dir, "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    for (mtl, line, needle) in [
        ("newmtl a\nKd 1 2\n", 2, "Kd"),
        ("newmtl a\nNs shiny\n", 2, "shiny"),
        ("newmtl a\n\nd 1.5\n", 3, "d"),
        ("newmtl a\nillum 12\n", 2, "illum"),
        ("Kd 1 1 1\n", 1, "newmtl"),
        ("newmtl a\nmap_Kd -s\n", 2, "map_Kd"),
        ("newmtl a\nmap_Kd -frobnicate 3 x.png\n", 2, "-frobnicate"),
        ("newmtl a\nrefl -type sphere env.png\n", 2, "sphere environment maps are not supported"),
        ("newmtl a\nrefl -type cube_top py.png\n", 2, "cube_right"),
    ] {
        write(&dir, "m.mtl", mtl);
        let msg = err(load_obj(&dir.join("m.obj"), &opts()));
        assert!(msg.contains(&format!("m.mtl:{line}")) && msg.contains(needle), "{mtl:?}: {msg}");
    }
}

#[test]
fn unknown_mtl_statements_are_ignored() {
    let dir = temp_dir("unknown_mtl");
    write(&dir, "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    write(&dir, "m.mtl", "newmtl a\nPr 0.5\nTf 1 1 1\nsharpness 60\nKd 0.5 0.5 0.5\n");
    let scene = load_obj(&dir.join("m.obj"), &opts()).unwrap();
    assert_eq!(scene.materials[0].diffuse_color, Vec3::splat(0.5));
}

/// What other loaders accept, lamina loads too — with a warning naming file (and line) —
/// and refuses with `strict`.
#[test]
fn real_world_quirks_load_with_a_warning_and_fail_when_strict() {
    let dir = temp_dir("quirks");
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
    // (OBJ file, its text, MTL file and bytes, what the warning must name, a check)
    let latin1_mtl: &[u8] = b"newmtl Caf\xE9\nKd 0.5 0.5 0.5\n";
    let utf16: Vec<u8> = [0xFF, 0xFE]
        .into_iter()
        .chain(format!("mtllib w.mtl\n{tri}usemtl white\nf 1/1 2/2 3/3\n").encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    type Case<'a> = (&'a str, Vec<u8>, Option<(&'a str, &'a [u8])>, &'a str);
    let cases: Vec<Case> = vec![
        (
            "latin1.obj",
            [b"mtllib latin1.mtl\n".as_slice(), tri.as_bytes(), b"usemtl Caf\xE9\nf 1/1 2/2 3/3\n"].concat(),
            Some(("latin1.mtl", latin1_mtl)),
            "latin1.mtl:1",
        ),
        (
            "unnamed.obj",
            format!("mtllib unnamed.mtl\n{tri}usemtl\nf 1/1 2/2 3/3\n").into_bytes(),
            Some(("unnamed.mtl", b"newmtl\nKd 0.2 0.4 0.6\n")),
            "unnamed.mtl:1",
        ),
        ("no_mtl.obj", format!("mtllib nowhere.mtl\n{tri}usemtl x\nf 1/1 2/2 3/3\n").into_bytes(), None, "nowhere.mtl"),
        ("colours.obj", "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\n".as_bytes().to_vec(), None, "colours.obj:1"),
        ("utf16.obj", utf16, Some(("w.mtl", b"newmtl white\nKd 1 1 1\n")), "utf16.obj"),
        // A material no library defines (through the parallel reader, and through tobj, which
        // an `l` statement sends the file to).
        (
            "ghost.obj",
            format!("mtllib g.mtl\n{tri}usemtl ghost\nf 1/1 2/2 3/3\n").into_bytes(),
            Some(("g.mtl", b"newmtl white\nKd 1 1 1\n")),
            "`usemtl ghost`: no material library defines `ghost`",
        ),
        (
            "ghost_line.obj",
            format!("{tri}l 1 2\nusemtl ghost\nf 1/1 2/2 3/3\n").into_bytes(),
            None,
            "`usemtl ghost`: no material library defines `ghost`",
        ),
    ];
    for (obj, text, mtl, needle) in cases {
        std::fs::write(dir.join(obj), &text).unwrap();
        if let Some((name, bytes)) = mtl {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
        let scene = load_obj(&dir.join(obj), &opts()).unwrap_or_else(|e| panic!("{obj}: {e}"));
        assert!(
            scene.warnings.iter().any(|w| w.contains(needle)),
            "{obj}: warnings {:?} lack {needle}",
            scene.warnings
        );
        let strict = ObjOptions { strict: true, ..opts() };
        let msg = err(load_obj(&dir.join(obj), &strict));
        // Strict stops at the first problem, which may come before the one looked for.
        assert!((msg.contains(needle) || msg.contains(obj)) && msg.contains("--strict"), "{obj} strict: {msg}");
        match obj {
            "latin1.obj" => assert_eq!(scene.materials[scene.meshes[0].material].name, "Caf\u{e9}"),
            "unnamed.obj" => {
                assert_eq!(scene.materials[scene.meshes[0].material].diffuse_color, Vec3::new(0.2, 0.4, 0.6))
            }
            "no_mtl.obj" | "ghost.obj" | "ghost_line.obj" => {
                assert_eq!(scene.materials[scene.meshes[0].material].name, "default")
            }
            "utf16.obj" => assert_eq!(scene.materials[scene.meshes[0].material].name, "white"),
            _ => assert_eq!(scene.meshes[0].mesh.triangle_count(), 1),
        }
    }
}

#[test]
fn an_obj_without_uvs_under_a_textured_material_warns_naming_file_and_material() {
    let dir = temp_dir("no_uvs");
    png(&dir, "c.png", [200, 10, 10, 255]);
    write(&dir, "m.mtl", "newmtl painted\nmap_Kd c.png\n");
    write(&dir, "m.obj", "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nusemtl painted\nf 1 2 3\n");
    let scene = scene_from_obj(&dir.join("m.obj"), &opts()).unwrap();
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(scene.warnings[0].contains("m.obj") && scene.warnings[0].contains("`painted`"), "{:?}", scene.warnings);
    assert!(scene.objects[0].mesh.uvs.iter().all(|uv| *uv == Vec2::ZERO));
    let strict = ObjOptions { strict: true, ..opts() };
    assert!(err(scene_from_obj(&dir.join("m.obj"), &strict)).contains("painted"));
    // A fitted projector gives the corners distinct uvs, and silences the warning.
    for kind in ["planar", "spherical", "cylindrical", "box"] {
        let kind = lamina::scene::projector::ProjectorKind::parse(kind).unwrap();
        let o = ObjOptions { uv_projector: Some(kind), ..opts() };
        let scene = scene_from_obj(&dir.join("m.obj"), &o).unwrap();
        assert!(scene.warnings.is_empty(), "{kind:?}: {:?}", scene.warnings);
        let uvs = &scene.objects[0].mesh.uvs;
        assert!(uvs.iter().any(|uv| (*uv - uvs[0]).length() > 0.1), "{kind:?}: uvs {uvs:?}");
    }
    // Planar along −Z over the bounds: the bottom corners at v = 1 spanning u, the top
    // vertex at the top edge (v = 0) in the middle.
    let planar = ObjOptions { uv_projector: Some(lamina::scene::projector::ProjectorKind::Planar), ..opts() };
    let uvs = scene_from_obj(&dir.join("m.obj"), &planar).unwrap().objects[0].mesh.uvs.clone();
    let want = [Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(0.5, 0.0)];
    assert!(uvs.iter().zip(want).all(|(a, b)| (*a - b).length() < 1e-5), "{uvs:?}");
    // In a scene file, the object's `uv_projector` does the same.
    let toml = "[[objects]]\nmesh = \"m.obj\"\nuv_projector = { type = \"spherical\" }\n";
    let scene = load_scene(&write(&dir, "s.toml", toml), &opts()).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let uvs = &scene.objects[0].mesh.uvs;
    assert!(uvs.iter().any(|uv| (*uv - uvs[0]).length() > 0.1), "{uvs:?}");
    let scene = load_scene(&write(&dir, "t.toml", "[[objects]]\nmesh = \"m.obj\"\n"), &opts()).unwrap();
    assert!(scene.warnings.iter().any(|w| w.contains("painted")), "{:?}", scene.warnings);
}

#[test]
fn broken_obj_files_error_naming_the_file() {
    let dir = temp_dir("broken_obj");
    for (name, text, needle) in [
        ("garbage.obj", "v 1 2 x\nv 0 0 0\nv 1 1 1\nf 1 2 3\n", "garbage.obj:1"),
        ("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n", "nan.obj:3"),
        ("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt inf 0\nf 1/1 2/1 3/1\n", "non-finite"),
        ("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "range.obj:4: face vertex index 9 is out of range"),
        ("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "zero.obj:4"),
        ("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//-1 3//-2\n", "normal index -2"),
        // Texture-coordinate and normal indices past what is defined, or 0, are errors too
        // (tobj, which reads files the parallel reader steps aside from, takes them as absent).
        ("vt9.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/9 2/9 3/9\n", "vt9.obj:4: face texture coordinate index 9"),
        ("vt0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/0 2/0 3/0\n", "vt0.obj:5: face texture coordinate index 0"),
        ("vn0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//0 2//0 3//0\n", "vn0.obj:5: face normal index 0"),
        ("vn-1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//-1 2//-1 3//-1\n", "vn-1.obj:4: face normal index -1"),
        ("empty.obj", "this is not an obj file\n", "no triangles"),
    ] {
        let path = write(&dir, name, text);
        let msg = err(load_obj(&path, &opts()));
        assert!(msg.contains(name) && msg.contains(needle), "{name}: {msg}");
    }
    let msg = err(load_obj(&dir.join("absent.obj"), &opts()));
    assert!(msg.contains("absent.obj"), "{msg}");
}

#[cfg(unix)]
#[test]
fn device_files_are_refused_not_read_forever() {
    let dir = temp_dir("device_files");
    let obj = write(&dir, "z.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let msg = err(load_obj(&obj, &opts()));
    assert!(msg.contains("/dev/zero") && msg.contains("not a regular file"), "{msg}");
    write(&dir, "z.mtl", "newmtl m\nmap_Kd /dev/zero\n");
    let obj = write(&dir, "t.obj", "mtllib z.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl m\nf 1/1 2/1 3/1\n");
    let msg = err(load_obj(&obj, &opts()));
    assert!(msg.contains("z.mtl:2") && msg.contains("not a regular file"), "{msg}");
    let msg = err(load_scene(Path::new("/dev/zero"), &opts()));
    assert!(msg.contains("not a regular file"), "{msg}");
}

#[test]
fn missing_normals_are_flat_across_creases_and_smooth_elsewhere() {
    let dir = temp_dir("normals");
    // Two triangles folded 90° along the x axis, and a shallow 10° ridge.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\n\
                o ridge\nv 0 10 0\nv 1 10 0\nv 0.5 10.0872 1\nv 0.5 10.0872 -1\nf 6 5 7\nf 5 6 8\n";
    let scene = load_obj(&write(&dir, "n.obj", text), &opts()).unwrap();
    let folded = &scene.meshes[0].mesh;
    assert_eq!(folded.positions.len(), 6, "the crease splits shared vertices");
    for (tri, want) in folded.indices.chunks(3).zip([Vec3::Z, Vec3::Y]) {
        for &i in tri {
            assert!(folded.normals[i as usize].abs_diff_eq(want, 1e-6), "{}", folded.normals[i as usize]);
        }
    }
    let ridge = &scene.meshes[1].mesh;
    assert_eq!(ridge.positions.len(), 4, "a shallow ridge stays smooth");
    let shared = ridge.positions.iter().position(|p| *p == Vec3::new(0.0, 10.0, 0.0)).unwrap();
    assert!(ridge.normals[shared].abs_diff_eq(Vec3::Y, 1e-5), "{}", ridge.normals[shared]);
}

// --- scene files ------------------------------------------------------------------------

const SCENE: &str = r#"
name = "round trip"
ambient = [0.1, 0.2, 0.3]
background = [0.01, 0.02, 0.03]

[camera]
eye = [0, 1, 5]
target = [0, 0.5, 0]
fov_deg = 60
near = 0.05

[[lights]]
type = "directional"
direction = [0, -1, -1]
color = [1, 0.5, 0.25]
intensity = 2

[[lights]]
type = "point"
position = [1, 2, 3]
diffuse = [0.5, 0.5, 0.5]
specular = [0.25, 0.25, 0.25]
attenuation = [1, 0.1, 0.01]

[[lights]]
type = "spot"
position = [0, 4, 0]
direction = [0, -1, 0]
inner_deg = 20
outer_deg = 30

[environment]
faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"]
sky = true

[quality]
anisotropy = 8
lod_bias = -0.25
pack_maps = false
srgb_storage = "srgb8"
texel_aa = false

[[objects]]
mesh = "quad.obj"
translate = [1, 2, 3]
rotate_deg = [90, 0, 0]
scale = 2

[[objects]]
shape = "quad"
size = [4, 2]
uv_repeat = [3, 2]
material = "brick"
scale = [1, 2, 3]

[[objects]]
shape = "sphere"
radius = 0.5
material = "brick"

[[objects]]
shape = "cube"
size = 1.5
uv_projector = { type = "box", size = 1.5 }

[materials.brick]
diffuse = [0.9, 0.8, 0.7]
specular = [0.1, 0.1, 0.1]
shininess = 12
specular_model = "blinn-phong"
alpha = { mask = 0.25 }
normal_green_down = true
normal_two_channel = true
bump_mode = "surface-gradient"
bump_scale = 3.0
environment = { reflect = 0.5 }
double_sided = true

[materials.brick.maps.diffuse]
file = "textures/diffuse map.png"
wrap = "mirrored-repeat"
filter = "anisotropic"
scale = [2, 3]
offset = [0.5, 0.25]
rotate_deg = 90

[materials.brick.maps.normal]
file = "normal.png"
wrap = "clamp-to-border"
filter = "nearest"

[materials.brick.maps.light]
file = "ambient.png"
"#;

#[test]
fn scene_file_round_trip() {
    let dir = temp_dir("scene_round_trip");
    write_all(&dir);
    let scene = load_scene(&write(&dir, "scene.toml", SCENE), &opts()).unwrap();
    assert_eq!(scene.name, "round trip");
    assert_eq!((scene.ambient_light, scene.background), (Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.01, 0.02, 0.03)));
    let c = scene.camera;
    assert_eq!(
        (c.eye.as_vec3(), c.target.as_vec3(), c.up, c.near),
        (Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 0.05)
    );
    assert!((c.fov_y - 60f32.to_radians()).abs() < 1e-6);
    assert_eq!((scene.anisotropy, scene.lod_bias, scene.sky, scene.pack_maps), (8, -0.25, true, false));
    assert_eq!(scene.srgb_storage, lamina::scene::SrgbStorage::Srgb8);
    assert!(!scene.texel_aa);
    assert_eq!(scene.environment.as_ref().unwrap().layers, 6);

    assert_eq!(scene.lights.len(), 3);
    assert_eq!(
        scene.lights[0],
        Light::Directional {
            direction: Vec3::new(0.0, -1.0, -1.0),
            diffuse: Vec3::new(2.0, 1.0, 0.5),
            specular: Vec3::new(2.0, 1.0, 0.5),
            shadow: None,
        }
    );
    assert_eq!(
        scene.lights[1],
        Light::Point {
            position: Vec3::new(1.0, 2.0, 3.0).as_dvec3(),
            diffuse: Vec3::splat(0.5),
            specular: Vec3::splat(0.25),
            attenuation: Vec3::new(1.0, 0.1, 0.01),
            shadow: None,
        }
    );
    let Light::Spot { attenuation, inner, outer, diffuse, .. } = scene.lights[2] else { panic!("not a spot") };
    assert_eq!((attenuation, diffuse), (Vec3::new(1.0, 0.0, 0.05), Vec3::ONE), "defaults");
    assert!((inner - 20f32.to_radians()).abs() < 1e-6 && (outer - 30f32.to_radians()).abs() < 1e-6);

    // quad.obj has two sub-meshes with their MTL materials; then quad, sphere, cube.
    assert_eq!(scene.objects.len(), 5);
    let o = &scene.objects;
    assert_eq!(scene.materials[o[0].material].name, "colours");
    assert_eq!(scene.materials[o[1].material].name, "bumpy");
    let expected = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
        * Mat4::from_rotation_x(90f32.to_radians())
        * Mat4::from_scale(Vec3::splat(2.0));
    assert!(o[0].transform.as_mat4().abs_diff_eq(expected, 1e-6));
    assert!(!o[1].mesh.tangents.is_empty(), "the normal-mapped MTL material got tangents");

    let quad = &o[2];
    assert_eq!(quad.mesh.bounds(), (Vec3::new(-2.0, -1.0, 0.0), Vec3::new(2.0, 1.0, 0.0)));
    assert_eq!(quad.mesh.uvs.iter().fold(Vec2::ZERO, |a, b| a.max(*b)), Vec2::new(3.0, 2.0), "uv_repeat");
    assert!(quad.transform.as_mat4().abs_diff_eq(Mat4::from_scale(Vec3::new(1.0, 2.0, 3.0)), 1e-6));
    assert!(!quad.mesh.tangents.is_empty(), "brick has a normal map");
    let brick = &scene.materials[quad.material];
    assert_eq!(brick.name, "brick");
    assert_eq!(
        (brick.diffuse_color, brick.specular_color, brick.shininess),
        (Vec3::new(0.9, 0.8, 0.7), Vec3::splat(0.1), 12.0)
    );
    assert_eq!((brick.specular_model, brick.alpha_mode), (SpecularModel::BlinnPhong, AlphaMode::Mask { cutoff: 0.25 }));
    assert!(
        brick.normal_green_down && brick.normal_encoding == lamina::scene::NormalEncoding::Xy && brick.double_sided
    );
    assert_eq!((brick.bump_mode, brick.bump_scale), (BumpMode::SurfaceGradient, 3.0));
    assert_eq!(brick.environment, Some(EnvironmentMode::Reflect { strength: 0.5 }));
    let d = brick.map(MapKind::Diffuse).unwrap();
    assert_eq!(
        (d.wrap, d.filter, d.uv_set, d.texture.color_space),
        (Wrap::MirroredRepeat, Filter::Anisotropic, 0, ColorSpace::Srgb)
    );
    assert_eq!((d.transform.scale, d.transform.offset), (Vec2::new(2.0, 3.0), Vec2::new(0.5, 0.25)));
    assert!((d.transform.rotation - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    let n = brick.map(MapKind::Normal).unwrap();
    assert_eq!((n.wrap, n.filter, n.texture.color_space), (Wrap::ClampToBorder, Filter::Nearest, ColorSpace::Linear));
    let l = brick.map(MapKind::LightMap).unwrap();
    assert_eq!((l.uv_set, l.texture.color_space), (1, ColorSpace::Srgb), "light maps read uv set 1");
    assert_eq!(quad.mesh.uvs1, quad.mesh.uvs, "a one-set mesh lends set 0 to a light map");

    let sphere = &o[3];
    assert_eq!(sphere.material, quad.material, "one material shared by name");
    assert!((sphere.mesh.bounds().1.y - 0.5).abs() < 1e-6 && !sphere.mesh.tangents.is_empty());
    let cube = &o[4];
    assert_eq!(scene.materials[cube.material].name, "default (scene file)");
    assert!((cube.mesh.bounds().1.x - 0.75).abs() < 1e-6);
    cube.mesh.validate().unwrap();
}

/// The scene from `SCENE`'s folder with `toml` as its file.
fn scene_error(test: &str, toml: &str) -> String {
    let dir = temp_dir(test);
    write_all(&dir);
    err(load_scene(&write(&dir, "s.toml", toml), &opts()))
}

#[test]
fn unknown_key_error_names_key_file_and_line() {
    let msg = scene_error(
        "unknown_key",
        "ambient = [0, 0, 0]\n\n[[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\ncolr = [1, 0, 0]\n",
    );
    assert!(msg.contains("s.toml:6") && msg.contains("colr"), "{msg}");
    let msg = scene_error(
        "unknown_key_material",
        "[materials.a]\ndiffuse = [1, 1, 1]\n[materials.a.maps.difuse]\nfile = \"x.png\"\n",
    );
    assert!(msg.contains("s.toml:3") && msg.contains("difuse"), "{msg}");
    let msg = scene_error("unknown_key_top", "\nbackgroud = [0, 0, 0]\n");
    assert!(msg.contains("s.toml:2") && msg.contains("backgroud"), "{msg}");
}

#[test]
fn bad_value_type_errors_with_the_line() {
    let msg = scene_error("bad_type", "[camera]\neye = [0, 0, 5]\ntarget = \"origin\"\n");
    assert!(msg.contains("s.toml:3"), "{msg}");
    let msg = scene_error("bad_enum", "[[objects]]\nshape = \"torus\"\n");
    assert!(msg.contains("s.toml:2") && msg.contains("torus"), "{msg}");
    let msg = scene_error("bad_scale", "[[objects]]\nshape = \"cube\"\nscale = \"big\"\n");
    assert!(msg.contains("s.toml:3") && msg.contains("a number or an array of 3 numbers"), "{msg}");
}

#[test]
fn arrays_hold_exactly_their_numbers_and_every_number_is_finite() {
    let cam = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n";
    for (test, toml, line, needle) in [
        ("eye_4", "[camera]\neye = [0, 0, 3, 7]\ntarget = [0, 0, 0]\n".to_string(), "s.toml:2", "invalid length 4"),
        ("eye_2", "[camera]\neye = [0, 3]\ntarget = [0, 0, 0]\n".to_string(), "s.toml:2", "invalid length 2"),
        ("ambient_nan", format!("ambient = [nan, 0, 0]\n{cam}"), "s.toml:1", "NaN"),
        ("background_inf", format!("background = [0, inf, 0]\n{cam}"), "s.toml:1", "inf"),
        ("translate_6", "[[objects]]\nshape = \"cube\"\ntranslate = [0, 0, 0, 1, 2, 3]\n".into(), "s.toml:3", "length"),
        ("diffuse_4", "[materials.m]\ndiffuse = [0.8, 0.5, 0.3, 1]\n".into(), "s.toml:2", "invalid length 4"),
    ] {
        let msg = scene_error(test, &toml);
        assert!(msg.contains(line) && msg.contains(needle) && msg.contains("finite numbers"), "{test}: {msg}");
    }
}

#[test]
fn values_a_render_cannot_use_are_errors() {
    // Checked when the scene is validated (before anything reaches the GPU), so a scene
    // built in code is held to them too.
    let cam = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n";
    let light = "[[lights]]\ntype = \"directional\"\n";
    for (test, toml, needle) in [
        ("background_neg", format!("background = [-5, 0, 0]\n{cam}"), "background"),
        ("dir_overflow", format!("{cam}{light}direction = [3e38, 3e38, 0]\n"), "too long to normalise"),
        ("light_neg", format!("{cam}{light}direction = [0, -1, 0]\nintensity = -2\n"), "non-negative"),
        ("eye_overflow", "[camera]\neye = [1e308, 0, 0]\ntarget = [-1e308, 0, 0]\n".into(), "camera"),
    ] {
        let dir = temp_dir(test);
        let msg = match load_scene(&write(&dir, "s.toml", &toml), &opts()) {
            Ok(scene) => err(scene.validate()),
            Err(e) => e.to_string(),
        };
        assert!(msg.contains(needle), "{test}: {msg}");
    }
    let obj = "[[objects]]\nshape = \"sphere\"\nmaterial = \"m\"\n[materials.m]\n";
    for (test, toml, needle) in [
        ("env_strength", format!("{obj}environment = {{ reflect = -5 }}\n"), "strength -5"),
        (
            "uv_offset",
            format!("{obj}[materials.m.maps.diffuse]\nfile = \"ambient.png\"\noffset = [3e38, 0]\n"),
            "offset",
        ),
        ("sphere_huge", "[[objects]]\nshape = \"sphere\"\nsegments = 100000\nrings = 100000\n".into(), "segments"),
        ("sphere_r0", "[[objects]]\nshape = \"sphere\"\nradius = 0\n".into(), "`radius` is 0"),
        ("quad_neg", "[[objects]]\nshape = \"quad\"\nsize = [-1, 2]\n".into(), "`size` is -1"),
    ] {
        let msg = scene_error(test, &toml);
        assert!(msg.contains("s.toml:") && msg.contains(needle), "{test}: {msg}");
    }
}

#[test]
fn missing_mesh_file_error_names_it() {
    let msg = scene_error("missing_mesh", "\n[[objects]]\nmesh = \"meshes/absent.obj\"\n");
    assert!(msg.contains("s.toml:") && msg.contains("absent.obj") && msg.contains("objects[0]"), "{msg}");
}

#[test]
fn semantic_errors_name_the_line() {
    let msg = scene_error("unknown_material", "[[objects]]\nshape = \"sphere\"\nmaterial = \"nope\"\n");
    assert!(msg.contains("s.toml:1") && msg.contains("nope"), "{msg}");
    let msg =
        scene_error("light_key", "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nposition = [0, 1, 0]\n");
    assert!(msg.contains("position") && msg.contains("directional"), "{msg}");
    let msg = scene_error("light_needs", "[[lights]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\n");
    assert!(msg.contains("inner_deg"), "{msg}");
    let many = "[[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\n".repeat(lamina::scene::MAX_LIGHTS + 1);
    let msg = scene_error("too_many_lights", &many);
    assert!(msg.contains("at most"), "{msg}");
    let msg = scene_error("missing_map", "[materials.a.maps.diffuse]\nfile = \"none.png\"\n");
    assert!(msg.contains("none.png") && msg.contains("s.toml:"), "{msg}");
    let msg = scene_error("both", "[[objects]]\nshape = \"cube\"\nmesh = \"quad.obj\"\n");
    assert!(msg.contains("exactly one"), "{msg}");
    for bias in ["2.5", "nan"] {
        let msg = scene_error("lod_bias", &format!("\n[quality]\nlod_bias = {bias}\n"));
        assert!(msg.contains("s.toml:3") && msg.contains("lod_bias") && msg.contains("-2..=2"), "{msg}");
    }
    let msg = scene_error("pack_maps", "\n[quality]\npack_maps = \"yes\"\n");
    assert!(msg.contains("s.toml:3") && msg.contains("bool"), "{msg}");
    let msg = scene_error("srgb_storage", "\n[quality]\n\nsrgb_storage = \"srgb16\"\n");
    assert!(msg.contains("s.toml:4") && msg.contains("srgb16") && msg.contains("linear16"), "{msg}");
}

#[test]
fn normal_format_converts_the_loaded_map_and_bad_formats_name_the_line() {
    let dir = temp_dir("normal_format");
    write_all(&dir);
    let toml = "[[objects]]\nshape = \"quad\"\nmaterial = \"m\"\n\n[materials.m]\nnormal_format = \"oct24\"\n\n\
                [materials.m.maps.normal]\nfile = \"normal.png\"\n";
    let scene = load_scene(&write(&dir, "s.toml", toml), &opts()).unwrap();
    let m = &scene.materials[scene.objects[0].material];
    assert_eq!(m.normal_encoding, lamina::scene::NormalEncoding::Octahedral);
    let n = m.map(MapKind::Normal).unwrap();
    assert_eq!(n.texture.color_space, ColorSpace::Float, "12-bit values in a float texture");
    assert!(n.texture.name.contains("oct24"), "{}", n.texture.name);
    let msg = scene_error("bad_normal_format", "[materials.m]\ndiffuse = [1, 1, 1]\nnormal_format = \"oct12\"\n");
    assert!(msg.contains("s.toml:3") && msg.contains("oct12") && msg.contains("oct24"), "{msg}");
}

#[test]
fn scene_from_obj_frames_the_bounds() {
    let dir = temp_dir("from_obj");
    let text = "v 10 20 30\nv 14 20 30\nv 14 22 30\nv 10 22 31\nf 1 2 3\nf 1 3 4\n";
    let path = write(&dir, "far away.obj", text);
    let scene = scene_from_obj(&path, &opts()).unwrap();
    assert_eq!(scene.name, "far away.obj");
    assert_eq!(scene.ambient_light, Vec3::splat(0.1));
    assert!(matches!(scene.lights[..], [Light::Directional { .. }]));
    let c = scene.camera;
    assert!((c.fov_y - 45f32.to_radians()).abs() < 1e-6);
    assert!(c.target.as_vec3().abs_diff_eq(Vec3::new(12.0, 21.0, 30.5), 1e-5));
    assert!(c.eye.z > c.target.z && c.eye.y > c.target.y, "from the front, above");
    let clip = c.projection(1.0) * c.view();
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { 10.0 } else { 14.0 },
            if i & 2 == 0 { 20.0 } else { 22.0 },
            if i & 4 == 0 { 30.0 } else { 31.0 },
        );
        let p = clip.project_point3(corner);
        assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && p.z > 0.0 && p.z < 1.0, "corner {corner} at {p}");
    }
    let via_load = load(&path, &opts()).unwrap();
    assert_eq!(via_load.objects.len(), scene.objects.len());
}

#[test]
fn scene_without_camera_frames_its_objects() {
    let dir = temp_dir("no_camera");
    let scene = load_scene(&write(&dir, "s.toml", "[[objects]]\nshape = \"sphere\"\ntranslate = [5, 0, 0]\n"), &opts())
        .unwrap();
    assert!(scene.camera.target.as_vec3().abs_diff_eq(Vec3::new(5.0, 0.0, 0.0), 1e-5));
    assert!(scene.lights.is_empty());
}

#[test]
fn parallax_and_depth_maps_load_from_scene_and_mtl_files() {
    let dir = temp_dir("parallax_keys");
    png(&dir, "height.png", [128, 128, 128, 255]);
    png(&dir, "normal.png", [128, 128, 255, 255]);
    let scene = write(
        &dir,
        "s.toml",
        r#"
[materials.wall]
parallax = { mode = "relief", scale = 0.08, min_layers = 4, max_layers = 64, refine = 8, self_shadow = true, clip = true }
[materials.wall.maps.bump]
file = "height.png"
depth = true
[materials.wall.maps.normal]
file = "normal.png"
[materials.plain]
parallax = {}
[materials.plain.maps.bump]
file = "height.png"
[materials.raised]
displacement = { scale = 0.2, max_level = 16, edge_px = 4 }
[materials.raised.maps.bump]
file = "height.png"

[[objects]]
shape = "quad"
material = "wall"
[[objects]]
shape = "quad"
material = "plain"
"#,
    );
    let s = load_scene(&scene, &opts()).unwrap();
    let wall = material(&s.materials, "wall");
    let want = lamina::scene::Parallax {
        mode: lamina::scene::ParallaxMode::Relief,
        scale: 0.08,
        min_layers: 4,
        max_layers: 64,
        refine: 8,
        self_shadow: true,
        clip: true,
    };
    assert_eq!(wall.parallax, Some(want));
    assert!(wall.map(MapKind::Bump).unwrap().depth);
    let plain = material(&s.materials, "plain");
    assert_eq!(plain.parallax, Some(lamina::scene::Parallax::default()));
    assert!(!plain.map(MapKind::Bump).unwrap().depth);
    let raised = material(&s.materials, "raised");
    assert_eq!(raised.displacement, Some(lamina::scene::Displacement { scale: 0.2, max_level: 16, edge_px: 4.0 }));

    for (bad, says) in [
        ("parallax = { mode = \"deep\" }\n[materials.m.maps.bump]\nfile = \"height.png\"", "deep"),
        ("parallax = { scale = 2.0 }\n[materials.m.maps.bump]\nfile = \"height.png\"", "scale 2"),
        ("parallax = { min_layers = 40, max_layers = 8 }\n[materials.m.maps.bump]\nfile = \"height.png\"", "layers"),
        ("parallax = {}", "needs a height (bump) map"),
        ("displacement = { max_level = 65 }\n[materials.m.maps.bump]\nfile = \"height.png\"", "max_level 65"),
        ("displacement = { edge_px = 0.5 }\n[materials.m.maps.bump]\nfile = \"height.png\"", "edge_px 0.5"),
        ("displacement = {}", "displacement needs a height (bump) map"),
        ("[materials.m.maps.normal]\nfile = \"normal.png\"\ndepth = true", "`depth` applies to the bump"),
    ] {
        let path = write(
            &dir,
            "bad.toml",
            &format!("[materials.m]\n{bad}\n[[objects]]\nshape = \"quad\"\nmaterial = \"m\"\n"),
        );
        let e = err(load_scene(&path, &opts()));
        assert!(e.contains("bad.toml") && e.contains(says), "{says}: {e}");
    }

    // MTL: `bump -depth on` marks a depth map; `-depth` elsewhere is an error naming the line.
    write(&dir, "d.mtl", "newmtl d\nbump -depth on height.png\n");
    let obj = write(
        &dir,
        "d.obj",
        "mtllib d.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl d\nf 1/1 2/2 3/3\n",
    );
    let s = load_obj(&obj, &opts()).unwrap();
    assert!(material(&s.materials, "d").map(MapKind::Bump).unwrap().depth);
    write(&dir, "d.mtl", "newmtl d\nmap_Kd -depth on height.png\n");
    let e = err(load_obj(&obj, &opts()));
    assert!(e.contains("d.mtl:2") && e.contains("-depth"), "{e}");
}

#[test]
fn scene_file_positions_are_f64() {
    // 10⁶ + 0.3 is not an f32; the scene keeps it exactly (the GPU sees it relative to the eye).
    let dir = temp_dir("f64_positions");
    let path = write(
        &dir,
        "far.toml",
        "[camera]\neye = [1000000.3, 2.0, 1000005.3]\ntarget = [1000000.3, 0.0, 1000000.3]\n\
         [[lights]]\ntype = \"point\"\nposition = [1000001.7, 3.0, 1000000.3]\n\
         [[objects]]\nshape = \"sphere\"\ntranslate = [1000000.3, 0.0, 1000000.3]\n",
    );
    let s = load_scene(&path, &opts()).unwrap();
    assert_eq!(s.camera.eye, glam::DVec3::new(1000000.3, 2.0, 1000005.3));
    assert_eq!(s.objects[0].transform.w_axis.truncate(), glam::DVec3::new(1000000.3, 0.0, 1000000.3));
    let Light::Point { position, .. } = s.lights[0] else { panic!("not a point light") };
    assert_eq!(position, glam::DVec3::new(1000001.7, 3.0, 1000000.3));
}

#[test]
fn specular_aa_prepares_the_normal_map_and_bad_values_name_the_line() {
    let dir = temp_dir("specular_aa");
    write_all(&dir);
    let toml = "[[objects]]\nshape = \"quad\"\nmaterial = \"m\"\n\n[materials.m]\nspecular = [1, 1, 1]\n\
                specular_aa = \"toksvig\"\nnormal_format = \"rg8\"\n\n[materials.m.maps.normal]\nfile = \"normal.png\"\n";
    let scene = load_scene(&write(&dir, "s.toml", toml), &opts()).unwrap();
    let m = &scene.materials[scene.objects[0].material];
    assert_eq!(m.specular_aa, lamina::scene::SpecularAa::Toksvig);
    // Prepared in the encoding the map ends up in, whatever the keys' order.
    let n = m.map(MapKind::Normal).unwrap();
    assert_eq!(n.texture.mips, lamina::scene::MipRule::NormalSpread(lamina::scene::NormalEncoding::Xy));
    assert!(n.texture.rgba8.chunks_exact(4).all(|t| t[3] == 255), "level 0 has no spread");
    let msg = scene_error("bad_specular_aa", "[materials.m]\ndiffuse = [1, 1, 1]\nspecular_aa = \"lean\"\n");
    assert!(msg.contains("s.toml:3") && msg.contains("lean") && msg.contains("toksvig"), "{msg}");
}

#[test]
fn materials_sharing_a_normal_map_file_share_one_prepared_texture() {
    // Specular anti-aliasing (on by default) needs the map prepared; the loader does it once
    // per file, so the two materials upload one texture, not a copy each.
    let dir = temp_dir("shared_normal");
    write_all(&dir);
    let toml = "[[objects]]\nshape = \"quad\"\nmaterial = \"a\"\n\n[[objects]]\nshape = \"cube\"\nmaterial = \"b\"\n\n\
                [materials.a]\nspecular = [1, 1, 1]\n[materials.a.maps.normal]\nfile = \"normal.png\"\n\n\
                [materials.b]\nspecular = [1, 1, 1]\n[materials.b.maps.normal]\nfile = \"normal.png\"\n";
    let scene = load_scene(&write(&dir, "s.toml", toml), &opts()).unwrap();
    let maps: Vec<_> = scene.materials.iter().filter_map(|m| m.map(MapKind::Normal)).collect();
    assert_eq!(maps.len(), 2);
    assert!(std::sync::Arc::ptr_eq(&maps[0].texture, &maps[1].texture), "one texture per file");
    let rule = lamina::scene::MipRule::NormalSpread(lamina::scene::NormalEncoding::Xyz);
    assert_eq!(maps[0].texture.mips, rule);
}
