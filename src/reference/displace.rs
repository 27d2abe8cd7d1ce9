//! Displacement mapping in the reference: the displaced surface itself, as triangles.
//!
//! The GPU (`displace.tesc`, `displace.tese`) splits each triangle into as many pieces as its
//! edges' screen lengths ask for and moves every generated vertex along the interpolated
//! normal, `p' = p + n · scale · (h(uv) − 1) / |n|²` (n the world normal, not normalised: its
//! length undoes the model's scale), the height read at level 0. Which points the tessellator
//! generates is the implementation's (the Vulkan specification leaves the placement of
//! fractional spacing's short segments and the triangulation between rings to it), so both
//! references take the surface the tessellation approximates: every triangle of a displaced
//! object split into `n²` pieces, `n` the longest edge of the object's triangles in texels of
//! the height map (one piece per texel, where the bilinear height field is close to linear),
//! within a budget of [`MAX_TRIANGLES`]. The pieces carry everything the tessellation
//! evaluation stage passes on, interpolated the way it interpolates it (normal, tangent and
//! uvs linearly, the tangent's handedness from the first corner), so shading, shadow rays
//! and the shadow maps see the displaced surface exactly as the camera does.
//!
//! One level per object keeps the surface closed: the points along an edge two triangles
//! share are the same points, computed from the same weights in the same order, bit for bit.

use glam::{DVec2, DVec3, DVec4};

use super::{Tri, sample_map};
use crate::scene::{Displacement, MapKind, Material, TextureMap};

/// A generated vertex: position, normal, uv₀, uv₁, tangent.
type Vertex = (DVec3, DVec3, DVec2, DVec2, DVec4);

/// The most triangles the displaced objects of one scene are split into (about 430 bytes each).
pub(super) const MAX_TRIANGLES: usize = 4 << 20;

/// The finest split that resolves the height map, for one displaced object's triangles
/// (`tris`, already in world space): the longest uv edge in texels of the height map, after
/// its uv transform, at least 1 and at most 256; `budget` triangles at most for all of them.
pub(super) fn level(tris: &[Tri], height: &TextureMap, budget: usize) -> u32 {
    let scale = height.transform.scale.as_dvec2().abs();
    let size = DVec2::new(f64::from(height.texture.width), f64::from(height.texture.height)) * scale;
    let texels = tris
        .iter()
        .flat_map(|t| [(t.uv[0], t.uv[1]), (t.uv[1], t.uv[2]), (t.uv[2], t.uv[0])])
        .map(|(a, b)| ((b - a) * size).length())
        .filter(|l| l.is_finite())
        .fold(1.0f64, f64::max);
    let fit = (budget as f64 / tris.len().max(1) as f64).sqrt().floor().max(1.0);
    texels.ceil().min(256.0).min(fit) as u32
}

/// `tri` split into `n²` triangles and displaced by material `m`'s height map, appended to `out`.
pub(super) fn split(tri: &Tri, m: &Material, d: &Displacement, n: u32, out: &mut Vec<Tri>) {
    let Some(height) = m.map(MapKind::Bump) else {
        out.push(tri.clone());
        return;
    };
    // `map_uv(MAP_BUMP, uv, uv)`: the transform on uv set 0, whatever set the map names.
    let t = height.transform;
    let (sin, cos) = f64::from(t.rotation).sin_cos();
    let (h0, h1) = if height.depth { (1.0, -1.0) } else { (0.0, 1.0) };
    let scale = f64::from(d.scale);
    let n = n.max(1);
    // The vertex at weights (i, j, n − i − j) / n of corners 0, 1, 2.
    let vertex = |i: u32, j: u32| {
        let w = [f64::from(i) / f64::from(n), f64::from(j) / f64::from(n), f64::from(n - i - j) / f64::from(n)];
        let lerp3 = |a: [DVec3; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
        let lerp2 = |a: [DVec2; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
        let normal = lerp3(tri.n);
        let uv = lerp2(tri.uv);
        let s = uv * t.scale.as_dvec2();
        let uv_t = DVec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y) + t.offset.as_dvec2();
        let h = h0 + h1 * sample_map(height, uv_t).x;
        let p = lerp3(tri.p) + normal * (scale * (h - 1.0) / normal.length_squared().max(1e-20));
        let tangent = lerp3(tri.t.map(DVec4::truncate)).extend(tri.t[0].w);
        (p, normal, uv, lerp2(tri.uv1), tangent)
    };
    // Rows of the barycentric grid: row r holds the vertices with i = r.
    let rows: Vec<Vec<Vertex>> = (0..=n).map(|i| (0..=n - i).map(|j| vertex(i, j)).collect()).collect();
    let mut push = |a: &Vertex, b: &Vertex, c: &Vertex| {
        let v = [a, b, c];
        out.push(Tri {
            p: v.map(|v| v.0),
            n: v.map(|v| v.1),
            uv: v.map(|v| v.2),
            uv1: v.map(|v| v.3),
            t: v.map(|v| v.4),
            ..tri.clone()
        });
    };
    // Corner order (0, 1, 2) is (i + 1, i, i) in the first weight and (j, j + 1, j) in the
    // second: the pieces keep the winding of the triangle they split.
    for i in 0..n {
        for j in 0..n - i {
            push(&rows[i as usize + 1][j as usize], &rows[i as usize][j as usize + 1], &rows[i as usize][j as usize]);
            if j + 1 < n - i {
                push(
                    &rows[i as usize + 1][j as usize],
                    &rows[i as usize + 1][j as usize + 1],
                    &rows[i as usize][j as usize + 1],
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{DMat3, DVec2, DVec3, DVec4};

    use super::{Tri, level, split};
    use crate::scene::{ColorSpace, Displacement, MapKind, Material, Texture, TextureMap};

    fn tri(p: [DVec3; 3], uv: [DVec2; 3]) -> Tri {
        Tri {
            p,
            n: [DVec3::Z; 3],
            uv,
            uv1: uv,
            t: [DVec4::new(1.0, 0.0, 0.0, 1.0); 3],
            material: 0,
            normal_matrix: DMat3::IDENTITY,
            double_sided: false,
            casts: true,
            receives: true,
            object: 0,
        }
    }

    /// A unit square of two triangles, displaced by a 16² noise height map: the pieces of the
    /// two triangles meet along their shared edge at the very same points (no crack a ray could
    /// slip through), every piece keeps the winding of its triangle, and the split resolves
    /// the map (one piece per texel along the longest edge).
    #[test]
    fn the_split_is_closed_keeps_the_winding_and_resolves_the_texels() {
        let texels: Vec<u8> = (0..16 * 16u32).flat_map(|i| [(i * 97 % 251) as u8, 0, 0, 255]).collect();
        let height = TextureMap::new(Arc::new(Texture::new("noise", 16, 16, texels, ColorSpace::Linear).unwrap()));
        let mut m = Material::named("displaced");
        m.set_map(MapKind::Bump, Some(height.clone()));
        let d = Displacement { scale: 0.3, ..Displacement::default() };
        m.displacement = Some(d);
        let (a, b, c, e) = (DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y);
        let uv = |p: DVec3| p.truncate();
        let base = [tri([a, b, c], [a, b, c].map(uv)), tri([a, c, e], [a, c, e].map(uv))];
        // The diagonal is √2 · 16 texels long: 23 pieces along it.
        let n = level(&base, &height, usize::MAX);
        assert_eq!(n, 23);
        let mut pieces = [Vec::new(), Vec::new()];
        for (t, out) in base.iter().zip(&mut pieces) {
            split(t, &m, &d, n, out);
            assert_eq!(out.len(), (n * n) as usize);
        }
        // The displaced points on the shared diagonal (x = y before displacement, read back from
        // the uvs, which are not displaced), bit for bit.
        let on_diagonal = |pieces: &[Tri]| {
            let mut points: Vec<[u64; 3]> = pieces
                .iter()
                .flat_map(|t| (0..3).filter(|&k| t.uv[k].x == t.uv[k].y).map(|k| t.p[k].to_array().map(f64::to_bits)))
                .collect();
            points.sort_unstable();
            points.dedup();
            points
        };
        let (first, second) = (on_diagonal(&pieces[0]), on_diagonal(&pieces[1]));
        assert_eq!(first.len(), n as usize + 1);
        assert_eq!(first, second);
        // The heights moved the points off the plane; each piece winds as its triangle does
        // (checked in uv, which the displacement does not move).
        assert!(pieces[0].iter().any(|t| t.p.iter().any(|p| p.z.abs() > 0.01)));
        for t in pieces.iter().flatten() {
            let (e1, e2) = (t.uv[1] - t.uv[0], t.uv[2] - t.uv[0]);
            assert!(e1.perp_dot(e2) > 0.0, "a piece flipped: {:?}", t.uv);
        }
    }
}
