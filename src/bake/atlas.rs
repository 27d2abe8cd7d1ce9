//! A uv atlas for a mesh that has none: box-projection charts, shelf-packed.
//!
//! Each triangle joins the box face its normal points at most (±X, ±Y, ±Z); triangles of one
//! class that share an edge form a chart, and a chart is projected flat onto its box face.
//! Because a chart's triangles all face within 54.7° of its axis, the projection is one to one
//! on any surface that does not fold back under itself (a displaced sphere, a rock, most
//! scans); [`super::BakeReport::overlapping_texels`] says when it was not. Each chart keeps
//! the world scale (one texel density over the whole mesh), is turned so that no chart is
//! mirrored (every tangent frame has `w = +1`), and the charts are packed in shelves, tallest
//! first, with `padding` texels around each so that filtering and mips do not mix charts.
//! The packing scale is the largest that fits the square (a bisection).

use std::collections::HashMap;

use glam::{DVec2, DVec3, Vec2};

use crate::scene::Mesh;
use crate::{Error, Result};

/// The atlas: the mesh with its vertices split per chart and new uvs, and how well it fills
/// the square.
#[derive(Clone, Debug)]
pub struct Atlas {
    /// The mesh; triangles in their original order, vertices split where charts meet.
    pub mesh: Mesh,
    /// How many charts.
    pub charts: usize,
    /// The fraction of the uv square the triangles cover.
    pub coverage: f64,
}

/// Lays out a box-projection atlas for `mesh` at `resolution`² texels with `padding` texels
/// around each chart.
pub fn box_atlas(mesh: &Mesh, resolution: u32, padding: u32) -> Result<Atlas> {
    mesh.validate()?;
    let tris: Vec<[usize; 3]> = mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]].map(|i| i as usize)).collect();
    let p = |i: usize| mesh.positions[i].as_dvec3();
    // The box face of each triangle: axis * 2 + (negative side).
    let class: Vec<usize> = tris
        .iter()
        .map(|&[a, b, c]| {
            let n = (p(b) - p(a)).cross(p(c) - p(a));
            let axis = if n.x.abs() >= n.y.abs() && n.x.abs() >= n.z.abs() {
                0
            } else if n.y.abs() >= n.z.abs() {
                1
            } else {
                2
            };
            axis * 2 + usize::from(n[axis] < 0.0)
        })
        .collect();
    // Charts: union–find over edges shared (by position) between triangles of one class.
    let mut weld: HashMap<[u32; 3], usize> = HashMap::new();
    let welded: Vec<usize> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, q)| *weld.entry(q.to_array().map(f32::to_bits)).or_insert(i))
        .collect();
    let mut parent: Vec<usize> = (0..tris.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut edge_owner: HashMap<(usize, usize), usize> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (welded[tri[k]], welded[tri[(k + 1) % 3]]);
            let key = (a.min(b), a.max(b));
            match edge_owner.get(&key) {
                Some(&other) if class[other] == class[t] => {
                    let (ra, rb) = (root(&mut parent, other), root(&mut parent, t));
                    parent[ra] = rb;
                }
                Some(_) => {}
                None => {
                    edge_owner.insert(key, t);
                }
            }
        }
    }
    let mut chart_of_root: HashMap<usize, usize> = HashMap::new();
    let chart: Vec<usize> = (0..tris.len())
        .map(|t| {
            let r = root(&mut parent, t);
            let next = chart_of_root.len();
            *chart_of_root.entry(r).or_insert(next)
        })
        .collect();
    let charts = chart_of_root.len();
    // Project each corner onto its chart's box face.
    let project = |t: usize, q: DVec3| {
        let axis = class[t] / 2;
        DVec2::new(q[(axis + 1) % 3], q[(axis + 2) % 3])
    };
    // Unmirror: a chart whose triangles come out clockwise in (u, 1 − v) (MikkTSpace's uv
    // orientation) gets its u flipped.
    let mut signed_area = vec![0.0f64; charts];
    for (t, &[a, b, c]) in tris.iter().enumerate() {
        let [pa, pb, pc] = [a, b, c].map(|i| project(t, p(i)));
        // In (u, 1 - v) with v = the second coordinate: area of (u, -v).
        let flip_v = |q: DVec2| DVec2::new(q.x, -q.y);
        signed_area[chart[t]] += (flip_v(pb) - flip_v(pa)).perp_dot(flip_v(pc) - flip_v(pa));
    }
    let uv_of = |t: usize, q: DVec3| {
        let mut uv = project(t, q);
        if signed_area[chart[t]] < 0.0 {
            uv.x = -uv.x;
        }
        uv
    };
    let mut lo = vec![DVec2::splat(f64::INFINITY); charts];
    let mut hi = vec![DVec2::splat(f64::NEG_INFINITY); charts];
    for (t, tri) in tris.iter().enumerate() {
        for &i in tri {
            let uv = uv_of(t, p(i));
            lo[chart[t]] = lo[chart[t]].min(uv);
            hi[chart[t]] = hi[chart[t]].max(uv);
        }
    }
    let sizes: Vec<DVec2> = (0..charts).map(|c| hi[c] - lo[c]).collect();
    let Some(placed) = pack(&sizes, resolution, padding) else {
        return Err(Error::invalid(
            "bake",
            format!(
                "`{}`: {charts} charts do not fit a {resolution}² atlas with {padding} texels of padding",
                mesh.name
            ),
        ));
    };
    // Split vertices per chart and write the uvs.
    let mut out = Mesh { name: mesh.name.clone(), ..Mesh::default() };
    let mut split: HashMap<(usize, usize), u32> = HashMap::new();
    let r = resolution as f64;
    for (t, tri) in tris.iter().enumerate() {
        let c = chart[t];
        for &i in tri {
            let next = out.positions.len() as u32;
            let j = *split.entry((c, i)).or_insert_with(|| {
                let texel = placed.origins[c] + (uv_of(t, p(i)) - lo[c]) * placed.scale;
                out.positions.push(mesh.positions[i]);
                out.normals.push(mesh.normals[i]);
                out.uvs.push((texel / r).as_vec2());
                next
            });
            out.indices.push(j);
        }
    }
    let coverage = out
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c]: [Vec2; 3] = [t[0], t[1], t[2]].map(|i| out.uvs[i as usize]);
            0.5 * (b - a).perp_dot(c - a).abs() as f64
        })
        .sum();
    Ok(Atlas { mesh: out, charts, coverage })
}

/// Where the packing put each chart: its lower corner in texels, and texels per world unit.
struct Placement {
    origins: Vec<DVec2>,
    scale: f64,
}

/// Shelf packing of rectangles `sizes` (world units) into a `resolution`² square, tallest
/// first, each with `padding` texels on every side, at the largest scale that fits.
fn pack(sizes: &[DVec2], resolution: u32, padding: u32) -> Option<Placement> {
    let r = resolution as f64;
    let pad = padding as f64;
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by(|&a, &b| sizes[b].y.total_cmp(&sizes[a].y).then(sizes[b].x.total_cmp(&sizes[a].x)));
    let try_scale = |s: f64| -> Option<Vec<DVec2>> {
        let mut origins = vec![DVec2::ZERO; sizes.len()];
        let (mut x, mut y, mut shelf) = (0.0f64, 0.0f64, 0.0f64);
        for &c in &order {
            let w = (sizes[c].x * s).ceil() + 2.0 * pad;
            let h = (sizes[c].y * s).ceil() + 2.0 * pad;
            if w > r {
                return None;
            }
            if x + w > r {
                x = 0.0;
                y += shelf;
                shelf = 0.0;
            }
            if y + h > r {
                return None;
            }
            origins[c] = DVec2::new(x + pad, y + pad);
            x += w;
            shelf = shelf.max(h);
        }
        Some(origins)
    };
    // The scale at which the charts' total area fills the square is an upper bound.
    let area: f64 = sizes.iter().map(|s| s.x * s.y).sum::<f64>().max(1e-300);
    let (mut lo, mut hi) = (0.0, r / area.sqrt());
    try_scale(lo)?;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if try_scale(mid).is_some() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(Placement { origins: try_scale(lo)?, scale: lo })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::dense::{DenseShape, dense_mesh};

    #[test]
    fn a_sphere_gets_six_unmirrored_charts_in_the_square() {
        let sphere = dense_mesh("s", DenseShape::NoisySphere { amplitude: 0.0 }, 6);
        let a = box_atlas(&sphere, 256, 2).unwrap();
        assert_eq!(a.charts, 6);
        assert_eq!(a.mesh.triangle_count(), sphere.triangle_count());
        assert!(a.mesh.uvs.iter().all(|uv| uv.min_element() >= 0.0 && uv.max_element() <= 1.0));
        assert!(a.coverage > 0.3 && a.coverage < 1.0, "coverage {}", a.coverage);
        let t = a.mesh.with_tangents().unwrap();
        assert!(t.tangents.iter().all(|t| t.w == 1.0), "no chart is mirrored");
    }
}
