//! Unit tests of the projectors: closed-form uvs for each kind, seams and poles split and
//! averaged on meshes built the hard way (shared seam and pole vertices), idempotence, and
//! the errors for bad parameters and bad meshes.

use super::*;

const EPS: f32 = 1e-5;

fn close(a: Vec2, b: Vec2) -> bool {
    (a - b).abs().max_element() < EPS
}

/// u distance around the circle, so 0.9999999 and 0 count as equal.
fn u_close(a: f32, b: f32) -> bool {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d) < EPS
}

#[track_caller]
fn assert_uv(projector: &Projector, p: Vec3, expected: Vec2) {
    let uv = projector.uv_of(p);
    assert!(close(uv, expected), "{projector:?} maps {p} to {uv}, expected {expected}");
}

/// A lat-long sphere of unit radius about the origin with +Y up, built the *hard* way:
/// one shared vertex per pole and no duplicated seam column, so every uv seam must be
/// made by the projector. Counter-clockwise from outside; uvs1 hold the vertex index so
/// the copy of attributes to split vertices can be checked.
fn lat_long_sphere(segments: u32, rings: u32) -> Mesh {
    let mut mesh = Mesh { name: "sphere".into(), ..Default::default() };
    let mut push = |d: Vec3| {
        mesh.uvs1.push(Vec2::splat(mesh.positions.len() as f32));
        mesh.positions.push(d);
        mesh.normals.push(d);
    };
    push(Vec3::Y);
    for i in 1..rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..segments {
            // Rotated off the reference direction so the seam cuts through triangles.
            let phi = TAU * (j as f32 + 0.3) / segments as f32;
            push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()));
        }
    }
    push(Vec3::NEG_Y);
    let south = 1 + (rings - 1) * segments;
    let row = |i: u32, j: u32| 1 + (i - 1) * segments + j % segments;
    for j in 0..segments {
        mesh.indices.extend([0, row(1, j + 1), row(1, j)]);
        for i in 1..rings - 1 {
            let (a, b, c, d) = (row(i, j), row(i, j + 1), row(i + 1, j), row(i + 1, j + 1));
            mesh.indices.extend([a, b, d, a, d, c]);
        }
        mesh.indices.extend([row(rings - 1, j), row(rings - 1, j + 1), south]);
    }
    mesh
}

/// A cube of edge 2 about the origin with 8 shared corners and 12 CCW triangles.
fn shared_cube() -> Mesh {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 != 0 { 1.0 } else { -1.0 },
                if i & 2 != 0 { 1.0 } else { -1.0 },
                if i & 4 != 0 { 1.0 } else { -1.0 },
            )
        })
        .collect();
    let normals = positions.iter().map(|p| p.normalize()).collect();
    let mut indices = Vec::new();
    // Each face as four corners counter-clockwise seen from outside.
    for quad in [[1, 3, 7, 5], [0, 4, 6, 2], [2, 6, 7, 3], [0, 1, 5, 4], [4, 5, 7, 6], [0, 2, 3, 1]] {
        indices.extend([quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]);
    }
    Mesh { name: "cube".into(), positions, normals, indices, ..Default::default() }
}

fn u_span(mesh: &Mesh, tri: &[u32]) -> f32 {
    let us = tri.iter().map(|&i| mesh.uvs[i as usize].x);
    us.clone().fold(f32::MIN, f32::max) - us.fold(f32::MAX, f32::min)
}

#[test]
fn planar_closed_form() {
    let origin = Vec3::new(1.0, 2.0, 3.0);
    let (u_axis, v_axis) = (Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, -4.0, 0.0));
    let p = Projector::Planar { origin, u_axis, v_axis };
    p.validate().unwrap();
    assert_uv(&p, origin, Vec2::ZERO);
    assert_uv(&p, origin + u_axis, Vec2::new(1.0, 0.0));
    assert_uv(&p, origin + v_axis, Vec2::new(0.0, 1.0));
    assert_uv(&p, origin + 2.5 * u_axis + 0.25 * v_axis, Vec2::new(2.5, 0.25));
    // Along the projection direction nothing changes: orthographic.
    assert_uv(&p, origin + u_axis + Vec3::new(0.0, 0.0, 7.0), Vec2::new(1.0, 0.0));
}

#[test]
fn spherical_closed_form() {
    let center = Vec3::new(1.0, -2.0, 0.5);
    let p = Projector::Spherical { center, axis: Vec3::new(0.0, 3.0, 0.0) };
    p.validate().unwrap();
    assert!(p.uv_of(center + 2.0 * Vec3::Y).y.abs() < EPS, "top pole has v = 0");
    assert!((p.uv_of(center - 5.0 * Vec3::Y).y - 1.0).abs() < EPS, "bottom pole has v = 1");
    // Reference direction −Z; counter-clockwise seen from +Y: −Z → −X → +Z → +X.
    assert_uv(&p, center + Vec3::NEG_Z, Vec2::new(0.0, 0.5));
    assert_uv(&p, center + 3.0 * Vec3::NEG_X, Vec2::new(0.25, 0.5));
    assert_uv(&p, center + Vec3::Z, Vec2::new(0.5, 0.5));
    assert_uv(&p, center + Vec3::X, Vec2::new(0.75, 0.5));
    // 45° above the equator, 45° around.
    let q = center + Vec3::new(-0.5, std::f32::consts::FRAC_1_SQRT_2, -0.5);
    assert_uv(&p, q, Vec2::new(0.125, 0.25));
    // Just short of a full turn stays below 1, and u never reaches 1.
    let almost = p.uv_of(center + Vec3::new(1e-4, 0.0, -1.0)).x;
    assert!(almost > 0.99 && almost < 1.0, "u = {almost}");
    for k in 0..1000 {
        let a = TAU * k as f32 / 1000.0;
        let u = p.uv_of(center + Vec3::new(-a.sin(), 0.3, -a.cos())).x;
        assert!((0.0..1.0).contains(&u), "u = {u} at angle {a}");
    }
}

#[test]
fn reference_direction_for_an_axis_along_z() {
    // −Z has no perpendicular part, so +Y is the reference; a × r₀ = Z × Y = −X.
    let p = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Z };
    assert_uv(&p, Vec3::Y, Vec2::new(0.0, 0.5));
    assert_uv(&p, Vec3::NEG_X, Vec2::new(0.25, 0.5));
    assert!(p.uv_of(Vec3::Z).y.abs() < EPS);
    // A tilted axis: the reference is −Z made perpendicular, the quarter turn a × r₀.
    let axis = Vec3::new(1.0, 1.0, 0.0).normalize();
    let p = Projector::Spherical { center: Vec3::ZERO, axis };
    assert_uv(&p, Vec3::NEG_Z, Vec2::new(0.0, 0.5));
    assert_uv(&p, axis.cross(Vec3::NEG_Z), Vec2::new(0.25, 0.5));
    assert!(p.uv_of(axis).y.abs() < EPS);
}

#[test]
fn cylindrical_closed_form() {
    let (a_b, a_t) = (Vec3::new(0.0, -1.0, 2.0), Vec3::new(0.0, 3.0, 2.0));
    let p = Projector::Cylindrical { a_b, a_t };
    p.validate().unwrap();
    let mid = (a_b + a_t) * 0.5;
    assert!((p.uv_of(a_b).y - 1.0).abs() < EPS, "a_b has v = 1");
    assert!(p.uv_of(a_t).y.abs() < EPS, "a_t has v = 0");
    assert_uv(&p, a_b + 2.0 * Vec3::NEG_Z, Vec2::new(0.0, 1.0));
    assert_uv(&p, mid + Vec3::NEG_Z, Vec2::new(0.0, 0.5));
    assert_uv(&p, mid + 0.5 * Vec3::NEG_X, Vec2::new(0.25, 0.5));
    assert_uv(&p, a_t + Vec3::Z, Vec2::new(0.5, 0.0));
    assert_uv(&p, a_t + Vec3::X, Vec2::new(0.75, 0.0));
    // Not clamped: beyond the ends v leaves [0, 1] for the corresponder to handle.
    assert_uv(&p, a_b - 4.0 * Vec3::Y + Vec3::NEG_Z, Vec2::new(0.0, 2.0));
    // The axis's direction, not its parametrisation, fixes u: swapping ends flips v and
    // the sense of rotation.
    let flipped = Projector::Cylindrical { a_b: a_t, a_t: a_b };
    assert_uv(&flipped, mid + Vec3::NEG_Z, Vec2::new(0.0, 0.5));
    assert_uv(&flipped, mid + Vec3::X, Vec2::new(0.25, 0.5));
}

#[test]
fn box_closed_form() {
    let center = Vec3::new(1.0, 2.0, 3.0);
    let p = Projector::Box { center, size: 4.0 };
    p.validate().unwrap();
    for axis in [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z] {
        assert_uv(&p, center + 2.0 * axis, Vec2::splat(0.5));
    }
    // Top-left seen from outside is uv (0, 0) on the side faces…
    assert_uv(&p, center + Vec3::new(-1.9, 1.9, 2.0), Vec2::new(0.025, 0.025));
    assert_uv(&p, center + Vec3::new(2.0, 1.0, -1.0), Vec2::new(0.75, 0.25));
    assert_uv(&p, center + Vec3::new(-2.0, 1.0, 1.0), Vec2::new(0.75, 0.25));
    assert_uv(&p, center + Vec3::new(-1.0, 1.0, -2.0), Vec2::new(0.75, 0.25));
    // …and the top face's top edge is towards −Z, the bottom's towards +Z.
    assert_uv(&p, center + Vec3::new(1.0, 2.0, -1.0), Vec2::new(0.75, 0.25));
    assert_uv(&p, center + Vec3::new(1.0, -2.0, 1.0), Vec2::new(0.75, 0.25));
}

#[test]
fn box_faces_are_right_handed_frames() {
    let normals = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    for (face, ((right, up), normal)) in BOX_FACES.iter().zip(normals).enumerate() {
        assert_eq!(right.cross(*up), normal, "face {face}");
        assert_eq!(box_face(normal), face);
    }
}

#[test]
fn sphere_seams_are_split() {
    let mesh = lat_long_sphere(12, 6);
    let p = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y };
    for tri in mesh.indices.chunks(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
        assert!((b - a).cross(c - a).dot(a + b + c) > 0.0, "test sphere winds {tri:?} clockwise");
    }
    let out = p.apply(&mesh).unwrap();
    out.validate().unwrap();
    assert!(out.tangents.is_empty());
    assert_eq!(out.indices.len(), mesh.indices.len());
    assert!(out.positions.len() > mesh.positions.len(), "the seam and poles need split vertices");
    assert!(out.uvs.iter().all(|uv| uv.is_finite()));
    for tri in out.indices.chunks(3) {
        assert!(u_span(&out, tri) <= 0.5, "triangle {tri:?} spans u {}", u_span(&out, tri));
    }
    // Split vertices are copies: same position, normal and second uvs as the original
    // (whose index the test mesh stored in uvs1), and the same uv up to whole turns.
    for i in 0..out.positions.len() {
        let src = out.uvs1[i].x as usize;
        assert_eq!((out.positions[i], out.normals[i]), (mesh.positions[src], mesh.normals[src]));
        let (uv, natural) = (out.uvs[i], p.uv_of(out.positions[i]));
        assert!((uv.y - natural.y).abs() < EPS, "v of vertex {i}");
        if out.positions[i].y.abs() < 0.99 {
            assert!(u_close(uv.x, natural.x), "u of vertex {i}: {uv} vs {natural}");
        }
    }
    // Triangles still refer to the same corners, in the same order.
    for (a, b) in out.indices.iter().zip(&mesh.indices) {
        assert_eq!(out.uvs1[*a as usize].x as u32, *b);
    }
    // Unsplit vertices keep their index and the uv_of uv.
    for i in 1..mesh.positions.len() - 1 {
        assert_eq!(out.uvs[i], p.uv_of(mesh.positions[i]), "vertex {i}");
    }
}

#[test]
fn sphere_poles_take_the_average_u() {
    let mesh = lat_long_sphere(8, 4);
    let out = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y }.apply(&mesh).unwrap();
    let mut pole_copies = 0;
    for tri in out.indices.chunks(3) {
        let (poles, others): (Vec<u32>, Vec<u32>) =
            tri.iter().partition(|&&i| out.positions[i as usize].y.abs() > 0.999);
        if poles.is_empty() {
            continue;
        }
        let [pole] = poles[..] else { panic!("a fan triangle of this sphere has one pole") };
        let average = others.iter().map(|&i| out.uvs[i as usize].x).sum::<f32>() / 2.0;
        assert!((out.uvs[pole as usize].x - average).abs() < EPS);
        pole_copies += 1;
    }
    // 8 triangles per cap; every one has its own pole vertex (their average u differ).
    assert_eq!(pole_copies, 16);
    let pole_vertices = out.positions.iter().filter(|p| p.y.abs() > 0.999).count();
    assert_eq!(pole_vertices, 16);
}

#[test]
fn cylinder_seam_is_split() {
    // An open tube around the Z axis: 10 columns of quads between z = 0 and z = 2.
    let segments = 10;
    let mut mesh = Mesh { name: "tube".into(), ..Default::default() };
    for z in [0.0, 2.0] {
        for j in 0..segments {
            let a = TAU * (j as f32 + 0.3) / segments as f32;
            mesh.positions.push(Vec3::new(a.cos(), a.sin(), z));
            mesh.normals.push(Vec3::new(a.cos(), a.sin(), 0.0));
        }
    }
    for j in 0..segments {
        let (a, b) = (j, (j + 1) % segments);
        mesh.indices.extend([a, b, b + segments, a, b + segments, a + segments]);
    }
    let p = Projector::Cylindrical { a_b: Vec3::ZERO, a_t: Vec3::new(0.0, 0.0, 2.0) };
    let out = p.apply(&mesh).unwrap();
    for tri in out.indices.chunks(3) {
        assert!(u_span(&out, tri) <= 0.5);
    }
    // The one seam column is split: a copy of its two vertices at u + 1.
    assert_eq!(out.positions.len(), mesh.positions.len() + 2);
    for (i, uv) in out.uvs.iter().enumerate() {
        let expected_v = if out.positions[i].z == 0.0 { 1.0 } else { 0.0 };
        assert!((uv.y - expected_v).abs() < EPS);
    }
    assert!(out.uvs[mesh.positions.len()..].iter().all(|uv| uv.x >= 1.0));
}

#[test]
fn seam_cut_picks_the_short_way_round() {
    assert_eq!(seam_cut(&[0.1, 0.2, 0.3]), None);
    assert_eq!(seam_cut(&[0.0, 0.5]), None, "exactly half a turn is not a crossing");
    assert_eq!(seam_cut(&[0.95, 0.02, 0.1]), Some(0.95));
    assert_eq!(seam_cut(&[0.9, 0.99, 0.05]), Some(0.9));
    assert_eq!(seam_cut(&[0.7]), None);
    assert_eq!(seam_cut(&[]), None);
}

#[test]
fn apply_is_idempotent() {
    let mesh = lat_long_sphere(10, 5);
    let p = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y };
    let once = p.apply(&mesh).unwrap();
    let twice = p.apply(&once).unwrap();
    assert_eq!(once.positions.len(), twice.positions.len());
    assert_eq!(once.indices, twice.indices);
    assert_eq!(once.uvs, twice.uvs);
}

#[test]
fn box_mapping_splits_a_shared_cube_into_24_vertices() {
    let mesh = shared_cube();
    let p = Projector::Box { center: Vec3::ZERO, size: 2.0 };
    let out = p.apply(&mesh).unwrap();
    out.validate().unwrap();
    assert_eq!(out.positions.len(), 24);
    assert_eq!(out.triangle_count(), 12);
    for tri in out.indices.chunks(3) {
        let [a, b, c] = [0, 1, 2].map(|k| out.positions[tri[k] as usize]);
        let face = box_face((b - a).cross(c - a));
        for &i in tri {
            let uv = out.uvs[i as usize];
            assert!(uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all(), "uv {uv}");
            assert_eq!(uv, box_uv(Vec3::ZERO, 2.0, face, out.positions[i as usize]));
        }
    }
    // Each face covers the whole [0, 1]² once: its four corners are the four uv corners.
    let mut corners: Vec<(usize, [u32; 2])> = Vec::new();
    for tri in out.indices.chunks(3) {
        let [a, b, c] = [0, 1, 2].map(|k| out.positions[tri[k] as usize]);
        let face = box_face((b - a).cross(c - a));
        for &i in tri {
            let uv = out.uvs[i as usize];
            corners.push((face, [uv.x as u32, uv.y as u32]));
        }
    }
    corners.sort();
    corners.dedup();
    assert_eq!(corners.len(), 24);
    // A cube already split per face stays as it is.
    let again = p.apply(&out).unwrap();
    assert_eq!(again.positions.len(), 24);
}

#[test]
fn planar_apply_keeps_the_vertices() {
    let mesh = lat_long_sphere(6, 3);
    let p = Projector::Planar { origin: Vec3::new(-1.0, 1.0, 0.0), u_axis: Vec3::X * 2.0, v_axis: Vec3::NEG_Y * 2.0 };
    let out = p.apply(&mesh).unwrap();
    assert_eq!(out.positions.len(), mesh.positions.len());
    assert_eq!(out.indices, mesh.indices);
    for (uv, pos) in out.uvs.iter().zip(&out.positions) {
        assert_eq!(*uv, p.uv_of(*pos));
    }
    assert_eq!(out.uvs1, mesh.uvs1);
}

#[test]
fn invalid_parameters_are_errors() {
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    let bad = [
        Projector::Planar { origin: Vec3::ZERO, u_axis: Vec3::ZERO, v_axis: Vec3::Y },
        Projector::Planar { origin: Vec3::ZERO, u_axis: Vec3::X, v_axis: Vec3::X * -3.0 },
        Projector::Planar { origin: nan, u_axis: Vec3::X, v_axis: Vec3::Y },
        Projector::Planar { origin: Vec3::ZERO, u_axis: Vec3::splat(f32::INFINITY), v_axis: Vec3::Y },
        Projector::Spherical { center: Vec3::ZERO, axis: Vec3::ZERO },
        Projector::Spherical { center: Vec3::ZERO, axis: nan },
        Projector::Spherical { center: nan, axis: Vec3::Y },
        Projector::Cylindrical { a_b: Vec3::ONE, a_t: Vec3::ONE },
        Projector::Cylindrical { a_b: Vec3::ZERO, a_t: nan },
        Projector::Box { center: Vec3::ZERO, size: 0.0 },
        Projector::Box { center: Vec3::ZERO, size: -1.0 },
        Projector::Box { center: Vec3::ZERO, size: f32::NAN },
        Projector::Box { center: nan, size: 1.0 },
    ];
    let mesh = shared_cube();
    for p in bad {
        let err = p.validate().unwrap_err();
        assert!(matches!(err, crate::Error::Invalid { what: "uv projector", .. }), "{p:?}: {err}");
        assert!(p.apply(&mesh).is_err(), "{p:?}");
    }
}

#[test]
fn invalid_meshes_are_errors() {
    let p = Projector::Box { center: Vec3::ZERO, size: 1.0 };
    let mut out_of_range = shared_cube();
    out_of_range.indices[5] = 8;
    let mut ragged = shared_cube();
    ragged.indices.pop();
    let mut no_normals = shared_cube();
    no_normals.normals.clear();
    let mut nan = shared_cube();
    nan.positions[3].x = f32::NAN;
    for mesh in [out_of_range, ragged, no_normals, nan, Mesh::default()] {
        assert!(p.apply(&mesh).is_err());
    }
}
