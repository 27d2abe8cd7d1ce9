//! Baking as a user runs it: `lamina bake` on OBJ files, the result rendered by lamina, the
//! demo's comparison at a small size, 16-bit maps, and bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use lamina::bake::demo::{DemoOptions, run};
use lamina::bake::dense::{DenseShape, dense_mesh};
use lamina::bake::{BakeJob, BakeOptions, Bits, bake_to_dir};
use lamina::scene::Mesh;

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bake").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn lamina() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lamina"));
    c.env("LAMINA_VALIDATION", "1");
    c
}

fn write_obj(path: &Path, m: &Mesh) {
    let mut s = String::new();
    for p in &m.positions {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for n in &m.normals {
        s += &format!("vn {} {} {}\n", n.x, n.y, n.z);
    }
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        s += &format!("f {a}//{a} {b}//{b} {c}//{c}\n");
    }
    std::fs::write(path, s).unwrap();
}

fn small_options() -> BakeOptions {
    BakeOptions { resolution: 256, ao_rays: 4, progress: false, ..BakeOptions::default() }
}

#[test]
fn the_cli_bakes_an_obj_and_lamina_renders_the_result() {
    let dir = tmp("cli");
    let dense = dir.join("dense.obj");
    write_obj(&dense, &dense_mesh("dense", DenseShape::Rock { amplitude: 0.1 }, 24));
    let out = dir.join("out");
    let run = lamina()
        .args(["bake", "--triangles", "200", "--resolution", "128", "--ao-rays", "4", "--high"])
        .arg(&dense)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{}{}", text, String::from_utf8_lossy(&run.stderr));
    assert!(text.contains("6912 triangles") && text.contains("box projection"), "{text}");
    for f in [
        "light.obj",
        "light.mtl",
        "light_normal.png",
        "light_object_normal.png",
        "light_height.png",
        "light_ao.png",
        "bake.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let mtl = std::fs::read_to_string(out.join("light.mtl")).unwrap();
    assert!(mtl.contains("norm light_normal.png"), "{mtl}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bake.json")).unwrap()).unwrap();
    assert_eq!(report["bake"]["misses"], 0);
    assert!(report["tangent_map_error_deg"]["mean_deg"].as_f64().unwrap() < 0.5, "{report}");
    assert!(report["round_trip"]["max_steps"].as_u64().unwrap() <= 1, "{report}");
    // The README's second step: render it.
    let png = dir.join("render.png");
    let render = lamina()
        .args(["render", "--width", "160", "--height", "120", "--strict", "--scene"])
        .arg(out.join("light.obj"))
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&render.stderr);
    if !render.status.success()
        && stderr.contains("no Vulkan")
        && std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1")
    {
        eprintln!("SKIPPED rendering the bake: {stderr}");
        return;
    }
    assert!(render.status.success() && !stderr.contains("VALIDATION"), "{stderr}");
    assert!(png.exists());
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tmp("bad");
    let broken = dir.join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n").unwrap();
    for (args, expect) in [
        (vec!["bake".to_string(), "--high".into(), dir.join("missing.obj").display().to_string()], "missing.obj"),
        (vec!["bake".into(), "--high".into(), broken.display().to_string()], "broken.obj"),
        (vec!["bake".into()], "--high"),
        (vec!["bake".into(), "--demo".into(), "--bits".into(), "12".into()], "12"),
    ] {
        let run = lamina().args(&args).arg("--out").arg(dir.join("out")).output().unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(expect) && !stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    // A light mesh whose uvs tile cannot hold a baked map.
    let dense = dense_mesh("d", DenseShape::NoisySphere { amplitude: 0.0 }, 4);
    let mut low = lamina::scene::shapes::uv_sphere("tiled", 1.0, 12, 6);
    for uv in &mut low.uvs {
        *uv *= 2.0;
    }
    let job = BakeJob {
        high: &dense,
        low: Some(&low),
        triangles: 0,
        force_atlas: false,
        options: small_options(),
        bits: Bits::Eight,
        out: dir.join("tiled"),
    };
    let e = bake_to_dir(&job).unwrap_err().to_string();
    assert!(e.contains("outside [0, 1]") && e.contains("--atlas"), "{e}");
    // With a new atlas it bakes.
    assert!(bake_to_dir(&BakeJob { force_atlas: true, ..job.clone() }).is_ok());
    let error = |job: BakeJob| match bake_to_dir(&job) {
        Ok(out) => panic!("baked {} texels", out.report.texels),
        Err(e) => e.to_string(),
    };
    // A light mesh flattened to a line has no surface to bake onto (its atlas covered no
    // texel, and the bake wrote empty maps and succeeded).
    let mut line = lamina::scene::shapes::uv_sphere("flat to a line", 1.0, 12, 6);
    line.positions.iter_mut().for_each(|p| *p = glam::Vec3::new(p.x, 0.0, 0.0));
    let e = error(BakeJob { low: Some(&line), out: dir.join("line"), ..job.clone() });
    assert!(e.contains("flat to a line") && e.contains("no triangle of the light mesh has an area"), "{e}");
    // A cage far beyond both meshes: its rays could not resolve them.
    let options = BakeOptions { cage: Some(1e30), ..small_options() };
    let e = error(BakeJob { force_atlas: true, options, out: dir.join("cage"), ..job });
    assert!(e.contains("cage distance 1e30") && e.contains("extent"), "{e}");
}

#[test]
fn sixteen_bit_maps_load_as_sixteen_bit_and_decode_closer() {
    let dense = dense_mesh("d", DenseShape::NoisySphere { amplitude: 0.05 }, 40);
    let mut errors = Vec::new();
    for bits in [Bits::Eight, Bits::Sixteen] {
        let out = tmp(if bits == Bits::Eight { "bits8" } else { "bits16" });
        let job = BakeJob {
            high: &dense,
            low: None,
            triangles: 300,
            force_atlas: false,
            options: small_options(),
            bits,
            out: out.clone(),
        };
        let b = bake_to_dir(&job).unwrap();
        assert!(b.round_trip.max_steps <= 1, "{:?}", b.round_trip);
        let tex =
            lamina::scene::image_io::load_texture(&out.join("light_normal.png"), lamina::scene::ColorSpace::Linear)
                .unwrap();
        let expected =
            if bits == Bits::Sixteen { lamina::scene::ColorSpace::Float } else { lamina::scene::ColorSpace::Linear };
        assert_eq!(tex.color_space, expected);
        errors.push(b.map_error.mean_deg);
    }
    // 8 bits: about a quarter of a degree; 16 bits: quantisation vanishes.
    assert!(errors[0] < 0.4 && errors[1] < 0.01 && errors[1] < errors[0] / 20.0, "{errors:?}");
}

#[test]
fn the_baked_map_brings_the_light_mesh_to_the_dense_render() {
    let Some(mut r) = common::renderer("bake_demo") else { return };
    let opts = DemoOptions {
        shape: DenseShape::NoisySphere { amplitude: 0.04 },
        grid: 64,
        triangles: 400,
        bake: small_options(),
        bits: Bits::Eight,
        image: 160,
        out: tmp("demo"),
    };
    let report = run(&opts, &mut r).unwrap();
    assert_eq!(report.bake.high_triangles, 12 * 64 * 64);
    assert!(report.bake.low_triangles <= 400);
    for l in &report.lights {
        assert!(l.baked_inside < 0.6 * l.flat_inside, "the map must bring it closer: {l:?}");
        assert!(l.baked_inside < 0.08, "{l:?}");
    }
    let (w, h, _) = lamina::metrics::load_png(&report.picture).unwrap();
    assert_eq!((w, h), (3 * 160 + 2 * 6, 160));
    common::assert_clean(&r);
}
