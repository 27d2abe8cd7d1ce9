//! Per-vertex tangent frames, generated with MikkTSpace.
//!
//! # What a tangent frame is
//!
//! A tangent-space normal map stores, per texel, a direction relative to the *surface*, not
//! to the world: `x` points along the texture's right (increasing u), `y` along the texture's
//! up, `z` straight out of the surface. A flat texel is therefore always `(0, 0, 1)`, which is
//! why the same map works on a wall, a sphere or an animated character. To turn such a texel
//! into a world-space normal the shader needs, at every point, the three axes it was written
//! in: the tangent `T` (where +x of the map points on the surface), the bitangent `B` (where
//! +y points) and the normal `N`. That basis is the *tangent frame*; the shaded normal is
//! `normalize(n.x·T + n.y·B + n.z·N)`.
//!
//! We store only `T` and a sign per vertex, `tangent = (T, w)`, and rebuild
//! `B = w · cross(N, T)`. The sign is needed because a UV layout may be *mirrored*: where the
//! texture is flipped left-to-right on the surface, `cross(N, T)` points the wrong way and
//! `w = −1` turns it back.
//!
//! # Why MikkTSpace
//!
//! The frame is not unique: at a vertex shared by several triangles, each triangle suggests
//! its own `T`, and there are many reasonable ways to average, weight, orthogonalise and
//! split them. A normal map is only correct when it is *decoded with the same frame it was
//! baked with* — any mismatch shows up as faint seams and lighting that bends the wrong way.
//! MikkTSpace (Morten Mikkelsen, 2008) pins down one exact, order-independent algorithm.
//! Blender, xNormal, Substance and the glTF specification all use it, so maps baked by those
//! tools decode correctly here. `bevy_mikktspace` is a faithful Rust port.
//!
//! # Lamina's convention
//!
//! Lamina's uvs have v = 0 at the *top* of the image (how Vulkan addresses texture memory).
//! MikkTSpace, like the bakers, assumes an OpenGL-style v that grows *upwards*. We therefore
//! hand it `(u, 1 − v)`: its bitangent then points toward image-up (decreasing v), which is
//! the "green up" convention of Blender and xNormal normal maps. The frame delivered is:
//!
//! * `tangent.xyz` — unit, orthogonal to the vertex normal, along increasing u;
//! * `tangent.w` — ±1, so that `w · cross(N, T)` points toward decreasing v (image-up).
//!
//! # Why vertices get split
//!
//! MikkTSpace produces a tangent for every triangle *corner*. Corners that share a vertex
//! usually agree, but at a UV mirror seam the two sides disagree (opposite `T`, opposite
//! `w`) while the vertex's position, normal and uv are identical. A single vertex cannot
//! carry both, so [`Mesh::with_tangents`] duplicates such vertices: one copy per distinct
//! tangent, each corner pointing at the copy that holds *its* tangent.
//!
//! # Why big meshes are split into chunks, and why that changes nothing
//!
//! MikkTSpace is sequential, and slow on a million triangles. But the tangent of a corner
//! depends only on the triangles around its vertex (the vertex's 1-ring: welding, the groups
//! of consistently oriented neighbours, the averages, the fallback of degenerate triangles all
//! look no further), taken in the mesh's triangle order. So a big mesh is cut into chunks of
//! consecutive triangles; each chunk is run through MikkTSpace *with every triangle that
//! shares a (welded) vertex with it*, in the original order, on its own thread, and keeps the
//! tangents of its own triangles. Every corner sees exactly the 1-ring it would see in the
//! whole mesh, so the result is bit for bit the same — a test compares the two on meshes with
//! seams, mirrors and degenerate triangles.

use std::collections::HashMap;

use bevy_mikktspace::{Geometry, TangentSpace};
use glam::{Vec3, Vec4};

use super::Mesh;
use crate::Error;

impl Mesh {
    /// Returns the mesh with MikkTSpace tangents in [`Mesh::tangents`], splitting vertices
    /// whose corners received different tangents (see the module docs).
    ///
    /// Every original vertex keeps its index (so per-vertex data kept alongside the mesh
    /// stays aligned); split copies are appended at the end and only the corners that need
    /// a copy are re-pointed at it. Corners on
    /// degenerate triangles with no usable neighbour get an arbitrary unit tangent
    /// perpendicular to the normal (with `w = +1`), so the frame is always well-formed.
    ///
    /// Big meshes (at least [`CACHED_TRIANGLES`]) keep their result in the disk cache (see
    /// [`crate::default_cache_dir`]), keyed by their positions, normals, uvs and indices: a
    /// model loaded again skips MikkTSpace.
    pub fn with_tangents(self) -> crate::Result<Mesh> {
        self.validate()?;
        let cache = (self.triangle_count() >= CACHED_TRIANGLES)
            .then(crate::cache::default_cache_dir)
            .flatten()
            .map(|dir| dir.join("tangents").join(format!("{:016x}.mesh", tangent_key(&self))));
        if let Some(mesh) = cache.as_deref().and_then(|p| read_cached(p, &self.name)) {
            return Ok(mesh);
        }
        let tangents = corner_tangents(&self, CHUNK_TRIANGLES)?;
        let mesh = split_by_tangent(self, &tangents);
        if let Some(p) = &cache {
            write_cached(p, &mesh);
        }
        Ok(mesh)
    }
}

/// Meshes with at least this many triangles keep their tangent frames in the disk cache.
pub const CACHED_TRIANGLES: usize = 1 << 16;

/// The cache key of a mesh's tangent frames: everything MikkTSpace reads, and the code that
/// derives them.
fn tangent_key(mesh: &Mesh) -> u64 {
    let mut h = crate::cache::ContentHash::derived("tangents");
    h.add(bytemuck::cast_slice(&mesh.positions)).add(bytemuck::cast_slice(&mesh.normals));
    h.add(bytemuck::cast_slice(&mesh.uvs))
        .add(bytemuck::cast_slice(&mesh.uvs1))
        .add(bytemuck::cast_slice(&mesh.indices));
    h.finish()
}

/// Cache file: magic, the five counts, then positions, normals, uvs, uvs1, tangents and
/// indices as raw little-endian arrays.
const MESH_MAGIC: &[u8; 8] = b"LAMMESH1";

fn write_cached(path: &std::path::Path, m: &Mesh) {
    let counts = [m.positions.len(), m.uvs1.len(), m.tangents.len(), m.indices.len()].map(|c| c as u64);
    let mut bytes = MESH_MAGIC.to_vec();
    bytes.extend_from_slice(bytemuck::cast_slice(&counts));
    for part in [
        bytemuck::cast_slice::<_, u8>(&m.positions),
        bytemuck::cast_slice(&m.normals),
        bytemuck::cast_slice(&m.uvs),
        bytemuck::cast_slice(&m.uvs1),
        bytemuck::cast_slice(&m.tangents),
        bytemuck::cast_slice(&m.indices),
    ] {
        bytes.extend_from_slice(part);
    }
    crate::cache::write_atomic(path, &bytes);
}

/// The cached mesh at `path`, or `None` for any file that is missing or not exactly what
/// [`write_cached`] writes.
fn read_cached(path: &std::path::Path, name: &str) -> Option<Mesh> {
    let bytes = std::fs::read(path).ok()?;
    let rest = bytes.strip_prefix(MESH_MAGIC.as_slice())?;
    let counts: Vec<usize> = (0..4)
        .map(|i| Some(u64::from_le_bytes(rest.get(8 * i..8 * i + 8)?.try_into().ok()?) as usize))
        .collect::<Option<_>>()?;
    let (n, n1, nt, ni) = (counts[0], counts[1], counts[2], counts[3]);
    let sizes = [n * 12, n * 12, n * 8, n1 * 8, nt * 16, ni * 4];
    let mut data = rest.get(32..)?;
    if data.len() != sizes.iter().sum::<usize>() {
        return None;
    }
    let mut take = |len: usize| {
        let (a, b) = data.split_at(len);
        data = b;
        a
    };
    let mesh = Mesh {
        name: name.to_string(),
        positions: bytemuck::pod_collect_to_vec(take(sizes[0])),
        normals: bytemuck::pod_collect_to_vec(take(sizes[1])),
        uvs: bytemuck::pod_collect_to_vec(take(sizes[2])),
        uvs1: bytemuck::pod_collect_to_vec(take(sizes[3])),
        tangents: bytemuck::pod_collect_to_vec(take(sizes[4])),
        indices: bytemuck::pod_collect_to_vec(take(sizes[5])),
    };
    mesh.validate().ok()?;
    (mesh.tangents.len() == n).then_some(mesh)
}

/// Triangles per chunk of a big mesh (see the module docs); smaller meshes run whole.
const CHUNK_TRIANGLES: usize = 1 << 15;

/// MikkTSpace's tangent of every corner (`3 · triangle + vertex`), whole or by chunks of
/// `chunk` triangles.
fn corner_tangents(mesh: &Mesh, chunk: usize) -> crate::Result<Vec<Vec4>> {
    let triangles = mesh.indices.len() / 3;
    if triangles <= 2 * chunk || rayon::current_num_threads() < 2 {
        let all: Vec<u32> = (0..triangles as u32).collect();
        return mikktspace(mesh, &all);
    }
    let weld = welded_vertices(mesh);
    let around = triangles_around(mesh, &weld);
    let chunks: Vec<std::ops::Range<usize>> =
        (0..triangles).step_by(chunk).map(|start| start..(start + chunk).min(triangles)).collect();
    use rayon::prelude::*;
    let parts: Vec<crate::Result<Vec<Vec4>>> = chunks
        .par_iter()
        .map(|r| {
            // The chunk and its 1-ring halo, in the mesh's triangle order.
            let mut set: Vec<u32> = r.clone().map(|t| t as u32).collect();
            for t in r.clone() {
                for &v in &mesh.indices[3 * t..3 * t + 3] {
                    set.extend_from_slice(&around[weld[v as usize] as usize]);
                }
            }
            set.sort_unstable();
            set.dedup();
            let tangents = mikktspace(mesh, &set)?;
            let own = set.iter().position(|&t| t as usize == r.start).expect("the chunk is in its own set");
            Ok(tangents[3 * own..3 * (own + r.len())].to_vec())
        })
        .collect();
    let mut out = Vec::with_capacity(mesh.indices.len());
    for p in parts {
        out.extend(p?);
    }
    Ok(out)
}

/// MikkTSpace over the triangles `tris` of `mesh` (in that order): one tangent per corner.
fn mikktspace(mesh: &Mesh, tris: &[u32]) -> crate::Result<Vec<Vec4>> {
    let mut corners = Corners { mesh, tris, tangents: vec![Vec4::ZERO; tris.len() * 3] };
    bevy_mikktspace::generate_tangents(&mut corners)
        .map_err(|e| Error::invalid("mesh", format!("`{}`: MikkTSpace failed: {e:?}", mesh.name)))?;
    Ok(corners.tangents)
}

/// For every vertex, a number shared by exactly the vertices MikkTSpace welds with it: equal
/// position, normal and (flipped) uv, compared as MikkTSpace compares them (`-0 == +0`).
fn welded_vertices(mesh: &Mesh) -> Vec<u32> {
    let key = |i: usize| {
        let uv = mesh.uvs[i];
        let fields = [mesh.positions[i].to_array(), mesh.normals[i].to_array(), [uv.x, 1.0 - uv.y, 0.0]];
        fields.map(|f| f.map(|x| (x + 0.0).to_bits()))
    };
    let mut ids: HashMap<[[u32; 3]; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    (0..mesh.positions.len())
        .map(|i| {
            let next = ids.len() as u32;
            *ids.entry(key(i)).or_insert(next)
        })
        .collect()
}

/// For every welded vertex, the triangles that use it, in order.
fn triangles_around(mesh: &Mesh, weld: &[u32]) -> Vec<Vec<u32>> {
    let welded = weld.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut around = vec![Vec::new(); welded];
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        for &v in tri {
            let list = &mut around[weld[v as usize] as usize];
            if list.last() != Some(&(t as u32)) {
                list.push(t as u32);
            }
        }
    }
    around
}

/// The view of (part of) a mesh MikkTSpace reads from and writes to: one face per triangle of
/// `tris`, and one output tangent per corner (`3 · face + vert`).
struct Corners<'a> {
    mesh: &'a Mesh,
    tris: &'a [u32],
    tangents: Vec<Vec4>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices[self.tris[face] as usize * 3 + vert] as usize
    }
}

impl Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.tris.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.vertex(face, vert)].to_array()
    }

    /// Flipped to v-up, so MikkTSpace's bitangent points toward image-up (module docs).
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let uv = self.mesh.uvs[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }

    fn set_tangent(&mut self, tangent_space: Option<TangentSpace>, face: usize, vert: usize) {
        let normal = self.mesh.normals[self.vertex(face, vert)];
        self.tangents[face * 3 + vert] = frame(tangent_space, normal);
    }
}

/// Turns MikkTSpace's answer into the stored `(T, w)`.
///
/// The tangent is re-orthogonalised against the (normalised) vertex normal: MikkTSpace
/// already projects it, but it trusts the normal to be unit, and the shader's
/// `B = w · cross(N, T)` is only a unit vector when `T ⟂ N` exactly.
fn frame(tangent_space: Option<TangentSpace>, normal: Vec3) -> Vec4 {
    let n = normal.normalize_or(Vec3::Z);
    if let Some(ts) = tangent_space {
        let [x, y, z, w] = ts.tangent_encoded();
        let t = Vec3::new(x, y, z);
        let t = (t - n * n.dot(t)).normalize_or_zero();
        if t != Vec3::ZERO {
            return t.extend(if w < 0.0 { -1.0 } else { 1.0 });
        }
    }
    fallback(normal)
}

/// Any valid frame for a vertex MikkTSpace could not give one: the normal map then still
/// decodes to *some* plausible normal instead of NaN.
fn fallback(normal: Vec3) -> Vec4 {
    normal.normalize_or(Vec3::Z).any_orthonormal_vector().extend(1.0)
}

/// Exact identity of a tangent, for deciding whether two corners may share a vertex.
fn bits(t: Vec4) -> [u32; 4] {
    t.to_array().map(f32::to_bits)
}

/// Stores one tangent per vertex, duplicating a vertex for every further distinct tangent
/// its corners received and re-pointing those corners at the copy.
fn split_by_tangent(mut mesh: Mesh, corner_tangents: &[Vec4]) -> Mesh {
    let mut tangents: Vec<Option<Vec4>> = vec![None; mesh.positions.len()];
    let mut copies: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    for (corner, &t) in corner_tangents.iter().enumerate() {
        let v = mesh.indices[corner];
        match tangents[v as usize] {
            None => tangents[v as usize] = Some(t),
            Some(first) if bits(first) == bits(t) => {}
            Some(_) => {
                let copy = *copies.entry((v, bits(t))).or_insert_with(|| {
                    tangents.push(Some(t));
                    duplicate_vertex(&mut mesh, v as usize)
                });
                mesh.indices[corner] = copy;
            }
        }
    }
    let normals = &mesh.normals;
    let tangents = tangents.iter().zip(normals).map(|(t, &n)| t.unwrap_or_else(|| fallback(n)));
    mesh.tangents = tangents.collect();
    mesh
}

/// Appends a copy of vertex `v`'s position, normal and uv; returns the copy's index.
fn duplicate_vertex(mesh: &mut Mesh, v: usize) -> u32 {
    let copy = mesh.positions.len() as u32;
    mesh.positions.push(mesh.positions[v]);
    mesh.normals.push(mesh.normals[v]);
    mesh.uvs.push(mesh.uvs[v]);
    if !mesh.uvs1.is_empty() {
        mesh.uvs1.push(mesh.uvs1[v]);
    }
    copy
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3, Vec4Swizzles};

    use super::*;

    #[test]
    fn split_vertices_keep_their_second_uv_set() {
        // The mirrored grid splits its middle column; uv set 1 must follow the split.
        let mut mesh = strip(&[-1.0, 0.0, 1.0], &[0.0, 1.0, 0.0]);
        mesh.uvs1 = mesh.positions.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        let n = mesh.positions.len();
        let out = mesh.with_tangents().unwrap();
        assert!(out.positions.len() > n, "the mirror seam must split vertices");
        assert_eq!(out.uvs1.len(), out.positions.len());
        for (p, uv1) in out.positions.iter().zip(&out.uvs1) {
            assert_eq!(*uv1, Vec2::new(p.x, p.y));
        }
    }

    /// A 2-row grid in the XY plane facing +Z: column `i` at `x = xs[i]` with `u = us[i]`,
    /// the top row at y = +1 with v = 0 and the bottom row at y = −1 with v = 1, so uv
    /// (0, 0) is the top-left as seen from +Z. Triangles are CCW seen from +Z.
    fn strip(xs: &[f32], us: &[f32]) -> Mesh {
        let mut mesh = Mesh { name: "strip".into(), ..Default::default() };
        for (y, v) in [(1.0, 0.0), (-1.0, 1.0)] {
            for (&x, &u) in xs.iter().zip(us) {
                mesh.positions.push(Vec3::new(x, y, 0.0));
                mesh.normals.push(Vec3::Z);
                mesh.uvs.push(Vec2::new(u, v));
            }
        }
        let n = xs.len() as u32;
        for i in 0..n - 1 {
            let (tl, tr, bl, br) = (i, i + 1, n + i, n + i + 1);
            mesh.indices.extend([tl, bl, br, tl, br, tr]);
        }
        mesh
    }

    fn bitangent(t: Vec4, n: Vec3) -> Vec3 {
        t.w * n.cross(t.xyz())
    }

    fn assert_frames_well_formed(mesh: &Mesh) {
        assert_eq!(mesh.tangents.len(), mesh.positions.len());
        for (t, n) in mesh.tangents.iter().zip(&mesh.normals) {
            assert!((t.xyz().length() - 1.0).abs() < 1e-5, "tangent {t} is not unit");
            assert!(t.xyz().dot(n.normalize()).abs() < 1e-5, "tangent {t} not ⟂ normal {n}");
            assert!(t.w == 1.0 || t.w == -1.0, "handedness {} is not ±1", t.w);
        }
    }

    #[test]
    fn flat_quad_tangent_is_plus_u_and_bitangent_is_image_up() {
        let mesh = strip(&[-1.0, 1.0], &[0.0, 1.0]).with_tangents().unwrap();
        assert_eq!(mesh.positions.len(), 4, "no split expected");
        assert_frames_well_formed(&mesh);
        for (t, n) in mesh.tangents.iter().zip(&mesh.normals) {
            assert!(t.xyz().abs_diff_eq(Vec3::X, 1e-5), "T = {t}");
            assert!(bitangent(*t, *n).abs_diff_eq(Vec3::Y, 1e-5), "B points to image-up");
        }
    }

    #[test]
    fn mirrored_half_flips_tangent_and_splits_the_seam() {
        let mesh = strip(&[-1.0, 0.0, 1.0], &[0.0, 1.0, 0.0]).with_tangents().unwrap();
        assert_eq!(mesh.positions.len(), 8, "both seam vertices are split once");
        assert_frames_well_formed(&mesh);
        for tri in mesh.indices.chunks(3) {
            let centre: f32 = tri.iter().map(|&i| mesh.positions[i as usize].x).sum();
            let expected_t = if centre > 0.0 { -Vec3::X } else { Vec3::X };
            for &i in tri {
                let (t, n) = (mesh.tangents[i as usize], mesh.normals[i as usize]);
                assert!(t.xyz().abs_diff_eq(expected_t, 1e-5), "corner {i}: T = {t}");
                assert!(bitangent(t, n).abs_diff_eq(Vec3::Y, 1e-5), "corner {i}: B not up");
            }
        }
    }

    #[test]
    fn sphere_frames_are_unit_and_orthogonal() {
        let mesh = crate::scene::shapes::uv_sphere("s", 1.5, 16, 8).with_tangents().unwrap();
        mesh.validate().unwrap();
        assert_frames_well_formed(&mesh);
        // Away from the poles: T points east (increasing u), B north (image-up), unmirrored.
        for ((p, n), t) in mesh.positions.iter().zip(&mesh.normals).zip(&mesh.tangents) {
            if n.y.abs() < 0.9 {
                let east = Vec3::Y.cross(*n).normalize();
                assert!(t.xyz().dot(east) > 0.99, "T = {t} at {p}");
                assert_eq!(t.w, 1.0, "mirrored frame at {p}");
                assert!(bitangent(*t, *n).y > 0.0, "B not north at {p}");
            }
        }
    }

    #[test]
    fn cube_faces_have_unmirrored_frames_along_u() {
        let mesh = crate::scene::shapes::cube("c", 1.0).with_tangents().unwrap();
        assert_eq!(mesh.positions.len(), 24, "no split expected");
        assert_frames_well_formed(&mesh);
        assert!(mesh.tangents.iter().all(|t| t.w == 1.0));
    }

    #[test]
    fn degenerate_uvs_still_get_a_valid_frame() {
        let mut mesh = strip(&[-1.0, 1.0], &[0.0, 1.0]);
        mesh.uvs.iter_mut().for_each(|uv| *uv = Vec2::splat(0.5));
        let mesh = mesh.with_tangents().unwrap();
        assert_frames_well_formed(&mesh);
    }

    /// Chunked MikkTSpace gives every corner the tangent the whole mesh gives it, bit for bit:
    /// on a sphere (seams, poles), a bumpy displaced sphere, a mirrored strip and a mesh with
    /// degenerate triangles, with chunks small enough to cut each into many pieces.
    #[test]
    fn chunked_tangents_are_exactly_the_whole_mesh_tangents() {
        let sphere = crate::scene::shapes::uv_sphere("s", 1.0, 48, 24);
        let mut bumpy = sphere.clone();
        for (i, p) in bumpy.positions.iter_mut().enumerate() {
            *p *= 1.0 + 0.05 * ((i * 7919) % 13) as f32 / 13.0;
        }
        let mut mirrored = strip(&[-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0], &[0.0, 0.5, 1.0, 0.5, 0.0, 0.5, 1.0]);
        mirrored.indices.extend_from_slice(&mirrored.indices.clone());
        let mut degenerate = sphere.clone();
        degenerate.indices.extend([0, 0, 1, 5, 5, 5, 2, 3, 2]);
        for (name, mesh, chunk) in
            [("sphere", sphere, 97), ("bumpy", bumpy, 61), ("mirrored", mirrored, 3), ("degenerate", degenerate, 50)]
        {
            let whole = {
                let all: Vec<u32> = (0..mesh.indices.len() as u32 / 3).collect();
                mikktspace(&mesh, &all).unwrap()
            };
            let chunked = corner_tangents(&mesh, chunk).unwrap();
            assert_eq!(whole.len(), chunked.len());
            let differ = whole.iter().zip(&chunked).filter(|(a, b)| bits(**a) != bits(**b)).count();
            assert_eq!(differ, 0, "{name}: {differ} corners differ");
        }
    }

    #[test]
    fn cached_tangent_frames_read_back_exactly_and_a_bad_file_is_a_miss() {
        let mesh = crate::scene::shapes::uv_sphere("s", 1.0, 32, 16).with_tangents().unwrap();
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/tmp-tangent-cache");
        let path = dir.join("m.mesh");
        write_cached(&path, &mesh);
        let back = read_cached(&path, "s").expect("a fresh entry reads back");
        assert_eq!(back.positions, mesh.positions);
        assert_eq!(back.tangents, mesh.tangents);
        assert_eq!(back.indices, mesh.indices);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
        assert!(read_cached(&path, "s").is_none(), "truncated");
        std::fs::write(&path, b"LAMMESH1 and then garbage").unwrap();
        assert!(read_cached(&path, "s").is_none(), "garbage");
        let mut other = mesh.clone();
        other.positions[0].x += 1.0;
        assert_ne!(tangent_key(&mesh), tangent_key(&other), "the key sees the positions");
    }

    #[test]
    fn invalid_mesh_is_rejected() {
        let mut mesh = strip(&[-1.0, 1.0], &[0.0, 1.0]);
        mesh.indices.extend([0, 1, 99]);
        assert!(mesh.with_tangents().is_err());
    }
}
