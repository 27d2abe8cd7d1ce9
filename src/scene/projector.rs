//! UV projector functions: texture coordinates computed from a mesh's shape.
//!
//! # Two-part texture mapping
//!
//! Texturing a surface point is a pipeline of two functions:
//!
//! 1. A **projector function** maps the 3D point (here in object space, so the texture
//!    sticks to the object as it moves) to *parameter space*, a pair (u, v). That is what
//!    this module provides: [`Projector::uv_of`] is the projector function itself, and
//!    [`Projector::apply`] evaluates it at a mesh's vertices and stores the result as the
//!    mesh's uv set 0, so the rasteriser interpolates (u, v) across each triangle.
//! 2. A **corresponder function** maps parameter space to *texture space* — which texel
//!    (u, v) lands on. In lamina that is the sampler's wrap mode ([`super::Wrap`]) and the
//!    material's [`super::UvTransform`]: with *repeat*, u = 1.25 reads the same texel as
//!    u = 0.25, so a planar projector whose axes span one tile covers a floor with as many
//!    tiles as it is long; with *clamp*, anything outside [0, 1] smears the border texel.
//!
//! Keeping the two apart is why projectors here never wrap or clamp: a projector may
//! return u = 1.02 or v = −3 on purpose, and it is the corresponder's job to decide what
//! that means.
//!
//! # The projectors
//!
//! * [`Projector::Planar`] — an orthographic projection onto a plane: like a slide
//!   projector far away. Exact on flat surfaces, stretched into streaks on faces parallel
//!   to the projection direction.
//! * [`Projector::Spherical`] — longitude and latitude about a centre, the world-map
//!   projection: u is the angle around the pole axis, v the angle down from the top pole.
//! * [`Projector::Cylindrical`] — the lecture's cylinder: u is the angle around the axis
//!   from `a_b` to `a_t`, v the height along it (v = 0 at the top).
//! * [`Projector::Box`] — six planar projections, one per face of an axis-aligned cube;
//!   each triangle uses the face its normal points at most directly.
//!
//! ## Angle conventions (spherical and cylindrical)
//!
//! u measures the angle of a point around the unit axis `a`, counted from a fixed
//! **reference direction** `r₀` perpendicular to `a`, **counter-clockwise looking down the
//! axis from the top** (a right-handed turn about `a`): u = 0 along `r₀`, u = 0.25 along
//! `a × r₀`, u = 0.5 along `−r₀`. Seen from outside, with the top upwards, u therefore grows
//! to the right, so an image appears unmirrored — lamina's uv orientation (see
//! [`super::shapes`]).
//!
//! `r₀` is **−Z** made perpendicular to the axis (`−Z − (−Z·a)·a`, normalised). With the
//! usual +Y axis that puts the seam at −Z, facing away from a camera on +Z, and reproduces
//! the uvs of [`super::shapes::uv_sphere`] exactly. When the axis is within about half a
//! degree of ±Z, where −Z has no usable perpendicular part, `r₀` is **+Y** made
//! perpendicular instead (so for a +Z axis the seam faces +Y).
//!
//! # Seams and how they are handled
//!
//! A projector is a function of the *point*, but the rasteriser interpolates uvs between
//! the *vertices* of a triangle. Wherever the projector's (u, v) jumps, interpolation goes
//! the wrong way:
//!
//! * **The wrap seam** (spherical, cylindrical). u runs 0 → 1 once around the axis and
//!   jumps back to 0 at the reference direction. A triangle straddling that line might have
//!   u = 0.97 at two corners and u = 0.01 at the third; interpolating would squeeze almost
//!   the whole texture, backwards, into that thin triangle — the familiar zip-shaped
//!   artefact. The fix: a triangle whose u values span more than 0.5 (no honest triangle is
//!   half-way around) is taken to cross the seam, and its corners on the small-u side get
//!   u + 1 (1.01 instead of 0.01). With a repeating wrap mode 1.01 samples the same texel, and
//!   now the interpolation runs the short way.
//! * **Poles** (spherical: the two points on the axis; cylindrical: cap centres). On the
//!   axis the angle, and so u, is undefined; a single pole vertex is shared by a fan of
//!   triangles that each need a different u. Each triangle gives its pole corner the average
//!   u of its other corners, so the triangle is not sheared sideways.
//! * **Box edges**. Triangles on different cube faces use different planar projections,
//!   so a vertex on the edge between two faces has two unrelated uvs.
//!
//! A vertex has only one uv, so in all three cases the vertex is **split**: the triangle that
//! needs a different uv gets a new vertex entry — same position, normal and second uv set —
//! while the original keeps its uv for the triangles that agree with it. Identical
//! (vertex, uv) pairs are shared again, so a split vertex is made once, not once per
//! triangle. The result is a mesh in which every triangle's corners are consistent with each
//! other, at the cost of a few extra vertices along seams.
//!
//! Planar projection has no seams (it is continuous everywhere) and never splits.

use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::Mesh;

/// How far from the axis (as the sine of the angle seen from the projection origin) a
/// point still counts as *on* it, where u is undefined. Rounding alone leaves a pole vertex
/// of a tilted axis ~1e-7 off; anything this close has no meaningful angle.
const POLE_EPS: f32 = 1e-5;

/// Below this length the candidate reference direction (−Z made perpendicular to the axis)
/// is too short to normalise accurately, and +Y is used instead.
const REFERENCE_MIN: f32 = 1e-2;

/// The box faces in the order +X, −X, +Y, −Y, +Z, −Z (Vulkan's cube-map order), each as
/// `(right, up)` seen from outside (`right × up` is the outward normal). The same frames as
/// [`super::shapes::cube`], so box-mapping that cube reproduces its uvs; the top and bottom
/// faces have −Z and +Z as their "up".
const BOX_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::NEG_Z, Vec3::Y),
    (Vec3::Z, Vec3::Y),
    (Vec3::X, Vec3::NEG_Z),
    (Vec3::X, Vec3::Z),
    (Vec3::X, Vec3::Y),
    (Vec3::NEG_X, Vec3::Y),
];

/// A projector function: maps an object-space point to parameter space (u, v). See the
/// [module documentation](self) for the conventions and the seam handling of
/// [`Projector::apply`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projector {
    /// Orthographic projection onto a plane:
    /// u = dot(p − origin, u_axis) / |u_axis|², v = dot(p − origin, v_axis) / |v_axis|².
    ///
    /// The axes span one texture tile: `origin` maps to (0, 0), `origin + u_axis` to (1, 0)
    /// and `origin + v_axis` to (0, 1). Since v grows *down* the image, `v_axis` points from
    /// the top edge of the tile to the bottom edge — for an upright image on the XY plane
    /// seen from +Z, `origin` is the top-left corner and `v_axis` points along −Y. The axes
    /// need not be unit or perpendicular (a skewed tile is allowed), only non-parallel;
    /// movement along `u_axis × v_axis` does not change the uv.
    Planar {
        /// The point that maps to uv (0, 0): the top-left corner of one tile.
        origin: Vec3,
        /// Along the top edge of the tile; `origin + u_axis` maps to u = 1.
        u_axis: Vec3,
        /// Down the left edge of the tile; `origin + v_axis` maps to v = 1.
        v_axis: Vec3,
    },
    /// Longitude / latitude about `center` with pole axis `axis`:
    /// u = angle around the axis / 2π in [0, 1) (see the module's angle conventions),
    /// v = polar angle from the +axis pole / π in [0, 1] (v = 0 at the top pole, matching
    /// lamina's v = 0 = top-of-image convention).
    Spherical {
        /// Centre of the sphere; its distance to the point does not matter.
        center: Vec3,
        /// The up direction, towards the v = 0 pole; normalised internally.
        axis: Vec3,
    },
    /// The lecture's cylinder, with axis from `a_b` (bottom) to `a_t` (top). With
    /// a = unit axis and h = dot(p − a_b, a) / |a_t − a_b|: v = 1 − h (v = 0 at the top, 1 at
    /// the bottom; not clamped, so points beyond the ends get v outside [0, 1]), and u = the
    /// angle of the radial vector (p − a_b) − dot(p − a_b, a)·a around the axis / 2π in
    /// [0, 1) (see the module's angle conventions).
    Cylindrical {
        /// Bottom end of the axis (v = 1).
        a_b: Vec3,
        /// Top end of the axis (v = 0).
        a_t: Vec3,
    },
    /// Box (cube) mapping onto an axis-aligned box centred at `center` with edge `size`.
    ///
    /// In [`Projector::apply`] each triangle is projected planarly onto the face whose axis
    /// best matches the triangle's face normal (from its counter-clockwise winding); each face
    /// maps to the full [0, 1]² with u to the right and v down as seen from outside the box,
    /// the top (+Y) face having −Z as its up and the bottom (−Y) face +Z. Points outside the
    /// face's square get uvs outside [0, 1] (tiling with a repeating wrap mode).
    Box {
        /// Centre of the box.
        center: Vec3,
        /// Edge length of the box (one texture tile per face edge).
        size: f32,
    },
}

/// The angular projectors' frame, derived once from the parameters.
struct AxisFrame {
    /// Where angles and heights are measured from (`center` or `a_b`).
    origin: Vec3,
    /// Unit axis.
    axis: Vec3,
    /// Unit reference direction for u = 0, perpendicular to `axis`.
    reference: Vec3,
    /// `axis × reference`, the u = 0.25 direction.
    quarter: Vec3,
}

impl AxisFrame {
    fn new(origin: Vec3, axis: Vec3) -> Self {
        let axis = axis.normalize();
        let reference = reference_direction(axis);
        Self { origin, axis, reference, quarter: axis.cross(reference) }
    }

    /// `(u, height along the axis, distance from the axis, distance from the origin)`.
    fn measure(&self, p: Vec3) -> (f32, f32, f32, f32) {
        let d = p - self.origin;
        let height = d.dot(self.axis);
        let radial = d - height * self.axis;
        let angle = radial.dot(self.quarter).atan2(radial.dot(self.reference));
        (turns(angle), height, radial.length(), d.length())
    }
}

/// The reference direction (u = 0) for a unit axis: −Z made perpendicular to it, or +Y
/// when the axis is (nearly) ±Z. Documented in the module's angle conventions.
fn reference_direction(axis: Vec3) -> Vec3 {
    let perpendicular = |c: Vec3| c - c.dot(axis) * axis;
    let r = perpendicular(Vec3::NEG_Z);
    if r.length() >= REFERENCE_MIN { r.normalize() } else { perpendicular(Vec3::Y).normalize() }
}

/// An angle from `atan2` (−π..π] as a fraction of a turn in [0, 1).
fn turns(angle: f32) -> f32 {
    let u = angle / TAU;
    let u = if u < 0.0 { u + 1.0 } else { u };
    // −1e-9 + 1 rounds to exactly 1.0 in f32; that is the same direction as 0.
    if u >= 1.0 { 0.0 } else { u }
}

/// The box face (index into [`BOX_FACES`]) that direction `w` points at most directly.
/// Ties go to X before Y before Z, and a zero component to the positive face, so the choice
/// is deterministic for the exact diagonals and for the zero vector (+X).
fn box_face(w: Vec3) -> usize {
    let a = w.abs();
    let (axis, component) = if a.x >= a.y && a.x >= a.z {
        (0, w.x)
    } else if a.y >= a.z {
        (1, w.y)
    } else {
        (2, w.z)
    };
    2 * axis + usize::from(component < 0.0)
}

/// One corner's projected uv and what [`Projector::apply`] needs to know to place it.
#[derive(Clone, Copy)]
struct Corner {
    uv: Vec2,
    /// The box face, or 0 for the other projectors: vertices on different faces are split
    /// even where their uvs happen to coincide, since they belong to different charts.
    chart: u8,
    /// Whether `uv` is exactly [`Projector::uv_of`] of the vertex (not seam-shifted, not a
    /// pole). Such a uv is the vertex's own, and it keeps its original index for it.
    natural: bool,
}

impl Corner {
    /// The uv's bits (with −0 made +0) and chart: equal keys mean one vertex can serve both.
    fn key(&self) -> ([u32; 2], u8) {
        let uv = self.uv + Vec2::ZERO;
        ([uv.x.to_bits(), uv.y.to_bits()], self.chart)
    }
}

impl Projector {
    /// Checks the parameters: everything finite, axes non-zero (and the planar axes not
    /// parallel), `a_b` ≠ `a_t`, `size` > 0. [`Projector::apply`] calls this; a scene
    /// loader can call it early to report a bad projector before any mesh is touched.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |m: String| Err(crate::Error::invalid("uv projector", m));
        // `is_normal` on the squared length rejects zero, NaN, infinity and lengths so small
        // (or so large) that |axis|² under- or overflows, which the division would amplify.
        let usable = |v: Vec3| v.is_finite() && v.length_squared().is_normal();
        match *self {
            Projector::Planar { origin, u_axis, v_axis } => {
                if !origin.is_finite() {
                    return bad(format!("planar: origin {origin} is not finite"));
                }
                if !usable(u_axis) || !usable(v_axis) {
                    return bad(format!("planar: u_axis {u_axis} and v_axis {v_axis} must be finite and non-zero"));
                }
                // Parallel axes would squash the whole tile onto a line: every point of a
                // surface would read texels from one row.
                if u_axis.cross(v_axis).length() <= 1e-6 * u_axis.length() * v_axis.length() {
                    return bad(format!("planar: u_axis {u_axis} and v_axis {v_axis} are parallel"));
                }
            }
            Projector::Spherical { center, axis } => {
                if !center.is_finite() {
                    return bad(format!("spherical: center {center} is not finite"));
                }
                if !usable(axis) {
                    return bad(format!("spherical: axis {axis} must be finite and non-zero"));
                }
            }
            Projector::Cylindrical { a_b, a_t } => {
                if !a_b.is_finite() || !a_t.is_finite() {
                    return bad(format!("cylindrical: a_b {a_b} and a_t {a_t} must be finite"));
                }
                if !(a_t - a_b).length_squared().is_normal() {
                    return bad(format!("cylindrical: a_b {a_b} and a_t {a_t} must be distinct points"));
                }
            }
            Projector::Box { center, size } => {
                if !center.is_finite() {
                    return bad(format!("box: center {center} is not finite"));
                }
                if !(size.is_finite() && size > 0.0) {
                    return bad(format!("box: size {size} must be finite and > 0"));
                }
            }
        }
        Ok(())
    }

    /// The (u, v) the projector assigns to one object-space point, with no seam handling —
    /// the closed form of each variant's documentation.
    ///
    /// u of spherical and cylindrical lies in [0, 1) (0 on the axis itself, where it is
    /// undefined); the box uses the face that `p − center` points at most directly. The
    /// parameters are not checked here (call [`Projector::validate`]); invalid ones give
    /// non-finite uvs.
    pub fn uv_of(&self, p: Vec3) -> Vec2 {
        match *self {
            Projector::Planar { origin, u_axis, v_axis } => {
                let d = p - origin;
                Vec2::new(d.dot(u_axis) / u_axis.length_squared(), d.dot(v_axis) / v_axis.length_squared())
            }
            Projector::Spherical { center, axis } => spherical_uv(&AxisFrame::new(center, axis), p).0,
            Projector::Cylindrical { a_b, a_t } => {
                cylindrical_uv(&AxisFrame::new(a_b, a_t - a_b), (a_t - a_b).length(), p).0
            }
            Projector::Box { center, size } => box_uv(center, size, box_face(p - center), p),
        }
    }

    /// New uvs (set 0) for `mesh` (positions in object space), with vertices split where
    /// needed so no triangle interpolates across a seam (see the module documentation).
    ///
    /// Returns a new mesh: the original vertices first, in their order (each keeping the uv
    /// [`Projector::uv_of`] gives it wherever some triangle uses that uv), then the split
    /// copies, which carry the original's position, normal and second uv set. Triangles keep
    /// their order and winding. The input's uvs are ignored and may be empty. Tangents are
    /// cleared: they follow the uv parameterisation, so they must be regenerated
    /// ([`Mesh::with_tangents`]) if the material needs them.
    pub fn apply(&self, mesh: &Mesh) -> crate::Result<Mesh> {
        self.validate()?;
        check_input(mesh)?;
        let n = mesh.positions.len();

        let corners = self.corners(mesh);

        // Each original vertex keeps one uv: its own (natural) one if any triangle uses it,
        // else the first one a triangle asks for — so a vertex only becomes an unused orphan
        // if no triangle referenced it in the first place.
        let mut home: Vec<Option<Corner>> = vec![None; n];
        for (&i, c) in mesh.indices.iter().zip(&corners) {
            if c.natural {
                home[i as usize] = Some(*c);
            }
        }
        for (&i, c) in mesh.indices.iter().zip(&corners) {
            home[i as usize].get_or_insert(*c);
        }

        let mut out = Mesh {
            name: mesh.name.clone(),
            positions: mesh.positions.clone(),
            normals: mesh.normals.clone(),
            uvs: home.iter().zip(&mesh.positions).map(|(h, &p)| h.map_or_else(|| self.uv_of(p), |c| c.uv)).collect(),
            uvs1: mesh.uvs1.clone(),
            tangents: Vec::new(),
            indices: Vec::with_capacity(mesh.indices.len()),
        };
        let mut splits: HashMap<(u32, [u32; 2], u8), u32> = HashMap::new();
        for (&i, c) in mesh.indices.iter().zip(&corners) {
            if home[i as usize].is_some_and(|h| h.key() == c.key()) {
                out.indices.push(i);
                continue;
            }
            let (uv_bits, chart) = c.key();
            let index = match splits.get(&(i, uv_bits, chart)) {
                Some(&index) => index,
                None => {
                    let index = u32::try_from(out.positions.len()).map_err(|_| {
                        crate::Error::invalid(
                            "mesh",
                            format!("`{}`: splitting uv seams needs more than 2^32 vertices", mesh.name),
                        )
                    })?;
                    let src = i as usize;
                    out.positions.push(mesh.positions[src]);
                    out.normals.push(mesh.normals[src]);
                    out.uvs.push(c.uv);
                    if !mesh.uvs1.is_empty() {
                        out.uvs1.push(mesh.uvs1[src]);
                    }
                    splits.insert((i, uv_bits, chart), index);
                    index
                }
            };
            out.indices.push(index);
        }
        out.validate()?;
        Ok(out)
    }

    /// The uv every triangle corner wants, in index order (three per triangle).
    fn corners(&self, mesh: &Mesh) -> Vec<Corner> {
        let mut corners = Vec::with_capacity(mesh.indices.len());
        match *self {
            Projector::Planar { .. } => {
                corners.extend(mesh.indices.iter().map(|&i| Corner {
                    uv: self.uv_of(mesh.positions[i as usize]),
                    chart: 0,
                    natural: true,
                }));
            }
            Projector::Spherical { center, axis } => {
                let frame = AxisFrame::new(center, axis);
                angular_corners(mesh, |p| spherical_uv(&frame, p), &mut corners);
            }
            Projector::Cylindrical { a_b, a_t } => {
                let frame = AxisFrame::new(a_b, a_t - a_b);
                let length = (a_t - a_b).length();
                angular_corners(mesh, |p| cylindrical_uv(&frame, length, p), &mut corners);
            }
            Projector::Box { center, size } => {
                for tri in mesh.indices.chunks_exact(3) {
                    let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
                    let face = box_face(triangle_normal(mesh, [a, b, c], center));
                    for i in [a, b, c] {
                        let uv = box_uv(center, size, face, mesh.positions[i]);
                        // `natural` only where uv_of would pick the same face for the point
                        // alone; otherwise the first triangle to use the vertex claims it.
                        let natural = box_face(mesh.positions[i] - center) == face;
                        corners.push(Corner { uv, chart: face as u8, natural });
                    }
                }
            }
        }
        corners
    }
}

/// Spherical (u, v) of `p` and whether `p` is on the axis (a pole, u undefined).
fn spherical_uv(frame: &AxisFrame, p: Vec3) -> (Vec2, bool) {
    let (u, height, radius, distance) = frame.measure(p);
    // atan2(radius, height) rather than acos(height / distance): accurate near the poles,
    // and 0 (the top) rather than NaN at the centre itself.
    let v = radius.atan2(height) / PI;
    (Vec2::new(u, v), radius <= POLE_EPS * distance)
}

/// Cylindrical (u, v) of `p` for an axis of `length`, and whether `p` is on the axis.
fn cylindrical_uv(frame: &AxisFrame, length: f32, p: Vec3) -> (Vec2, bool) {
    let (u, height, radius, distance) = frame.measure(p);
    (Vec2::new(u, 1.0 - height / length), radius <= POLE_EPS * distance)
}

/// Planar uv of `p` on box face `face`: (0, 0) at the face's top-left seen from outside.
fn box_uv(center: Vec3, size: f32, face: usize, p: Vec3) -> Vec2 {
    let (right, up) = BOX_FACES[face];
    let d = p - center;
    Vec2::new(0.5 + d.dot(right) / size, 0.5 - d.dot(up) / size)
}

/// The direction a triangle faces, for choosing its box face: the geometric normal of its
/// counter-clockwise winding, or for a degenerate triangle the sum of its vertex normals,
/// or failing that the direction from the box centre to its centroid.
fn triangle_normal(mesh: &Mesh, [a, b, c]: [usize; 3], center: Vec3) -> Vec3 {
    let [pa, pb, pc] = [a, b, c].map(|i| mesh.positions[i]);
    let geometric = (pb - pa).cross(pc - pa);
    if geometric.length_squared() > 0.0 {
        return geometric;
    }
    let shading = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
    if shading.length_squared() > 0.0 {
        return shading;
    }
    (pa + pb + pc) / 3.0 - center
}

/// Corners for an angular projector (`project` gives uv and on-axis flag): the wrap seam
/// and the poles handled per triangle, as the module documentation describes.
fn angular_corners(mesh: &Mesh, project: impl Fn(Vec3) -> (Vec2, bool), corners: &mut Vec<Corner>) {
    for tri in mesh.indices.chunks_exact(3) {
        let projected = [tri[0], tri[1], tri[2]].map(|i| project(mesh.positions[i as usize]));
        let mut uvs = projected.map(|(uv, _)| uv);
        let pole = projected.map(|(_, pole)| pole);

        // Wrap seam: of the corners with a defined u, shift the small-u side by a turn.
        let off_axis: Vec<f32> = (0..3).filter(|&k| !pole[k]).map(|k| uvs[k].x).collect();
        if let Some(cut) = seam_cut(&off_axis) {
            for k in 0..3 {
                if !pole[k] && uvs[k].x < cut {
                    uvs[k].x += 1.0;
                }
            }
        }

        // Poles: the average u of the corners that have one (0 if none does).
        let defined: Vec<f32> = (0..3).filter(|&k| !pole[k]).map(|k| uvs[k].x).collect();
        let average = if defined.is_empty() { 0.0 } else { defined.iter().sum::<f32>() / defined.len() as f32 };
        for k in 0..3 {
            if pole[k] {
                uvs[k].x = average;
            }
        }

        for k in 0..3 {
            // A pole's uv is never uv_of's, and a shifted corner's u is uv_of's + 1.
            let natural = !pole[k] && uvs[k] == projected[k].0;
            corners.push(Corner { uv: uvs[k], chart: 0, natural });
        }
    }
}

/// Where to cut the circle of u values `us` (each in [0, 1)) so they span the least: the
/// values below the returned threshold get u + 1. `None` when no shift is needed.
///
/// The cut goes in the largest gap between neighbouring values around the circle. If the
/// values span at most half a turn, the gap through the seam (u = 1 → 0) is the largest and
/// nothing moves; otherwise, for a triangle straddling the seam, the cut falls between its
/// two sides. This is the "span more than 0.5 → add 1 to the small u" rule, made exact for
/// the rare triangle whose corners are spread so widely that no split is clean.
fn seam_cut(us: &[f32]) -> Option<f32> {
    let mut sorted = us.to_vec();
    sorted.sort_by(f32::total_cmp);
    let (&first, &last) = (sorted.first()?, sorted.last()?);
    let through_seam = first + 1.0 - last;
    let (gap, after) = sorted.windows(2).map(|w| (w[1] - w[0], w[1])).max_by(|a, b| a.0.total_cmp(&b.0))?;
    (gap > through_seam).then_some(after)
}

/// The checks [`Projector::apply`] needs before it can index the mesh safely — those of
/// [`Mesh::validate`] except that the input's uvs may be absent (projecting is how a mesh
/// gets them).
fn check_input(mesh: &Mesh) -> crate::Result<()> {
    let n = mesh.positions.len();
    let fail = |m: String| Err(crate::Error::invalid("mesh", format!("`{}`: {m}", mesh.name)));
    if n == 0 || mesh.indices.is_empty() {
        return fail("has no triangles".into());
    }
    if mesh.indices.len() % 3 != 0 {
        return fail(format!("{} indices is not a multiple of 3", mesh.indices.len()));
    }
    if let Some(i) = mesh.indices.iter().find(|&&i| i as usize >= n) {
        return fail(format!("index {i} out of range (0..{n})"));
    }
    if mesh.normals.len() != n {
        return fail(format!("{n} positions but {} normals", mesh.normals.len()));
    }
    if !mesh.uvs1.is_empty() && mesh.uvs1.len() != n {
        return fail(format!("{n} positions but {} second-set uvs", mesh.uvs1.len()));
    }
    if !mesh.positions.iter().all(|p| p.is_finite()) {
        return fail("has a non-finite position".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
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
        let p =
            Projector::Planar { origin: Vec3::new(-1.0, 1.0, 0.0), u_axis: Vec3::X * 2.0, v_axis: Vec3::NEG_Y * 2.0 };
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
}
