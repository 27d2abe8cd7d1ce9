//! Meshes the teaching scenes need beyond [`crate::scene::shapes`]: a capped cylinder, a
//! lumpy blob with smooth normals, and a mesh stripped of its uvs for the projectors.

use std::collections::HashMap;
use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use crate::scene::{Mesh, shapes};

/// The mesh with every uv zeroed: geometry that has no meaningful texture coordinates
/// until a projector assigns them.
pub(super) fn without_uvs(mut mesh: Mesh) -> Mesh {
    mesh.uvs = vec![Vec2::ZERO; mesh.positions.len()];
    mesh.tangents.clear();
    mesh
}

/// A closed cylinder around the Y axis, centred at the origin: the side as `rings` bands of
/// `segments` quads (the seam column duplicated, u = 0 at −Z growing to the right seen from
/// outside, v = 0 at the top, like [`shapes::uv_sphere`]) and two flat caps (uvs planar, as
/// the top and bottom faces of [`shapes::cube`]). CCW from outside.
pub(super) fn cylinder(name: &str, radius: f32, height: f32, segments: u32, rings: u32) -> Mesh {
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
pub(super) fn blob(name: &str) -> Mesh {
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
    use crate::scene::builtin::lighting::Chart;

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
