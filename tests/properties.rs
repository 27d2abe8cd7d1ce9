//! Property tests of the CPU side: tangent frames, bounds, projector continuity, and loaders
//! that never panic, whatever the input.

use std::path::PathBuf;

use glam::{Vec2, Vec3};
use lamina::scene::obj::{ObjOptions, load_obj};
use lamina::scene::projector::Projector;
use lamina::scene::{ColorSpace, Mesh, file, image_io};
use proptest::prelude::*;

fn temp_dir(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("properties").join(test);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn vec3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn vec2(r: f32) -> impl Strategy<Value = Vec2> {
    (-r..r, -r..r).prop_map(|(x, y)| Vec2::new(x, y))
}

/// One triangle with its face normal at every corner.
fn triangle(p: [Vec3; 3], uv: [Vec2; 3]) -> Mesh {
    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    Mesh {
        name: "triangle".into(),
        positions: p.to_vec(),
        normals: vec![n; 3],
        uvs: uv.to_vec(),
        indices: vec![0, 1, 2],
        ..Default::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Where the uvs define a frame, T is unit and orthogonal to N within 1e-5, points along
    /// increasing u, and w · cross(N, T) points toward decreasing v (image-up): the handedness
    /// follows the uv winding. Where they do not (a zero-area uv triangle), the documented
    /// fallback is still a unit tangent orthogonal to N with w = ±1.
    #[test]
    fn tangent_frames_are_orthonormal_and_follow_the_uv_winding(
        p in [vec3(10.0), vec3(10.0), vec3(10.0)],
        uv in [vec2(4.0), vec2(4.0), vec2(4.0)],
        collapse in any::<bool>(),
    ) {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        prop_assume!(e1.cross(e2).length() > 1e-2 * e1.length() * e2.length());
        // Half the cases get a degenerate (collinear) uv triangle: the fallback.
        let uv = if collapse { [uv[0], uv[1], uv[0] * 0.5 + uv[1] * 0.5] } else { uv };
        let mesh = triangle(p, uv).with_tangents().unwrap();
        let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        for (i, t) in mesh.tangents.iter().enumerate() {
            let (tt, n) = (t.truncate(), mesh.normals[i]);
            prop_assert!(t.is_finite(), "tangent {t}");
            prop_assert!((tt.length() - 1.0).abs() <= 1e-5, "|T| = {}", tt.length());
            prop_assert!(tt.dot(n).abs() <= 1e-5, "T·N = {}", tt.dot(n));
            prop_assert!(t.w == 1.0 || t.w == -1.0, "w = {}", t.w);
            if !collapse && det.abs() > 1e-2 * d1.length() * d2.length() {
                // dP/du and dP/dv of the triangle's affine map.
                let dpdu = (e1 * d2.y - e2 * d1.y) / det;
                let dpdv = (e2 * d1.x - e1 * d2.x) / det;
                prop_assert!(tt.dot(dpdu) > 0.0, "T does not point along +u");
                let b = t.w * n.cross(tt);
                prop_assert!(b.dot(-dpdv) > 0.0, "B does not point toward decreasing v (w = {})", t.w);
            }
        }
    }

    /// Bounds contain every vertex.
    #[test]
    fn bounds_contain_every_vertex(points in prop::collection::vec(vec3(1e4), 1..64)) {
        let mesh = Mesh { name: "cloud".into(), positions: points.clone(), ..Default::default() };
        let (lo, hi) = mesh.bounds();
        for p in points {
            prop_assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "{p} outside {lo}..{hi}");
        }
    }

    /// Projectors are continuous except at their declared seams: a step of at most 1e-3 moves
    /// the uv by at most a bounded multiple of it, unless the step crosses the seam of the
    /// angle (u jumps by nearly 1 between u ≈ 0 and u ≈ 1) or, for the box, a face boundary.
    #[test]
    fn projectors_are_continuous_away_from_their_seams(
        p in vec3(2.0),
        step in vec3(1e-3),
        kind in 0u32..4,
    ) {
        let projector = match kind {
            0 => Projector::Planar { origin: Vec3::new(-1.0, 1.0, 0.0), u_axis: Vec3::X * 2.0, v_axis: Vec3::NEG_Y * 2.0 },
            1 => Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y },
            2 => Projector::Cylindrical { a_b: Vec3::NEG_Y, a_t: Vec3::Y },
            _ => Projector::Box { center: Vec3::ZERO, size: 2.0 },
        };
        let q = p + step;
        // Distance from the projector's axis (spherical, cylindrical) and from the poles.
        let radial = Vec2::new(p.x, p.z).length().min(Vec2::new(q.x, q.z).length());
        prop_assume!(kind == 0 || kind == 3 || radial > 0.1);
        let (a, b) = (projector.uv_of(p), projector.uv_of(q));
        prop_assert!(a.is_finite() && b.is_finite());
        let du = (a.x - b.x).abs();
        if (kind == 1 || kind == 2) && du > 0.5 {
            // The angle's seam: one side at u ≈ 0, the other at u ≈ 1.
            prop_assert!(a.x.min(b.x) < 0.01 && a.x.max(b.x) > 0.99, "a jump of {du} away from the seam: {a} {b}");
            return Ok(());
        }
        if kind == 3 {
            // The box: continuous within a face (the face of the dominant axis).
            let face = |v: Vec3| { let a = v.abs(); if a.x >= a.y && a.x >= a.z { (0, v.x > 0.0) } else if a.y >= a.z { (1, v.y > 0.0) } else { (2, v.z > 0.0) } };
            prop_assume!(face(p) == face(q));
        }
        // Lipschitz bounds: planar 1/|axis| = 0.5; spherical 1/(2π r) in u and 1/(π r) in v;
        // cylindrical 1/(2π r) in u and 1/|a_t − a_b| = 0.5 in v; box 1/size = 0.5.
        let bound = match kind { 0 | 3 => 0.5, _ => (1.0 / radial).max(0.5) } * step.length() * 1.01 + 1e-6;
        prop_assert!((a - b).length() <= bound, "uv moved {} for a step of {}", (a - b).length(), step.length());
    }

    /// An OBJ of arbitrary bytes loads or is an error; it never panics.
    #[test]
    fn obj_loader_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..512), text in "[vfnt/0-9 .\\-#a-z\\n]{0,400}") {
        let dir = temp_dir("obj");
        for (name, data) in [("raw.obj", bytes.clone()), ("text.obj", text.into_bytes())] {
            let path = dir.join(name);
            std::fs::write(&path, &data).unwrap();
            let _ = load_obj(&path, &ObjOptions::default());
        }
    }

    /// An MTL of arbitrary lines (named by a valid OBJ) loads or is an error.
    #[test]
    fn mtl_loader_never_panics(text in "(newmtl|Kd|Ks|Ns|d|Tr|illum|map_Kd|bump|norm|-bm|-s|-o|-depth|on|[0-9.\\- ]|\\n|x\\.png){0,80}") {
        let dir = temp_dir("mtl");
        std::fs::write(dir.join("m.mtl"), text).unwrap();
        let obj = dir.join("m.obj");
        std::fs::write(&obj, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n").unwrap();
        let _ = load_obj(&obj, &ObjOptions::default());
    }

    /// A scene file of arbitrary text, or a valid one with bytes flipped, loads or is an error.
    #[test]
    fn scene_loader_never_panics(flips in prop::collection::vec((0usize..400, any::<u8>()), 0..6), junk in ".{0,200}") {
        let dir = temp_dir("scene");
        let valid = "[camera]\neye = [0, 1, 5]\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\n\
                     inner_deg = 20\nouter_deg = 30\nshadow = { size = 512, filter = \"pcf5\" }\n[materials.m]\n\
                     parallax = { mode = \"relief\" }\n[materials.m.maps.bump]\nfile = \"missing.png\"\n[[objects]]\n\
                     shape = \"sphere\"\nmaterial = \"m\"\nscale = [1, 2, 1]\n";
        let mut bytes = valid.as_bytes().to_vec();
        for (at, b) in flips {
            let i = at % bytes.len();
            bytes[i] = b;
        }
        for (name, data) in [("flipped.toml", bytes), ("junk.toml", junk.into_bytes())] {
            let path = dir.join(name);
            std::fs::write(&path, &data).unwrap();
            let _ = file::load_scene(&path, &ObjOptions::default());
        }
    }

    /// An image of arbitrary bytes, or a valid PNG truncated or corrupted, loads or is an
    /// error naming the file.
    #[test]
    fn image_loader_never_panics(cut in 0usize..200, flip in (0usize..200, any::<u8>()), bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        let dir = temp_dir("image");
        let mut png = Vec::new();
        image::RgbaImage::from_pixel(5, 3, image::Rgba([10, 20, 30, 255]))
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        let mut broken = png.clone();
        let i = flip.0 % broken.len();
        broken[i] = flip.1;
        for (name, data) in [("cut.png", png[..cut.min(png.len())].to_vec()), ("flip.png", broken), ("raw.png", bytes)] {
            let path = dir.join(name);
            std::fs::write(&path, &data).unwrap();
            if let Err(e) = image_io::load_texture(&path, ColorSpace::Srgb) {
                prop_assert!(e.to_string().contains(name), "{e}");
            }
        }
    }
}
