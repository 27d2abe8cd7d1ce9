//! The baker against closed forms: a mesh baked against itself is flat, a sphere baked
//! against a finer sphere gives the sphere's analytic normals, the renderer's decode inverts
//! the bake, and a map of the wrong handedness is caught.

use glam::{DVec3, Vec2, Vec3};

use super::dense::{DenseShape, dense_mesh};
use super::*;

fn options(resolution: u32) -> BakeOptions {
    BakeOptions { resolution, ao_rays: 0, progress: false, ..BakeOptions::default() }
}

fn atlas_of(mesh: &Mesh, resolution: u32) -> Mesh {
    atlas::box_atlas(mesh, resolution, 2).unwrap().mesh.with_tangents().unwrap()
}

/// 8-bit quantisation, as the PNG stores it, and the renderer's `2·texel − 1`.
fn through_8_bits(v: Vec3) -> DVec3 {
    v.as_dvec3().to_array().map(|c| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() / 255.0 * 2.0 - 1.0).into()
}

/// The fragment shader's decode, written out here on its own (main.frag, `shading_normal`):
/// N and T interpolated, not normalised; B = w·cross(N, T); normalize(x·T + y·B + z·N).
fn shader_decode(mesh: &Mesh, s: &TexelSample, ts: DVec3) -> DVec3 {
    let (mut n, mut t, mut w) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    for k in 0..3 {
        let v = mesh.indices[3 * s.triangle as usize + k] as usize;
        n += mesh.normals[v].as_dvec3() * s.barycentric[k];
        t += mesh.tangents[v].truncate().as_dvec3() * s.barycentric[k];
        w += mesh.tangents[v].w as f64 * s.barycentric[k];
    }
    let b = w * n.cross(t);
    (ts.x * t + ts.y * b + ts.z * n).normalize()
}

#[test]
fn a_mesh_baked_against_itself_is_flat() {
    let bumpy = dense_mesh("low", DenseShape::NoisySphere { amplitude: 0.08 }, 5);
    let low = atlas_of(&bumpy, 128);
    let (maps, report) = bake_maps(&low, &low, &options(128)).unwrap();
    assert_eq!(report.misses, 0);
    assert_eq!(report.overlapping_texels, 0);
    assert!(report.texels > 128 * 128 / 4, "{} texels", report.texels);
    for s in &maps.samples {
        let t = through_8_bits(maps.tangent_normal[s.texel as usize]);
        let flat = DVec3::new(0.5, 0.5, 1.0) * 2.0 - 1.0;
        let stored = (t + 1.0) * 0.5;
        assert!(((stored - (flat + 1.0) * 0.5).abs().max_element()) <= 1.0 / 255.0 + 1e-12, "texel {} is {t}", s.texel);
    }
}

#[test]
fn a_sphere_baked_against_a_finer_sphere_gives_its_analytic_normals() {
    let coarse = dense_mesh("coarse", DenseShape::NoisySphere { amplitude: 0.0 }, 4);
    let low = atlas_of(&coarse, 256);
    let fine = dense_mesh("fine", DenseShape::NoisySphere { amplitude: 0.0 }, 64);
    let (maps, report) = bake_maps(&fine, &low, &options(256)).unwrap();
    assert_eq!(report.misses, 0, "the automatic cage reaches the sphere everywhere");
    let mut worst = 0.0f64;
    for s in &maps.samples {
        let q = s.hit.unwrap();
        assert!((q.length() - 1.0).abs() < 2e-4, "the hit {q} lies on the unit sphere");
        let decoded = shader_decode(&low, s, through_8_bits(maps.tangent_normal[s.texel as usize]));
        worst = worst.max(angle_deg(decoded, q.normalize()));
    }
    assert!(worst < 1.0, "worst {worst}° from the analytic normal");
    // Without the map the coarse mesh is far off: the test has something to detect.
    let flat_worst = maps
        .samples
        .iter()
        .map(|s| angle_deg(shader_decode(&low, s, DVec3::Z), s.hit.unwrap().normalize()))
        .fold(0.0, f64::max);
    assert!(flat_worst > 5.0, "the coarse mesh's own normals are {flat_worst}° off at most");
}

#[test]
fn decoding_inverts_encoding_for_any_frame() {
    // Non-orthogonal, unnormalised frames of both handedness, as interpolation makes them.
    let mut seed = 1u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for i in 0..2000 {
        let n = DVec3::new(next(), next(), 1.0 + next().abs()) * (0.8 + 0.2 * next().abs());
        let t = DVec3::new(1.0, next() * 0.3, next() * 0.3) * (0.9 + 0.1 * next());
        let w = if i % 2 == 0 { 1.0 } else { -1.0 };
        let frame = DMat3::from_cols(t, w * n.cross(t), n);
        let target = DVec3::new(next(), next(), 0.3 + next().abs()).normalize();
        let back = decode_tangent_space(frame, encode_tangent_space(frame, target));
        assert!(angle_deg(back, target) < 1e-9, "frame {frame}, {target} came back as {back}");
    }
    assert_eq!(encode_tangent_space(DMat3::ZERO, DVec3::X), DVec3::Z, "a degenerate frame is flat");
}

fn noisy_bake(mirror: bool) -> (Mesh, BakedMaps) {
    let dense = dense_mesh("dense", DenseShape::NoisySphere { amplitude: 0.05 }, 48);
    let low = simplify::simplify(&dense, 300).unwrap().mesh;
    let mut low = atlas::box_atlas(&low, 256, 2).unwrap().mesh;
    if mirror {
        for uv in &mut low.uvs {
            uv.x = 1.0 - uv.x;
        }
    }
    let low = low.with_tangents().unwrap();
    let (maps, report) = bake_maps(&dense, &low, &options(256)).unwrap();
    assert_eq!(report.misses, 0);
    (low, maps)
}

#[test]
fn the_renderers_decode_gives_back_the_dense_normals_and_a_wrong_handedness_is_caught() {
    for mirror in [false, true] {
        let (low, maps) = noisy_bake(mirror);
        assert!(
            low.tangents.iter().all(|t| t.w == if mirror { -1.0 } else { 1.0 }),
            "mirrored uvs give w = -1 everywhere, the atlas w = +1"
        );
        let stored: Vec<Vec3> = maps.tangent_normal.iter().map(|&v| through_8_bits(v).as_vec3()).collect();
        let right = tangent_map_error(&low, &maps, &stored).unwrap();
        assert!(right.mean_deg < 0.3 && right.p99_deg < 0.6, "mirror {mirror}: {right:?}");
        // The same map decoded in a normalised, orthogonalised frame (not MikkTSpace's): on
        // this curved 192-triangle sphere the worst texels, where the interpolated N and T
        // shrink unequally, are off by half as much again as the 8-bit quantisation
        // (measured: max 0.33° against 0.51°, mean 0.172° against 0.177°).
        let normalized = tangent_map_error_with(&low, &maps, &stored, DecodeFrame::Normalized).unwrap();
        assert!(
            normalized.max_deg > 1.3 * right.max_deg && normalized.mean_deg > right.mean_deg,
            "mirror {mirror}: MikkTSpace {right:?}, normalised frame {normalized:?}"
        );
        // The usual handedness mistakes: green flipped, and the sign w ignored.
        let green_flipped: Vec<Vec3> = stored.iter().map(|v| Vec3::new(v.x, -v.y, v.z)).collect();
        let flipped = tangent_map_error(&low, &maps, &green_flipped).unwrap();
        assert!(flipped.mean_deg > 3.0, "mirror {mirror}: green flipped gives only {flipped:?}");
        let mut unsigned = low.clone();
        for t in &mut unsigned.tangents {
            t.w = 1.0;
        }
        let ignored = tangent_map_error(&unsigned, &maps, &stored).unwrap();
        if mirror {
            assert!(ignored.mean_deg > 3.0, "w ignored gives only {ignored:?}");
        }
    }
}

#[test]
fn ambient_occlusion_is_one_in_the_open_and_low_under_a_roof() {
    let ground = crate::scene::shapes::quad("ground", 2.0, 2.0, Vec2::ONE);
    let mut roofed = ground.clone();
    // A second quad 0.05 above, facing down, over the left half.
    let base = roofed.positions.len() as u32;
    for p in
        [Vec3::new(-1.0, -1.0, 0.05), Vec3::new(0.0, -1.0, 0.05), Vec3::new(0.0, 1.0, 0.05), Vec3::new(-1.0, 1.0, 0.05)]
    {
        roofed.positions.push(p);
        roofed.normals.push(Vec3::NEG_Z);
        roofed.uvs.push(Vec2::ZERO);
    }
    roofed.indices.extend([0, 2, 1, 0, 3, 2].map(|i| base + i));
    let low = ground.clone().with_tangents().unwrap();
    let opts = BakeOptions { ao_rays: 16, cage: Some(0.01), ao_distance: Some(0.5), ..options(32) };
    let (open, _) = bake_maps(&ground, &low, &opts).unwrap();
    assert!(open.samples.iter().all(|s| open.ao[s.texel as usize] == 1.0));
    let (covered, _) = bake_maps(&roofed, &low, &opts).unwrap();
    let under: Vec<f32> = covered
        .samples
        .iter()
        .filter(|s| (-0.7..-0.3).contains(&s.surface.x) && s.surface.y.abs() < 0.6)
        .map(|s| covered.ao[s.texel as usize])
        .collect();
    assert!(!under.is_empty() && under.iter().all(|&a| a < 0.2), "{under:?}");
}

#[test]
fn every_texel_is_filled_and_overlapping_uvs_are_counted() {
    let quad = crate::scene::shapes::quad("q", 1.0, 1.0, Vec2::ONE).with_tangents().unwrap();
    let mut twice = quad.clone();
    let extra: Vec<u32> = quad.indices.clone();
    twice.indices.extend(extra);
    let (maps, report) = bake_maps(&quad, &twice, &options(32)).unwrap();
    assert!(report.overlapping_texels > 0);
    assert_eq!(maps.covered.len(), 32 * 32);
    // A small triangle in one corner: the rest of the map takes its values.
    let mut corner = quad.clone();
    for uv in &mut corner.uvs {
        *uv *= 0.25;
    }
    let (maps, _) = bake_maps(&quad, &corner, &options(32)).unwrap();
    assert!(maps.covered.iter().filter(|c| !**c).count() > 32 * 32 / 2);
    assert!(maps.tangent_normal.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
}

#[test]
fn the_automatic_cage_covers_the_distance_between_the_meshes() {
    let coarse = dense_mesh("coarse", DenseShape::NoisySphere { amplitude: 0.0 }, 3);
    let fine = dense_mesh("fine", DenseShape::NoisySphere { amplitude: 0.0 }, 32);
    let cage = auto_cage(&fine, &coarse);
    // The coarse mesh's faces sag below the sphere by up to 1 − cos(half the cell's angle).
    assert!(cage > 0.01 && cage < 0.2, "cage {cage}");
    let zero = auto_cage(&coarse, &coarse);
    assert!(zero > 0.0 && zero < 0.01, "a mesh against itself gets the minimum cage, not {zero}");
}

#[test]
fn bad_settings_are_errors() {
    let m = dense_mesh("m", DenseShape::NoisySphere { amplitude: 0.0 }, 2);
    let low = atlas_of(&m, 64);
    assert!(bake_maps(&m, &low, &options(8)).is_err());
    assert!(bake_maps(&m, &low, &BakeOptions { cage: Some(-1.0), ..options(64) }).is_err());
    assert!(bake_maps(&m, &low, &BakeOptions { cage: Some(f64::NAN), ..options(64) }).is_err());
}
