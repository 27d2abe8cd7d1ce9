//! An OBJ/MTL asset using every common map statement renders with each of them applied:
//! removing any one statement from the MTL changes the image. And a missing texture makes
//! the CLI exit 1 with an `error:` line naming the MTL file.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use lamina::scene::file::scene_from_obj;
use lamina::scene::obj::ObjOptions;

fn dir(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("obj_render").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a 32×32 PNG whose texel at (x, y) is `f(x, y)`.
fn png(dir: &Path, name: &str, f: impl Fn(u32, u32) -> [u8; 4]) {
    image::RgbaImage::from_fn(32, 32, |x, y| image::Rgba(f(x, y))).save(dir.join(name)).unwrap();
}

/// Two quads side by side, each with its own material.
const OBJ: &str = "mtllib model.mtl
v -2.1 -1 0
v -0.1 -1 0
v -0.1 1 0
v -2.1 1 0
v 0.1 -1 0
v 2.1 -1 0
v 2.1 1 0
v 0.1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
usemtl left
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
usemtl right
f 5/1/1 6/2/1 7/3/1
f 5/1/1 7/3/1 8/4/1
";

const STATEMENTS: [&str; 8] = [
    "map_Kd diffuse.png",
    "map_Ks specular.png",
    "map_Ns gloss.png",
    "map_Ke emission.png",
    "norm normal.png",
    "map_Kd diffuse2.png",
    "map_d alpha.png",
    "map_bump -bm 4 height.png",
];

fn mtl(skip: Option<usize>) -> String {
    let line = |i: usize| if skip == Some(i) { String::new() } else { format!("{}\n", STATEMENTS[i]) };
    format!(
        "newmtl left\nKd 1 1 1\nKs 1 1 1\nNs 8\nKe 1 1 1\nillum 2\n{}{}{}{}{}\nnewmtl right\nKd 1 1 1\nKs 0.3 0.3 0.3\nNs 16\nillum 2\n{}{}{}\n",
        line(0),
        line(1),
        line(2),
        line(3),
        line(4),
        line(5),
        line(6),
        line(7)
    )
}

fn write_assets(d: &Path) {
    std::fs::write(d.join("model.obj"), OBJ).unwrap();
    png(d, "diffuse.png", |x, y| if (x / 8 + y / 8) % 2 == 0 { [200, 60, 40, 255] } else { [60, 160, 200, 255] });
    png(d, "diffuse2.png", |x, _| [(x * 8) as u8, 200, 90, 255]);
    png(d, "specular.png", |x, _| if x < 16 { [255, 255, 255, 255] } else { [0, 0, 0, 255] });
    png(d, "gloss.png", |_, y| [(y * 8) as u8, 0, 0, 255]);
    png(d, "emission.png", |x, y| {
        if (10..22).contains(&x) && (10..22).contains(&y) { [255, 200, 0, 255] } else { [0, 0, 0, 255] }
    });
    png(d, "normal.png", |x, _| if (x / 4) % 2 == 0 { [200, 128, 220, 255] } else { [56, 128, 220, 255] });
    png(d, "alpha.png", |x, y| {
        let (dx, dy) = (x as i32 - 16, y as i32 - 16);
        if dx * dx + dy * dy < 100 { [0, 0, 0, 255] } else { [255, 255, 255, 255] }
    });
    png(d, "height.png", |x, y| [(((x / 4 + y / 4) % 2) * 255) as u8, 0, 0, 255]);
}

#[test]
fn every_map_statement_of_an_obj_mtl_changes_the_render() {
    let Some(mut r) = common::renderer("obj_maps") else { return };
    let d = dir("maps");
    write_assets(&d);
    let render = |r: &mut lamina::Renderer, skip: Option<usize>| {
        std::fs::write(d.join("model.mtl"), mtl(skip)).unwrap();
        let scene = scene_from_obj(&d.join("model.obj"), &ObjOptions::default()).unwrap();
        common::render_checked(r, &scene, 200, 100)
    };
    let full = render(&mut r, None);
    for (i, statement) in STATEMENTS.iter().enumerate() {
        let without = render(&mut r, Some(i));
        let c = lamina::metrics::compare(&full.rgba8, &without.rgba8, 200, 100).unwrap();
        assert!(c.pixels_differing > 20, "removing `{statement}` changed {} pixels: not applied", c.pixels_differing);
    }
}

#[test]
fn a_missing_texture_exits_1_naming_the_mtl_file_and_line() {
    let d = dir("missing");
    write_assets(&d);
    std::fs::write(d.join("model.mtl"), mtl(None).replace("specular.png", "gone.png")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args(["render", "--width", "64", "--height", "48", "--scene"])
        .arg(d.join("model.obj"))
        .arg("--out")
        .arg(d.join("x.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("error: ") && stderr.contains("model.mtl:") && stderr.contains("gone.png"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    // With the checker substitution the same asset renders.
    let out = Command::new(env!("CARGO_BIN_EXE_lamina"))
        .args(["render", "--width", "64", "--height", "48", "--missing-textures", "checker", "--scene"])
        .arg(d.join("model.obj"))
        .arg("--out")
        .arg(d.join("x.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("no Vulkan") && std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1") {
        return;
    }
    assert!(out.status.success(), "{stderr}");
}
