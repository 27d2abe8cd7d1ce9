//! Mesh simplification: meshoptimizer's quadric-error edge collapse (through the `meshopt`
//! crate), with open borders locked and uv seams kept.
//!
//! meshoptimizer collapses an edge only when the quadric error (the squared distance to the
//! planes of the triangles it replaces) stays lowest; where two vertices share a position
//! but not their attributes (a uv seam), it collapses only along the seam, so both sides
//! stay matched. `LockBorder` keeps the vertices of open borders where they are.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::dense::area_weighted_normals;
use crate::scene::Mesh;
use crate::{Error, Result};

/// A simplified mesh and what it cost.
#[derive(Clone, Debug)]
pub struct Simplified {
    /// The mesh: a subset of the dense mesh's vertices (positions and uvs kept), normals
    /// recomputed from its own triangles (a light mesh must not carry the dense mesh's detail
    /// in its vertex normals: that detail is what the maps are for).
    pub mesh: Mesh,
    /// meshoptimizer's error estimate, in the mesh's units: about the largest distance of the
    /// collapsed surface from the original.
    pub error: f64,
}

/// Simplifies `mesh` to at most `target` triangles (or as close as meshoptimizer gets
/// without breaking a locked border or a seam).
pub fn simplify(mesh: &Mesh, target: usize) -> Result<Simplified> {
    mesh.validate()?;
    if target == 0 {
        return Err(Error::invalid("bake", "the target triangle count must be at least 1"));
    }
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let mut relative_error = 0.0f32;
    let indices = if target >= mesh.triangle_count() {
        mesh.indices.clone()
    } else {
        meshopt::simplify_decoder(
            &mesh.indices,
            &positions,
            target * 3,
            f32::MAX,
            meshopt::SimplifyOptions::LockBorder,
            Some(&mut relative_error),
        )
    };
    if indices.is_empty() {
        return Err(Error::invalid("bake", format!("`{}` simplified to nothing", mesh.name)));
    }
    let scale = meshopt::simplify_scale_decoder(&positions) as f64;
    // Keep only the vertices still in use, in first-use order.
    let mut remap: HashMap<u32, u32> = HashMap::new();
    let mut out = Mesh { name: format!("{} (simplified)", mesh.name), ..Mesh::default() };
    for &i in &indices {
        let next = remap.len() as u32;
        let j = *remap.entry(i).or_insert_with(|| {
            out.positions.push(mesh.positions[i as usize]);
            out.uvs.push(mesh.uvs[i as usize]);
            next
        });
        out.indices.push(j);
    }
    out.normals = welded_normals(&out.positions, &out.indices);
    Ok(Simplified { mesh: out, error: relative_error as f64 * scale })
}

/// Smooth normals that ignore uv seams: area-weighted over every triangle that shares the
/// vertex's *position*, so the two sides of a seam get one normal and the surface no crease.
pub(crate) fn welded_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut first: HashMap<[u32; 3], u32> = HashMap::new();
    let weld: Vec<u32> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first.entry(p.to_array().map(f32::to_bits)).or_insert(i as u32))
        .collect();
    let welded: Vec<u32> = indices.iter().map(|&i| weld[i as usize]).collect();
    let normals = area_weighted_normals(positions, &welded);
    weld.iter().map(|&w| normals[w as usize]).collect()
}

/// Whether a mesh has a usable uv layout: some triangle with area in uv space. (A mesh made
/// in code or an OBJ without `vt` has every uv at one point.)
pub fn has_uv_layout(mesh: &Mesh) -> bool {
    mesh.indices.chunks_exact(3).any(|t| {
        let [a, b, c]: [Vec2; 3] = [t[0], t[1], t[2]].map(|i| mesh.uvs[i as usize]);
        (b - a).perp_dot(c - a).abs() > 1e-12
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::dense::{DenseShape, dense_mesh};

    #[test]
    fn simplifies_to_the_target_and_stays_close() {
        let dense = dense_mesh("s", DenseShape::NoisySphere { amplitude: 0.02 }, 40);
        let s = simplify(&dense, 1000).unwrap();
        let n = s.mesh.triangle_count();
        assert!((900..=1000).contains(&n), "{n} triangles");
        s.mesh.validate().unwrap();
        assert!(s.error > 0.0 && s.error < 0.1, "error {}", s.error);
        // Every vertex is one of the dense mesh's, so it lies on the dense surface.
        for p in &s.mesh.positions {
            assert!(dense.positions.contains(p));
        }
    }

    #[test]
    fn uv_seams_and_open_borders_survive() {
        // A uv sphere's seam (u = 0 and u = 1 on one meridian): a collapse across it would
        // leave a triangle whose uvs span most of the texture.
        let sphere = crate::scene::shapes::uv_sphere("seamed", 1.0, 64, 32);
        let s = simplify(&sphere, 300).unwrap().mesh;
        assert!(s.triangle_count() <= 300);
        for t in s.indices.chunks_exact(3) {
            let u: Vec<f32> = t.iter().map(|&i| s.uvs[i as usize].x).collect();
            let span = u.iter().cloned().fold(f32::MIN, f32::max) - u.iter().cloned().fold(f32::MAX, f32::min);
            assert!(span < 0.5, "a triangle spans the seam: u {u:?}");
        }
        // An open grid keeps every vertex of its border where it was.
        let grid = crate::scene::shapes::grid("open", 2.0, 2.0, Vec2::ONE, [24, 24]);
        let border: Vec<Vec3> =
            grid.positions.iter().copied().filter(|p| p.x.abs() == 1.0 || p.y.abs() == 1.0).collect();
        let mut bumpy = grid.clone();
        for p in &mut bumpy.positions {
            p.z = 0.05 * (5.0 * p.x).sin() * (4.0 * p.y).cos();
        }
        let s = simplify(&bumpy, 200).unwrap().mesh;
        assert!(s.triangle_count() <= 200);
        for b in border {
            assert!(s.positions.iter().any(|p| p.x == b.x && p.y == b.y), "border vertex {b} was collapsed");
        }
    }

    #[test]
    fn zero_target_is_an_error() {
        let dense = dense_mesh("s", DenseShape::NoisySphere { amplitude: 0.0 }, 4);
        assert!(simplify(&dense, 0).is_err());
    }
}
