//! Built-in primitive meshes: a textured quad, a UV sphere and a cube.
//!
//! All three follow the conventions the rest of lamina relies on:
//!
//! * **Winding** — triangles are counter-clockwise seen from outside (from the side the
//!   normal points to), so back-face culling with `COUNTER_CLOCKWISE` front faces works.
//! * **UV orientation** — seen from outside with the surface's "up" upwards, u grows to the
//!   right and v grows *downwards*, uv (0, 0) being the top-left of the image. An image
//!   mapped onto any of these shapes therefore appears upright and unmirrored, and its
//!   tangent frame (see [`super::tangent`]) has `w = +1` everywhere.
//! * **Normals** are unit length and smooth where the surface is (sphere), per face where
//!   it is not (cube, which is why it has 24 vertices rather than 8).

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::Mesh;

/// A `width` × `height` rectangle in the XY plane, centred at the origin and facing +Z.
///
/// uv (0, 0) is the top-left corner (x = −w/2, y = +h/2) and `uv_repeat` the bottom-right,
/// so with a repeating sampler the texture tiles `uv_repeat.x` times across and
/// `uv_repeat.y` times down — how a small tileable brick map covers a large wall.
pub fn quad(name: &str, width: f32, height: f32, uv_repeat: Vec2) -> Mesh {
    let mut mesh = Mesh { name: name.into(), ..Default::default() };
    let half = Vec2::new(width, height) * 0.5;
    push_face(&mut mesh, Vec3::ZERO, [Vec3::X, Vec3::Y], half, uv_repeat);
    mesh
}

/// [`quad`] split into `cells.x` × `cells.y` cells (shared vertices): the base mesh a
/// displacement map tessellates further — the finer the base, the closer its silhouette can
/// follow the height field within the device's tessellation limit.
pub fn grid(name: &str, width: f32, height: f32, uv_repeat: Vec2, cells: [u32; 2]) -> Mesh {
    let [nx, ny] = cells.map(|c| c.max(1));
    let mut mesh = Mesh { name: name.into(), ..Default::default() };
    for j in 0..=ny {
        for i in 0..=nx {
            let (s, t) = (i as f32 / nx as f32, j as f32 / ny as f32);
            mesh.positions.push(Vec3::new((s - 0.5) * width, (0.5 - t) * height, 0.0));
            mesh.normals.push(Vec3::Z);
            mesh.uvs.push(Vec2::new(s, t) * uv_repeat);
        }
    }
    let at = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            // Top-left, bottom-left, bottom-right; top-left, bottom-right, top-right (as quad).
            let (tl, tr, bl, br) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            mesh.indices.extend([tl, bl, br, tl, br, tr]);
        }
    }
    mesh
}

/// An axis-aligned cube of edge `size` centred at the origin: 24 vertices (4 per face, so
/// each face has its own normal) and uvs 0..1 on every face, upright seen from outside
/// (the top and bottom faces have −Z respectively +Z as their "up").
pub fn cube(name: &str, size: f32) -> Mesh {
    let mut mesh = Mesh { name: name.into(), ..Default::default() };
    let half = size * 0.5;
    // (right, up) per face; right × up is the outward normal.
    let faces = [
        [Vec3::X, Vec3::Y],
        [Vec3::NEG_X, Vec3::Y],
        [Vec3::NEG_Z, Vec3::Y],
        [Vec3::Z, Vec3::Y],
        [Vec3::X, Vec3::NEG_Z],
        [Vec3::X, Vec3::Z],
    ];
    for [right, up] in faces {
        let centre = right.cross(up) * half;
        push_face(&mut mesh, centre, [right, up], Vec2::splat(half), Vec2::ONE);
    }
    mesh
}

/// Appends one rectangle spanned by the orthonormal `axes` (`[right, up]`, facing
/// `right × up`) with the given half extents, and its two CCW triangles.
fn push_face(mesh: &mut Mesh, centre: Vec3, axes: [Vec3; 2], half: Vec2, uv_max: Vec2) {
    let [right, up] = axes;
    let normal = right.cross(up);
    let base = mesh.positions.len() as u32;
    let corners = [(-1.0, 1.0), (1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)];
    for (x, y) in corners {
        mesh.positions.push(centre + right * (x * half.x) + up * (y * half.y));
        mesh.normals.push(normal);
        mesh.uvs.push(Vec2::new((x + 1.0) * 0.5, (1.0 - y) * 0.5) * uv_max);
    }
    // Top-left, bottom-left, bottom-right; top-left, bottom-right, top-right.
    mesh.indices.extend([0, 2, 3, 0, 3, 1].map(|i| base + i));
}

/// The most segments (or rings) a scene file's sphere may have.
pub const MAX_SPHERE_SEGMENTS: u32 = 16384;

/// The most quads (segments × rings) a scene file's sphere may have: 2²² quads are about 8
/// million triangles and 200 MiB of vertex data; more is a typo, not a model.
pub const MAX_SPHERE_QUADS: u64 = 1 << 22;

/// A sphere of `radius` around the origin, tessellated into `segments` slices of longitude
/// (at least 3) and `rings` bands of latitude (at least 2).
///
/// u = longitude / 2π, growing eastwards (to the right seen from outside), with u = 0 at −Z
/// so the texture seam faces away from a camera on +Z; u = 0.5 faces +Z. The seam column is
/// duplicated so u runs the full 0..1 without wrapping back inside a triangle. v = 0 at the
/// north pole (+Y) and 1 at the south pole.
///
/// Why the poles are special: a pole is one point but a whole row of the texture. Instead of
/// a row of zero-area quads (whose uv derivatives are degenerate and give NaN tangents), each
/// slice ends in one triangle with its own pole vertex, placed at the middle of the slice's
/// u range so the triangle's uvs are not sheared.
pub fn uv_sphere(name: &str, radius: f32, segments: u32, rings: u32) -> Mesh {
    let segments = segments.max(3);
    let rings = rings.max(2);
    let mut mesh = Mesh { name: name.into(), ..Default::default() };
    let mut push = |dir: Vec3, uv: Vec2| {
        mesh.positions.push(dir * radius);
        mesh.normals.push(dir);
        mesh.uvs.push(uv);
    };
    for j in 0..segments {
        push(Vec3::Y, Vec2::new((j as f32 + 0.5) / segments as f32, 0.0));
    }
    for i in 1..rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..=segments {
            // The seam column reuses column 0's angle so the surface is exactly closed.
            let phi = TAU * (j % segments) as f32 / segments as f32;
            let dir = sphere_direction(theta, phi);
            push(dir, Vec2::new(j as f32 / segments as f32, i as f32 / rings as f32));
        }
    }
    for j in 0..segments {
        push(Vec3::NEG_Y, Vec2::new((j as f32 + 0.5) / segments as f32, 1.0));
    }
    mesh.indices = sphere_indices(segments, rings);
    mesh
}

/// Unit direction at polar angle `theta` from +Y and longitude `phi` from −Z, with `phi`
/// turning so that, seen from outside, it increases to the right.
fn sphere_direction(theta: f32, phi: f32) -> Vec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new(-st * sp, ct, -st * cp).normalize()
}

/// Triangle list for [`uv_sphere`]'s vertex layout: `segments` north-pole vertices, then
/// `rings − 1` latitude rows of `segments + 1` vertices, then `segments` south-pole vertices.
fn sphere_indices(segments: u32, rings: u32) -> Vec<u32> {
    let row = |i: u32, j: u32| segments + (i - 1) * (segments + 1) + j;
    let south = segments + (rings - 1) * (segments + 1);
    let mut indices = Vec::with_capacity((segments * (rings - 1) * 6) as usize);
    for j in 0..segments {
        indices.extend([j, row(1, j), row(1, j + 1)]);
        for i in 1..rings - 1 {
            let (tl, tr, bl, br) = (row(i, j), row(i, j + 1), row(i + 1, j), row(i + 1, j + 1));
            indices.extend([tl, bl, br, tl, br, tr]);
        }
        indices.extend([row(rings - 1, j), south + j, row(rings - 1, j + 1)]);
    }
    indices
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shading_normals_are_unit_length_and_borrowed_where_they_already_are() {
        let sphere = uv_sphere("s", 1.0, 16, 8);
        assert!(matches!(sphere.shading_normals(), std::borrow::Cow::Borrowed(_)), "a shape's normals are copied");
        // Lengths 3, 1e-3 and 0 alternating: the directions stay, the lengths go (the GPU
        // holds unit vectors), and the zero one takes its triangles' normal.
        let mut m = sphere.clone();
        for (i, n) in m.normals.iter_mut().enumerate() {
            *n *= [3.0, 1.0, 1e-3, 0.0][i % 4];
        }
        let fixed = m.shading_normals();
        for (i, (n, unit)) in fixed.iter().zip(&sphere.normals).enumerate() {
            assert!((n.length() - 1.0).abs() < 1e-6, "normal {i}: {n}");
            if i % 4 == 3 {
                // The zero one: the mean of its triangles' planes, a few degrees off the
                // sphere's (at a pole, one triangle's: about 12°).
                assert!(n.dot(*unit) > 0.97, "normal {i}: {n} against {unit}");
            } else {
                assert!((*n - *unit).abs().max_element() < 1e-6, "normal {i}: {n} against {unit}");
            }
        }
    }

    fn assert_unit_normals(mesh: &Mesh) {
        for n in &mesh.normals {
            assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} is not unit");
        }
    }

    /// Every triangle's geometric normal (from its CCW winding) agrees with its vertex normals.
    fn assert_ccw_outside(mesh: &Mesh) {
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
            let geometric = (b - a).cross(c - a);
            assert!(geometric.length() > 0.0, "degenerate triangle {tri:?}");
            for &i in tri {
                let n = mesh.normals[i as usize];
                assert!(geometric.dot(n) > 0.0, "triangle {tri:?} winds against {n}");
            }
        }
    }

    fn assert_uvs_within(mesh: &Mesh, max: Vec2) {
        for uv in &mesh.uvs {
            assert!(uv.cmpge(Vec2::ZERO).all() && uv.cmple(max).all(), "uv {uv} out of range");
        }
    }

    #[test]
    fn quad_layout() {
        let mesh = quad("q", 6.0, 4.0, Vec2::new(3.0, 2.0));
        mesh.validate().unwrap();
        assert_eq!((mesh.positions.len(), mesh.triangle_count()), (4, 2));
        assert!(mesh.normals.iter().all(|&n| n == Vec3::Z));
        assert_ccw_outside(&mesh);
        assert_uvs_within(&mesh, Vec2::new(3.0, 2.0));
        let at = |p: Vec3| mesh.uvs[mesh.positions.iter().position(|&q| q == p).unwrap()];
        assert_eq!(at(Vec3::new(-3.0, 2.0, 0.0)), Vec2::ZERO, "top-left is uv (0, 0)");
        assert_eq!(at(Vec3::new(3.0, -2.0, 0.0)), Vec2::new(3.0, 2.0), "bottom-right");
        assert_eq!(at(Vec3::new(3.0, 2.0, 0.0)), Vec2::new(3.0, 0.0), "u grows to the right");
    }

    #[test]
    fn cube_layout() {
        let mesh = cube("c", 2.0);
        mesh.validate().unwrap();
        assert_eq!((mesh.positions.len(), mesh.triangle_count()), (24, 12));
        assert_unit_normals(&mesh);
        assert_ccw_outside(&mesh);
        assert_uvs_within(&mesh, Vec2::ONE);
        assert_eq!(mesh.bounds(), (Vec3::splat(-1.0), Vec3::splat(1.0)));
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((p.dot(*n) - 1.0).abs() < 1e-6, "vertex {p} is not on its face {n}");
        }
    }

    #[test]
    fn sphere_layout() {
        let (segments, rings) = (16, 8);
        let mesh = uv_sphere("s", 2.0, segments, rings);
        mesh.validate().unwrap();
        let vertices = 2 * segments + (rings - 1) * (segments + 1);
        assert_eq!(mesh.positions.len(), vertices as usize);
        assert_eq!(mesh.triangle_count(), (2 * segments * (rings - 1)) as usize);
        assert_unit_normals(&mesh);
        assert_ccw_outside(&mesh);
        assert_uvs_within(&mesh, Vec2::ONE);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(p.abs_diff_eq(*n * 2.0, 1e-5), "normal {n} is not radial at {p}");
        }
    }

    #[test]
    fn sphere_uv_orientation() {
        let mesh = uv_sphere("s", 1.0, 16, 8);
        let at = |uv: Vec2| mesh.positions[mesh.uvs.iter().position(|&q| q == uv).unwrap()];
        assert!(at(Vec2::new(0.5, 0.5)).abs_diff_eq(Vec3::Z, 1e-6), "u = 0.5 faces +Z");
        assert!(at(Vec2::new(0.0, 0.5)).abs_diff_eq(Vec3::NEG_Z, 1e-6), "seam faces −Z");
        assert!(at(Vec2::new(1.0, 0.5)) == at(Vec2::new(0.0, 0.5)), "seam is closed");
        let east = at(Vec2::new(0.5 + 1.0 / 16.0, 0.5));
        assert!(east.x > 0.0, "seen from +Z, u grows to the right (+X)");
        let north = at(Vec2::new(0.5, 0.25));
        assert!(north.y > 0.0, "v grows downwards from the +Y pole");
    }

    #[test]
    fn sphere_clamps_tessellation() {
        let mesh = uv_sphere("s", 1.0, 0, 0);
        mesh.validate().unwrap();
        assert_ccw_outside(&mesh);
        assert_eq!(mesh.triangle_count(), 6);
    }
}
