//! Baking: the tool half of the lecture's "4 million triangles → 500 plus a normal map".
//!
//! A dense mesh carries detail no real-time budget can draw; a light mesh can carry the same
//! detail in maps. [`bake_maps`] measures the dense surface from the light one: for every
//! texel of the light mesh's uv layout it finds the surface point and its interpolated normal,
//! casts a ray from just outside ([`BakeOptions::cage`]) back along that normal, and records
//! what it meets on the dense mesh:
//!
//! * the dense normal, in the light mesh's **tangent space** (the `norm` map) and in object
//!   space;
//! * the signed distance between the two surfaces along the normal (a height map, for bump
//!   and parallax);
//! * the dense surface's **ambient occlusion**, from cosine-weighted rays (the ambient map).
//!
//! # The tangent frame is the renderer's, exactly
//!
//! A tangent-space map is only right when it is decoded with the frame it was baked in. The
//! fragment shader decodes, per pixel, with the interpolated vertex normal `N` and tangent `T`
//! *as interpolated* (MikkTSpace's convention: neither normalised nor re-orthogonalised),
//! `B = w · cross(N, T)`, and normalises only the result:
//! `n = normalize(x·T + y·B + z·N)`. The baker takes the same `N`, `T` and `w` at the texel
//! and inverts that map exactly: `(x, y, z) = normalize([T B N]⁻¹ · n_dense)`. So decoding
//! gives back the dense normal up to quantisation, wherever the frame is not degenerate, even
//! where `T` is not perpendicular to `N`. [`tangent_map_error`] checks this on the map as
//! written (and so catches a bake of the wrong handedness).
//!
//! [`bake_to_dir`] is the whole tool (`lamina bake`): simplification ([`simplify`]), an atlas
//! when the light mesh has no uvs ([`atlas`]), the OBJ and MTL, the bake, the maps, and the
//! checks; [`demo`] runs the lecture's comparison on a dense mesh made in code ([`dense`]).

pub mod atlas;
pub mod demo;
pub mod dense;
mod output;
pub mod simplify;

use glam::{DMat3, DVec3, Vec3};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::reference::bvh::{Bvh, Triangles, intersect_triangle};
use crate::scene::Mesh;
use crate::{Error, Result};

pub use output::{BakeJob, BakeOutput, Bits, RoundTrip, bake_to_dir};

/// How to bake.
#[derive(Clone, Debug)]
pub struct BakeOptions {
    /// Width and height of the maps, texels.
    pub resolution: u32,
    /// How far outside the light surface the rays start, and so how far the dense surface may
    /// lie from it on either side; `None`: 1.5 × the largest distance of the dense mesh's
    /// vertices from the light mesh (see [`auto_cage`]). At most [`MAX_CAGE_SPANS`] times the
    /// extent of both meshes' bounds.
    pub cage: Option<f64>,
    /// Ambient-occlusion rays per texel (0: no AO, the map is white).
    pub ao_rays: u32,
    /// How far an occluder counts; `None`: a tenth of the dense mesh's bounding-box diagonal.
    pub ao_distance: Option<f64>,
    /// Texels of padding around each chart of a generated atlas.
    pub padding: u32,
    /// Show a progress bar on a terminal.
    pub progress: bool,
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self { resolution: 1024, cage: None, ao_rays: 32, ao_distance: None, padding: 4, progress: true }
    }
}

/// The baked maps, `size`² texels each, row 0 at v = 0; every texel filled (texels no
/// triangle covers take the value of the nearest covered one, so filtering and mips never
/// reach the background).
#[derive(Clone, Debug)]
pub struct BakedMaps {
    /// Width and height.
    pub size: u32,
    /// Unit tangent-space normals (x along T, y along B, z along N).
    pub tangent_normal: Vec<Vec3>,
    /// Unit object-space normals of the dense surface.
    pub object_normal: Vec<Vec3>,
    /// Signed distance from the light surface to the dense one along the light normal
    /// (positive outward), object units.
    pub height: Vec<f32>,
    /// Ambient occlusion: the unoccluded fraction of the cosine-weighted hemisphere, 0..1.
    pub ao: Vec<f32>,
    /// Texels some triangle covers (or whose bilinear footprint touches one).
    pub covered: Vec<bool>,
    /// What each covered texel measured.
    pub samples: Vec<TexelSample>,
}

/// One covered texel of a bake.
#[derive(Clone, Copy, Debug)]
pub struct TexelSample {
    /// Its index, `y · size + x`.
    pub texel: u32,
    /// The light mesh's triangle it lies on.
    pub triangle: u32,
    /// Barycentric coordinates on that triangle (of its corners 0, 1, 2).
    pub barycentric: DVec3,
    /// The point on the light surface.
    pub surface: DVec3,
    /// Where the ray met the dense surface, if it did.
    pub hit: Option<DVec3>,
}

/// What a bake measured about itself.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BakeReport {
    /// Covered texels.
    pub texels: usize,
    /// Covered texels whose ray met no dense triangle within the cage (their normal is the
    /// light mesh's own, their height 0).
    pub misses: usize,
    /// Texels two triangles of the layout cover: the uvs overlap there.
    pub overlapping_texels: usize,
    /// The cage distance used.
    pub cage: f64,
    /// The AO distance used.
    pub ao_distance: f64,
    /// AO rays per texel.
    pub ao_rays: u32,
    /// The largest |height|, object units: the height map's 0 and 1 stand for ∓ this.
    pub height_range: f64,
    /// Wall time of the ray casting, ms.
    pub ms: f64,
}

/// A mesh as bare triangles for the hierarchy.
struct Indexed {
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

impl Triangles for Indexed {
    fn count(&self) -> usize {
        self.triangles.len()
    }
    fn corners(&self, i: usize) -> [DVec3; 3] {
        self.triangles[i].map(|v| self.positions[v as usize])
    }
}

/// The dense mesh, ready for rays.
pub(crate) struct Surface {
    tris: Indexed,
    normals: Vec<DVec3>,
    bvh: Bvh,
}

impl Surface {
    pub(crate) fn new(mesh: &Mesh) -> Surface {
        let tris = Indexed {
            positions: mesh.positions.iter().map(|p| p.as_dvec3()).collect(),
            triangles: mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        };
        let bvh = Bvh::build(&tris);
        let normals = mesh.shading_normals().iter().map(|n| n.as_dvec3()).collect();
        Surface { tris, normals, bvh }
    }

    /// The first front face along the ray within `t_max`: (triangle, barycentrics, distance).
    fn first_hit(&self, origin: DVec3, dir: DVec3, t_max: f64) -> Option<(usize, DVec3, f64)> {
        let mut best = None;
        self.bvh.walk(origin, dir, t_max, |i, t_max| {
            if let Some(h) = intersect_triangle(self.tris.corners(i), i, origin, dir, 0.0, false) {
                if h.t <= *t_max {
                    *t_max = h.t;
                    best = Some((i, DVec3::new(1.0 - h.b1 - h.b2, h.b1, h.b2), h.t));
                }
            }
            false
        });
        best
    }

    /// Whether any triangle, from either side, lies along the ray within `(0, t_max)`.
    fn occluded(&self, origin: DVec3, dir: DVec3, t_max: f64) -> bool {
        let mut hit = false;
        self.bvh.walk(origin, dir, t_max, |i, t_max| {
            hit = intersect_triangle(self.tris.corners(i), i, origin, dir, 0.0, true).is_some_and(|h| h.t < *t_max);
            hit
        });
        hit
    }

    fn point(&self, tri: usize, b: DVec3) -> DVec3 {
        let [p0, p1, p2] = self.tris.corners(tri);
        p0 * b.x + p1 * b.y + p2 * b.z
    }

    fn normal(&self, tri: usize, b: DVec3) -> DVec3 {
        let [i0, i1, i2] = self.tris.triangles[tri].map(|v| v as usize);
        let n = self.normals[i0] * b.x + self.normals[i1] * b.y + self.normals[i2] * b.z;
        n.try_normalize().unwrap_or_else(|| self.face_normal(tri))
    }

    fn face_normal(&self, tri: usize) -> DVec3 {
        let [a, b, c] = self.tris.corners(tri);
        (b - a).cross(c - a).try_normalize().unwrap_or(DVec3::Z)
    }
}

/// The tangent frame the fragment shader decodes with at barycentrics `b` of triangle `tri`:
/// `T` and `N` interpolated and *not* normalised, `B = w · cross(N, T)` with `w` interpolated
/// too (see the module docs). `mesh` must have tangents. Each vertex's normal and tangent
/// are unit length first, as the GPU's vertex streams hold them (`Mesh::shading_normals`).
pub fn shader_frame(mesh: &Mesh, tri: usize, b: DVec3) -> DMat3 {
    let corners = [0, 1, 2].map(|k| mesh.indices[3 * tri + k] as usize);
    let lerp = |f: &dyn Fn(usize) -> glam::DVec4| f(corners[0]) * b.x + f(corners[1]) * b.y + f(corners[2]) * b.z;
    let n = lerp(&|v| mesh.normals[v].as_dvec3().normalize_or_zero().extend(0.0)).truncate();
    let t4 = lerp(&|v| {
        let t = mesh.tangents[v].as_dvec4();
        t.truncate().normalize_or_zero().extend(t.w)
    });
    let t = t4.truncate();
    DMat3::from_cols(t, t4.w * n.cross(t), n)
}

/// `mesh` with its tangent frames: borrowed when it has them, else with MikkTSpace's (as the
/// loader gives a normal-mapped mesh; the triangle order, and so every [`TexelSample`], stays).
fn with_frame(mesh: &Mesh) -> Result<std::borrow::Cow<'_, Mesh>> {
    if mesh.tangents.is_empty() {
        Ok(std::borrow::Cow::Owned(mesh.clone().with_tangents()?))
    } else {
        Ok(std::borrow::Cow::Borrowed(mesh))
    }
}

/// Decodes a tangent-space vector as the fragment shader does: `normalize(x·T + y·B + z·N)`.
pub fn decode_tangent_space(frame: DMat3, ts: DVec3) -> DVec3 {
    (frame * ts).try_normalize().unwrap_or(frame.z_axis.normalize_or_zero())
}

/// The tangent-space vector that [`decode_tangent_space`] turns into `n`: the exact inverse
/// of the frame, normalised (a positive scale does not change what decoding gives). A
/// degenerate frame (no area) gives the flat `(0, 0, 1)`.
pub fn encode_tangent_space(frame: DMat3, n: DVec3) -> DVec3 {
    let det = frame.determinant();
    let scale = frame.x_axis.length() * frame.y_axis.length() * frame.z_axis.length();
    if det.is_nan() || det.abs() <= 1e-9 * scale {
        return DVec3::Z;
    }
    (frame.inverse() * n).try_normalize().unwrap_or(DVec3::Z)
}

/// The largest cage distance, in extents of the two meshes' bounds together. A ray starts
/// that far out along the light surface's normal and is intersected in f64, whose step at
/// that distance is the finest detail it resolves: 100 extents keep it 10⁻¹⁴ of the extent,
/// and farther out nothing more is hit (every surface lies within one extent).
pub const MAX_CAGE_SPANS: f64 = 100.0;

/// The cage [`BakeOptions::cage`] defaults to: 1.5 × the largest distance from a dense vertex
/// (up to 20,000 of them, evenly spread through the vertex list) to the light surface, plus
/// 10⁻³ of the dense mesh's diagonal (so a light mesh baked against itself still has room).
pub fn auto_cage(high: &Mesh, low: &Mesh) -> f64 {
    let (lo, hi) = high.bounds();
    let diagonal = (hi - lo).as_dvec3().length();
    let low_tris: Vec<[DVec3; 3]> =
        low.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]].map(|i| low.positions[i as usize].as_dvec3())).collect();
    let samples = (20_000_000 / low_tris.len().max(1)).clamp(1_000, 20_000).min(high.positions.len());
    let stride = (high.positions.len() / samples.max(1)).max(1);
    let farthest = high
        .positions
        .par_iter()
        .step_by(stride)
        .map(|p| {
            let p = p.as_dvec3();
            low_tris.iter().map(|t| closest_point_on_triangle(p, *t).distance_squared(p)).fold(f64::INFINITY, f64::min)
        })
        .reduce(|| 0.0, f64::max)
        .sqrt();
    1.5 * farthest + 1e-3 * diagonal
}

/// The point of triangle `t` nearest to `p` (Ericson, *Real-Time Collision Detection* 5.1.5).
fn closest_point_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Which triangle a texel belongs to, at which barycentrics; `distance` in texels from the
/// triangle (0 inside).
#[derive(Clone, Copy)]
struct Claim {
    triangle: u32,
    barycentric: DVec3,
    distance: f64,
}

/// Rasterises the light mesh's uv layout: every texel whose centre lies in a triangle, and
/// every texel within one texel of one (the bilinear footprint of a chart's edge), which
/// takes the nearest point of the nearest triangle. Returns the claims and the count of
/// texels inside two triangles.
fn rasterize(low: &Mesh, size: u32) -> (Vec<Option<Claim>>, usize) {
    let s = size as f64;
    let mut claims: Vec<Option<Claim>> = vec![None; (size * size) as usize];
    let mut overlapping = 0;
    for (t, tri) in low.indices.chunks_exact(3).enumerate() {
        let q = [tri[0], tri[1], tri[2]].map(|i| low.uvs[i as usize].as_dvec2() * s);
        let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
        if area.abs() < 1e-12 {
            continue;
        }
        let lo = q[0].min(q[1]).min(q[2]) - 1.5;
        let hi = q[0].max(q[1]).max(q[2]) + 1.5;
        let (x0, y0) = (lo.x.floor().max(0.0) as u32, lo.y.floor().max(0.0) as u32);
        let (x1, y1) = (hi.x.ceil().min(s) as u32, hi.y.ceil().min(s) as u32);
        for y in y0..y1 {
            for x in x0..x1 {
                let c = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let b = DVec3::new(
                    (q[1] - c).perp_dot(q[2] - c) / area,
                    (q[2] - c).perp_dot(q[0] - c) / area,
                    (q[0] - c).perp_dot(q[1] - c) / area,
                );
                let (barycentric, distance) = if b.min_element() >= 0.0 {
                    (b, 0.0)
                } else {
                    // The nearest point on the triangle's edges.
                    let mut best = (DVec3::ZERO, f64::INFINITY);
                    for k in 0..3 {
                        let (a, e) = (q[k], q[(k + 1) % 3] - q[k]);
                        let u = ((c - a).dot(e) / e.length_squared()).clamp(0.0, 1.0);
                        let d = (a + e * u).distance(c);
                        if d < best.1 {
                            let mut bb = DVec3::ZERO;
                            bb[k] = 1.0 - u;
                            bb[(k + 1) % 3] = u;
                            best = (bb, d);
                        }
                    }
                    // A hair inside, so that the ray does not pass exactly through an edge
                    // or a vertex, between the triangles there.
                    (best.0 * (1.0 - 1e-6) + DVec3::splat(1e-6 / 3.0), best.1)
                };
                if distance > 1.0 {
                    continue;
                }
                let slot = &mut claims[(y * size + x) as usize];
                match slot {
                    Some(old) if old.distance == 0.0 && distance == 0.0 => {
                        if old.barycentric.min_element() > 1e-6 && b.min_element() > 1e-6 {
                            overlapping += 1;
                        }
                    }
                    Some(old) if old.distance <= distance => {}
                    _ => *slot = Some(Claim { triangle: t as u32, barycentric, distance }),
                }
            }
        }
    }
    (claims, overlapping)
}

/// Bakes `high` onto `low`'s uv layout (see the module docs). `low` needs uvs in [0, 1]
/// without overlaps (overlaps are counted in the report) and is given MikkTSpace tangents when
/// it has none; `high` and `low` share one object space.
pub fn bake_maps(high: &Mesh, low: &Mesh, opts: &BakeOptions) -> Result<(BakedMaps, BakeReport)> {
    high.validate()?;
    low.validate()?;
    if !(16..=16384).contains(&opts.resolution) {
        return Err(Error::invalid("bake", format!("resolution {} is outside 16..=16384", opts.resolution)));
    }
    let low = &*with_frame(low)?;
    let t0 = std::time::Instant::now();
    let (lo, hi) = high.bounds();
    let diagonal = (hi - lo).as_dvec3().length();
    // Both meshes' bounds: no ray needs to start farther out than their diagonal.
    let (low_lo, low_hi) = low.bounds();
    let span = (hi.max(low_hi) - lo.min(low_lo)).as_dvec3().length();
    let cage = match opts.cage {
        Some(c) if c.is_finite() && c > 0.0 && c <= MAX_CAGE_SPANS * span => c,
        Some(c) if c.is_finite() && c > 0.0 => {
            return Err(Error::invalid(
                "bake",
                format!(
                    "the cage distance {c:e} is more than {MAX_CAGE_SPANS} times the meshes' extent ({span:.4}): \
                     rays from that far out would resolve the surfaces only to {:.3e}",
                    c * f64::EPSILON
                ),
            ));
        }
        Some(c) => return Err(Error::invalid("bake", format!("the cage distance must be positive, not {c}"))),
        None => auto_cage(high, low),
    };
    let ao_distance = opts.ao_distance.unwrap_or(0.1 * diagonal);
    if !(ao_distance.is_finite() && ao_distance > 0.0) {
        return Err(Error::invalid("bake", format!("the AO distance must be positive, not {ao_distance}")));
    }
    let surface = Surface::new(high);
    let size = opts.resolution;
    let (claims, overlapping_texels) = rasterize(low, size);
    let covered: Vec<(u32, Claim)> = claims.iter().enumerate().filter_map(|(i, c)| c.map(|c| (i as u32, c))).collect();
    if covered.is_empty() {
        return Err(Error::input(
            &low.name,
            format!(
                "its uvs cover no texel of the {size}x{size} map (every triangle has no area in uv, or \
                 lies outside [0, 1]²); --atlas lays out new uvs from its triangles"
            ),
        ));
    }
    let bar = if opts.progress { ProgressBar::new(covered.len() as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("baking {bar:40} {percent:>3}% {pos}/{len} texels, {eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let epsilon = 1e-6 * diagonal;
    let rays = opts.ao_rays;
    let results: Vec<(TexelSample, Vec3, Vec3, f32, f32)> = covered
        .par_chunks(1024)
        .flat_map_iter(|chunk| {
            let out: Vec<_> = chunk
                .iter()
                .map(|&(texel, claim)| {
                    let tri = claim.triangle as usize;
                    let b = claim.barycentric;
                    let corners = [0, 1, 2].map(|k| low.indices[3 * tri + k] as usize);
                    let p = corners
                        .iter()
                        .zip([b.x, b.y, b.z])
                        .map(|(&v, w)| low.positions[v].as_dvec3() * w)
                        .sum::<DVec3>();
                    let frame = shader_frame(low, tri, b);
                    let face = {
                        let [a, bb, c] = corners.map(|v| low.positions[v].as_dvec3());
                        (bb - a).cross(c - a).try_normalize().unwrap_or(DVec3::Z)
                    };
                    let n = frame.z_axis.try_normalize().unwrap_or(face);
                    let found = surface.first_hit(p + n * cage, -n, 2.0 * cage);
                    let sample = |hit| TexelSample { texel, triangle: claim.triangle, barycentric: b, surface: p, hit };
                    match found {
                        None => (sample(None), Vec3::Z, n.as_vec3(), 0.0, 1.0),
                        Some((dense_tri, db, t)) => {
                            let q = surface.point(dense_tri, db);
                            let nd = surface.normal(dense_tri, db);
                            let ts = encode_tangent_space(frame, nd);
                            let ao = if rays == 0 {
                                1.0
                            } else {
                                let ng = surface.face_normal(dense_tri);
                                ambient_occlusion(&surface, q + ng * epsilon, nd, ng, rays, ao_distance, texel)
                            };
                            (sample(Some(q)), ts.as_vec3(), nd.as_vec3(), (cage - t) as f32, ao as f32)
                        }
                    }
                })
                .collect();
            bar.inc(chunk.len() as u64);
            out
        })
        .collect();
    bar.finish_and_clear();
    let n = (size * size) as usize;
    let mut maps = BakedMaps {
        size,
        tangent_normal: vec![Vec3::Z; n],
        object_normal: vec![Vec3::Z; n],
        height: vec![0.0; n],
        ao: vec![1.0; n],
        covered: vec![false; n],
        samples: Vec::with_capacity(results.len()),
    };
    let mut misses = 0;
    for (s, ts, nd, h, ao) in results {
        let i = s.texel as usize;
        misses += usize::from(s.hit.is_none());
        maps.covered[i] = true;
        (maps.tangent_normal[i], maps.object_normal[i], maps.height[i], maps.ao[i]) = (ts, nd, h, ao);
        maps.samples.push(s);
    }
    dilate(&mut maps);
    let height_range = maps.height.iter().fold(0.0f64, |m, h| m.max(h.abs() as f64));
    let report = BakeReport {
        texels: maps.samples.len(),
        misses,
        overlapping_texels,
        cage,
        ao_distance,
        ao_rays: rays,
        height_range,
        ms: t0.elapsed().as_secs_f64() * 1e3,
    };
    Ok((maps, report))
}

/// The unoccluded fraction of `rays` cosine-weighted directions around `n` from `origin`,
/// within `distance`. The directions are a Hammersley set rotated per texel (Cranley–Patterson,
/// from a hash of the texel): stratified, and without the same pattern in every texel.
fn ambient_occlusion(
    surface: &Surface,
    origin: DVec3,
    n: DVec3,
    ng: DVec3,
    rays: u32,
    distance: f64,
    texel: u32,
) -> f64 {
    let (u, v) = orthonormal_basis(n);
    let mut h = texel.wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    let (r1, r2) = ((h & 0xffff) as f64 / 65536.0, (h >> 16) as f64 / 65536.0);
    let mut open = 0;
    for k in 0..rays {
        let s1 = ((k as f64 + 0.5) / rays as f64 + r1).fract();
        let s2 = (k.reverse_bits() as f64 / 4_294_967_296.0 + r2).fract();
        let (r, phi) = (s1.sqrt(), std::f64::consts::TAU * s2);
        let dir = u * (r * phi.cos()) + v * (r * phi.sin()) + n * (1.0 - s1).max(0.0).sqrt();
        // A direction into the dense triangle itself (its shading and face normals differ) is
        // blocked by that triangle.
        if dir.dot(ng) > 0.0 && !surface.occluded(origin, dir, distance) {
            open += 1;
        }
    }
    open as f64 / rays as f64
}

/// Two unit vectors that make `n` an orthonormal basis (Duff et al. 2017, branchless).
fn orthonormal_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// Fills every uncovered texel with the values of the nearest covered one (breadth first,
/// 4-neighbours): the edge padding that keeps filtering and mips from reaching the background.
fn dilate(maps: &mut BakedMaps) {
    let size = maps.size as usize;
    let mut source: Vec<u32> = (0..(size * size) as u32).collect();
    let mut filled = maps.covered.clone();
    let mut queue: std::collections::VecDeque<usize> = (0..size * size).filter(|&i| filled[i]).collect();
    if queue.is_empty() {
        return;
    }
    while let Some(i) = queue.pop_front() {
        let (x, y) = (i % size, i / size);
        let neighbours = [
            (x > 0).then(|| i - 1),
            (x + 1 < size).then(|| i + 1),
            (y > 0).then(|| i - size),
            (y + 1 < size).then(|| i + size),
        ];
        for j in neighbours.into_iter().flatten() {
            if !filled[j] {
                filled[j] = true;
                source[j] = source[i];
                queue.push_back(j);
            }
        }
    }
    for (i, &s) in source.iter().enumerate() {
        let s = s as usize;
        if s != i {
            maps.tangent_normal[i] = maps.tangent_normal[s];
            maps.object_normal[i] = maps.object_normal[s];
            maps.height[i] = maps.height[s];
            maps.ao[i] = maps.ao[s];
        }
    }
}

/// Angles between two sets of directions, degrees.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct AngleError {
    /// Mean.
    pub mean_deg: f64,
    /// 99th percentile.
    pub p99_deg: f64,
    /// Largest.
    pub max_deg: f64,
    /// How many texels were compared.
    pub texels: usize,
}

impl AngleError {
    fn of(mut angles: Vec<f64>) -> AngleError {
        if angles.is_empty() {
            return AngleError::default();
        }
        angles.sort_by(f64::total_cmp);
        let n = angles.len();
        AngleError {
            mean_deg: angles.iter().sum::<f64>() / n as f64,
            p99_deg: angles[((n - 1) as f64 * 0.99).round() as usize],
            max_deg: angles[n - 1],
            texels: n,
        }
    }
}

/// Decodes `tangent_map` (tangent-space vectors, one per texel, as the renderer reads them:
/// `2·texel − 1`) on `low` with the renderer's frame at every covered texel that hit the dense
/// mesh, and measures the angle to the baked object-space normal. A map baked in the right
/// frame differs by its quantisation only; one of the wrong handedness (green flipped, or the
/// frame's `w` ignored) by the detail's whole tilt.
pub fn tangent_map_error(low: &Mesh, maps: &BakedMaps, tangent_map: &[Vec3]) -> Result<AngleError> {
    tangent_map_error_with(low, maps, tangent_map, DecodeFrame::MikkTSpace)
}

/// The frame a tangent-space map is decoded in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeFrame {
    /// MikkTSpace's (and lamina's shaders'): the interpolated `N` and `T` as they are,
    /// `B = w·cross(N, T)`, one normalisation of the result. The exact inverse of the bake.
    MikkTSpace,
    /// What many shaders do instead (and lamina's did): `N` and `T` normalised, `T` made
    /// perpendicular to `N` (Gram–Schmidt), then `B = w·cross(N, T)`. Between vertices of
    /// a curved low-poly mesh the interpolated frame is neither unit nor orthogonal, so this
    /// decode is not the inverse of the bake.
    Normalized,
}

/// [`tangent_map_error`] with the map decoded in `frame`: how much a shader that does not
/// follow MikkTSpace's convention loses on the same map.
pub fn tangent_map_error_with(
    low: &Mesh,
    maps: &BakedMaps,
    tangent_map: &[Vec3],
    frame: DecodeFrame,
) -> Result<AngleError> {
    if tangent_map.len() != maps.tangent_normal.len() {
        return Err(Error::invalid("bake", "the map to check is not the size of the bake"));
    }
    let low = &*with_frame(low)?;
    let angles = maps
        .samples
        .par_iter()
        .filter(|s| s.hit.is_some())
        .map(|s| {
            let mut tbn = shader_frame(low, s.triangle as usize, s.barycentric);
            if frame == DecodeFrame::Normalized {
                // B = w·cross(N, T), so B · cross(N, T) has the sign of w.
                let w = if tbn.y_axis.dot(tbn.z_axis.cross(tbn.x_axis)) < 0.0 { -1.0 } else { 1.0 };
                let n = tbn.z_axis.normalize_or_zero();
                let t = (tbn.x_axis - n * n.dot(tbn.x_axis)).normalize_or_zero();
                tbn = DMat3::from_cols(t, w * n.cross(t), n);
            }
            let decoded = decode_tangent_space(tbn, tangent_map[s.texel as usize].as_dvec3());
            angle_deg(decoded, maps.object_normal[s.texel as usize].as_dvec3())
        })
        .collect();
    Ok(AngleError::of(angles))
}

/// The angle between two directions, degrees (robust near 0 and 180).
pub fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

#[cfg(test)]
mod tests;
