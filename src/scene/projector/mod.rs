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

/// Which projector to fit to a mesh's bounds ([`ProjectorKind::fit`]): what the CLI's
/// `--uv-projector` takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProjectorKind {
    /// [`Projector::Planar`] along −Z: the model's front, one tile over its bounds.
    Planar,
    /// [`Projector::Spherical`] about the bounds' centre, pole along +Y.
    Spherical,
    /// [`Projector::Cylindrical`] about the vertical axis through the bounds' centre.
    Cylindrical,
    /// [`Projector::Box`] around the bounds, one tile per face of the largest extent.
    Box,
}

impl ProjectorKind {
    /// Parses `planar`, `spherical`, `cylindrical` or `box`.
    pub fn parse(s: &str) -> crate::Result<Self> {
        match s {
            "planar" => Ok(Self::Planar),
            "spherical" => Ok(Self::Spherical),
            "cylindrical" => Ok(Self::Cylindrical),
            "box" => Ok(Self::Box),
            _ => Err(crate::Error::invalid(
                "uv projector",
                format!("`{s}`; expected planar, spherical, cylindrical or box"),
            )),
        }
    }

    /// The projector of this kind whose one tile covers the box `lo..hi` (a flat or empty
    /// extent is widened to 1, so every fit is a valid projector).
    pub fn fit(self, lo: Vec3, hi: Vec3) -> Projector {
        let extent = (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
        let extent = Vec3::select(extent.cmpgt(Vec3::splat(1e-6)), extent, Vec3::ONE);
        let center = (lo + hi) * 0.5;
        match self {
            Self::Planar => Projector::Planar {
                origin: Vec3::new(lo.x, hi.y, center.z),
                u_axis: Vec3::new(extent.x, 0.0, 0.0),
                v_axis: Vec3::new(0.0, -extent.y, 0.0),
            },
            Self::Spherical => Projector::Spherical { center, axis: Vec3::Y },
            Self::Cylindrical => Projector::Cylindrical {
                a_b: Vec3::new(center.x, lo.y, center.z),
                a_t: Vec3::new(center.x, lo.y + extent.y, center.z),
            },
            Self::Box => Projector::Box { center, size: extent.max_element() },
        }
    }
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
    if !mesh.indices.len().is_multiple_of(3) {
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
mod tests;
