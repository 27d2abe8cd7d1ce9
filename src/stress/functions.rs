//! The shading functions under test: for each, how its inputs are drawn (adversarial values
//! mixed into its domain), and its f64 twin — the same equation, written again from the
//! lecture and the GLSL specification, evaluated in double precision.
//!
//! A record is up to seven vec4s of input (28 floats) in the layout `stress.comp` reads; a
//! result is up to eight floats (two vec4s). Twins read the record's f32 values as f64, so
//! the GPU and the twin see exactly the same inputs.

use crate::reference::parallax::{GpuParallax, gpu_hit, gpu_self_shadow};
use crate::scene::{NormalEncoding, ParallaxMode};
use glam::{DVec2, DVec3, DVec4, Mat4, Vec3};

/// Floats in an input record.
pub(crate) const RECORD: usize = 28;
/// Floats in a result.
pub(crate) const RESULT: usize = 8;

/// One input record.
pub(crate) type Record = [f32; RECORD];
/// One result.
pub(crate) type Output = [f64; RESULT];

/// A shading function of the include files and everything the harness needs to check it.
pub(crate) struct Function {
    /// Its name in the table (the GLSL function, or the equation it evaluates).
    pub name: &'static str,
    /// The `F_*` define `stress.comp` switches on.
    pub define: &'static str,
    /// vec4s per input record.
    pub stride: u32,
    /// Groups of result components, `(first, count)`, each a quantity of its own (a
    /// direction, a depth, a slope): errors and conditioning are measured per group.
    pub groups: &'static [(usize, usize)],
    /// Input slots that are discrete (modes, flags, counts): never perturbed.
    pub discrete: &'static [usize],
    /// The result's natural scale for this input (the light's colour for a lighting term, 1
    /// for a direction or a factor in [0, 1]): a group whose f64 value is smaller than it is
    /// judged by its error relative to this scale, so a result that is 0 in f64 and a few
    /// ulps of the scale on the GPU (a clamp at n·l = 0) is not a relative error of 100 %.
    pub floor: fn(&[f64; RECORD]) -> f64,
    /// The largest relative error allowed where the f64 result is well-conditioned.
    pub bound: f64,
    /// Draws input record `i`.
    pub generate: fn(&mut Rng, usize) -> Record,
    /// The f64 twin.
    pub twin: fn(&[f64; RECORD]) -> Output,
    /// Whether the input lies so close to one of the function's branches (a gate such as
    /// `n·l <= 0`, a sign, a cut-off) that f32 rounding of the quantity tested may take the
    /// other side, or that quantity is below f32's normal range (flushed or kept): there
    /// either side is right and only finiteness is required. Perturbing the inputs finds
    /// most such points, but not those where the perturbation moves along the branch (two
    /// parallel derivatives scaled alike stay parallel).
    pub at_branch: fn(&[f64; RECORD]) -> bool,
}

/// How close to a branch, relative to the scale of the quantity tested, f32 rounding can
/// reach: about 170 f32 ulps (2^-24 ~ 6e-8), the error of a dot product or a short sum.
const BRANCH_TOLERANCE: f64 = 1e-5;

/// Below this the product of magnitudes a gate tests is outside f32's normal range.
const F32_TINY: f64 = 1e-30;

/// `value` within rounding reach (relative to `scale`) of `threshold`.
fn near(value: f64, threshold: f64, scale: f64) -> bool {
    scale < F32_TINY || (value - threshold).abs() <= BRANCH_TOLERANCE * scale
}

/// No branch but the ones the condition estimate finds.
fn no_branch(_: &[f64; RECORD]) -> bool {
    false
}

/// A small deterministic generator (SplitMix64): the same inputs on every run.
pub(crate) struct Rng(u64);

impl Rng {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f()
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f32) -> bool {
        self.f() < p
    }

    /// One of `options`.
    pub fn pick<T: Copy>(&mut self, options: &[T]) -> T {
        options[self.below(options.len())]
    }

    /// A log-uniform magnitude in [lo, hi].
    pub fn log(&mut self, lo: f32, hi: f32) -> f32 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.f()).exp()
    }

    /// A unit vector, uniform on the sphere.
    pub fn unit(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let a = self.range(0.0, std::f32::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * a.cos(), r * a.sin(), z)
    }

    /// A texel value k/255, k uniform, with 0 and 255 (and the middle) over-represented.
    pub fn texel(&mut self) -> f32 {
        let k = if self.chance(0.2) { self.pick(&[0, 1, 127, 128, 254, 255]) } else { self.below(256) };
        k as f32 / 255.0
    }
}

/// The adversarial vectors every vector argument may take: zero, denormal, tiny, exact axes
/// and non-unit lengths (interpolated normals are shorter than 1).
const SPECIAL_VECTORS: &[[f32; 3]] = &[
    [0.0, 0.0, 0.0],
    [1e-40, 0.0, 0.0],
    [0.0, -3e-39, 2e-39],
    [1e-20, 1e-20, -1e-20],
    [1.0, 0.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.5, 0.0, 0.0],
    [0.0, 0.6, 0.8],
    [0.6, -0.8, 0.0],
];

/// A unit vector, or (one time in `special`) an adversarial one.
fn vector(rng: &mut Rng, special: f32) -> Vec3 {
    if rng.chance(special) { Vec3::from_array(rng.pick(SPECIAL_VECTORS)) } else { rng.unit() }
}

/// A unit vector at `degrees` from unit `n` (a grazing view or light when near 90).
fn at_angle(rng: &mut Rng, n: Vec3, degrees: f32) -> Vec3 {
    let t = n.any_orthonormal_vector();
    let b = n.cross(t);
    let a = rng.range(0.0, std::f32::consts::TAU);
    let side = t * a.cos() + b * a.sin();
    let theta = degrees.to_radians();
    n * theta.cos() + side * theta.sin()
}

/// A direction related to `n` the way adversarial inputs are: anywhere, exactly in its
/// tangent plane (n·l = 0), at 89.99° from it, or opposite `other` (l = −v).
fn related(rng: &mut Rng, n: Vec3, other: Vec3) -> Vec3 {
    match rng.below(10) {
        0 => -other,
        1 => n.any_orthonormal_vector(),
        2 => {
            let deg = rng.pick(&[89.0, 89.9, 89.99]);
            at_angle(rng, n.normalize_or(Vec3::Z), deg)
        }
        3 => Vec3::from_array(rng.pick(SPECIAL_VECTORS)),
        _ => rng.unit(),
    }
}

/// A Phong exponent: the material's range, with 0, 1e-6 and 1e4 over-represented.
fn shininess(rng: &mut Rng) -> f32 {
    if rng.chance(0.3) { rng.pick(&[0.0, 1e-6, 1.0, 2048.0, 1e4]) } else { rng.log(1.0, 2048.0) }
}

fn put(r: &mut Record, slot: usize, v: &[f32]) {
    r[slot..slot + v.len()].copy_from_slice(v);
}

fn v3(x: &[f64; RECORD], slot: usize) -> DVec3 {
    DVec3::new(x[slot], x[slot + 1], x[slot + 2])
}

fn out(parts: &[&[f64]]) -> Output {
    let mut o = [0.0; RESULT];
    let mut i = 0;
    for p in parts {
        o[i..i + p.len()].copy_from_slice(p);
        i += p.len();
    }
    o
}

/// `normalize` with a stated answer where the direction does not exist in f32: a vector
/// whose squared length is 1e-36 or less (|v| <= 1e-18; below that the square is a
/// denormal or flushes to 0) gets `fallback`. The GLSL `safe_normalize` makes the same cut.
pub(crate) fn safe_normalize(v: DVec3, fallback: DVec3) -> DVec3 {
    let l2 = v.length_squared();
    if l2 > 1e-36 { v / l2.sqrt() } else { fallback }
}

fn glsl_reflect(i: DVec3, n: DVec3) -> DVec3 {
    i - 2.0 * n.dot(i) * n
}

fn glsl_refract(i: DVec3, n: DVec3, eta: f64) -> DVec3 {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    if k < 0.0 { DVec3::ZERO } else { eta * i - (eta * d + k.sqrt()) * n }
}

// --- the twins -------------------------------------------------------------------------

fn decode_normal(x: &[f64; RECORD]) -> Output {
    let n = safe_normalize(2.0 * v3(x, 0) - 1.0, DVec3::ZERO);
    out(&[&n.to_array()])
}

fn decode_normal_map(x: &[f64; RECORD]) -> Output {
    // Bit 0: green down; bits 1–2: the encoding (xyz, xy, octahedral).
    let flags = x[3] as u32;
    let encoding = [NormalEncoding::Xyz, NormalEncoding::Xy, NormalEncoding::Octahedral][(flags >> 1) as usize % 3];
    let mut n = crate::scene::normal_encoding::decode(encoding, v3(x, 0));
    if flags & 1 != 0 {
        n.y = -n.y;
    }
    out(&[&n.to_array()])
}

fn tangent_to_world(x: &[f64; RECORD]) -> Output {
    let (n, w, t, ts) = (v3(x, 0), x[3], v3(x, 4), v3(x, 8));
    let b = w * n.cross(t);
    let mapped = ts.x * t + ts.y * b + ts.z * n;
    out(&[&safe_normalize(mapped, safe_normalize(n, DVec3::Z)).to_array()])
}

fn to_tangent_space(x: &[f64; RECORD]) -> Output {
    let (v, t, b, n) = (v3(x, 0), v3(x, 4), v3(x, 8), v3(x, 12));
    out(&[&[v.dot(t), v.dot(b), v.dot(n)]])
}

fn lambert(x: &[f64; RECORD]) -> Output {
    let (n, l, kd, ld) = (v3(x, 0), v3(x, 4), v3(x, 8), v3(x, 12));
    out(&[&(ld * kd * n.dot(l).max(0.0)).to_array()])
}

/// `max(0, c)^alpha` with 0^0 = 1 (the limit along alpha = 0 and the IEEE `pow`).
fn spec_power(c: f64, alpha: f64) -> f64 {
    if alpha > 0.0 { c.max(0.0).powf(alpha) } else { 1.0 }
}

fn phong(x: &[f64; RECORD]) -> Output {
    let (n, l, v, ks, alpha, ls) = (v3(x, 0), v3(x, 4), v3(x, 8), v3(x, 12), x[15], v3(x, 16));
    if n.dot(l) <= 0.0 {
        return out(&[&[0.0; 3]]);
    }
    let r = glsl_reflect(-l, n);
    out(&[&(ls * ks * spec_power(r.dot(v), alpha)).to_array()])
}

fn blinn_phong(x: &[f64; RECORD]) -> Output {
    let (n, l, v, ks, alpha, ls) = (v3(x, 0), v3(x, 4), v3(x, 8), v3(x, 12), x[15], v3(x, 16));
    let h = l + v;
    if n.dot(l) <= 0.0 || h.length_squared() < 1e-12 {
        return out(&[&[0.0; 3]]);
    }
    out(&[&(ls * ks * spec_power(h.normalize().dot(n), alpha)).to_array()])
}

/// Phong's and Blinn-Phong's gate n·l <= 0, and Blinn-Phong's l = −v cut-off (|h| = 1e-6,
/// h² = 1e-12: h = l + v carries an absolute error of a few ulps of |l| + |v|).
fn specular_branch(x: &[f64; RECORD], blinn: bool) -> bool {
    let (n, l, v) = (v3(x, 0), v3(x, 4), v3(x, 8));
    near(n.dot(l), 0.0, n.length() * l.length()) || (blinn && near((l + v).length(), 1e-6, l.length() + v.length()))
}

fn gloss_to_exponent(x: &[f64; RECORD]) -> Output {
    out(&[&[(11.0 * x[0]).exp2()]])
}

fn fresnel(x: &[f64; RECORD]) -> Output {
    let (c, ior) = (x[0], x[1]);
    let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
    out(&[&[f0 + (1.0 - f0) * (1.0 - c.clamp(0.0, 1.0)).powi(5)]])
}

fn reflect_refract(x: &[f64; RECORD]) -> Output {
    let (v, n, ior) = (v3(x, 0), v3(x, 4), x[7]);
    // As stress.comp stores them: r in the first vec4, t in the second.
    out(&[&glsl_reflect(-v, n).to_array(), &[0.0], &glsl_refract(-v, n, 1.0 / ior).to_array()])
}

/// Total internal reflection: refract returns 0 where k = 1 − η²(1 − (n·i)²) < 0, and a
/// grazing direction just above; k is a difference of terms of size η².
fn refract_branch(x: &[f64; RECORD]) -> bool {
    let (v, n, eta) = (v3(x, 0), v3(x, 4), 1.0 / x[7]);
    let d = n.dot(-v);
    near(1.0 - eta * eta * (1.0 - d * d), 0.0, 1.0 + eta * eta)
}

fn attenuation(x: &[f64; RECORD]) -> Output {
    let (k, d) = (v3(x, 0), x[3]);
    out(&[&[1.0 / (k.x + k.y * d + k.z * d * d).max(1e-6)]])
}

fn spot_cone(x: &[f64; RECORD]) -> Output {
    let (dir, l, inner, outer) = (v3(x, 0), v3(x, 4), x[8], x[9]);
    let c = (-l).dot(dir);
    let t = ((c - outer) / (inner - outer).max(1e-6)).clamp(0.0, 1.0);
    out(&[&[t * t * (3.0 - 2.0 * t)]])
}

fn uv_transform(x: &[f64; RECORD]) -> Output {
    let (uv, rot, scale, offset) =
        (DVec2::new(x[0], x[1]), DVec2::new(x[2], x[3]), DVec2::new(x[4], x[5]), DVec2::new(x[6], x[7]));
    let s = uv * scale;
    let r = DVec2::new(rot.x * s.x - rot.y * s.y, rot.y * s.x + rot.x * s.y);
    out(&[&(r + offset).to_array()])
}

fn bump_differences(x: &[f64; RECORD]) -> Output {
    let (du, dv, k) = (x[0], x[1], x[2]);
    out(&[&DVec3::new(-k * 0.5 * du, k * 0.5 * dv, 1.0).normalize().to_array()])
}

/// The surface-gradient normal (Mikkelsen 2010), scale-free: n' = normalize(|det| n − grad)
/// is homogeneous of degree 2 in the screen derivatives, so it is evaluated with them
/// divided by the longer one; with no derivatives at all the surface keeps n.
fn surface_gradient(x: &[f64; RECORD]) -> Output {
    let (s, t, n) = (v3(x, 0), v3(x, 4), v3(x, 8));
    let largest = s.abs().max(t.abs()).max_element();
    if largest.is_nan() || largest <= 0.0 {
        return out(&[&n.to_array()]);
    }
    // The same scale-free form as the shader: the fallback cut of safe_normalize applies to
    // the rescaled vector, whose length does not depend on the pixel's world size.
    let (s, t) = (s / largest, t / largest);
    let (duv_x, duv_y, dh, k) = (DVec2::new(x[3], x[7]), DVec2::new(x[11], x[12]), DVec2::new(x[13], x[14]), x[15]);
    let texels_per_pixel = (duv_x.length() + duv_y.length()).max(1e-8);
    let world_per_texel = (s.length() + t.length()) / texels_per_pixel;
    let r1 = t.cross(n);
    let r2 = n.cross(s);
    let det = s.dot(r1);
    let sign = if det > 0.0 {
        1.0
    } else if det < 0.0 {
        -1.0
    } else {
        0.0
    };
    let grad = sign * k * world_per_texel * (dh.x * r1 + dh.y * r2);
    out(&[&safe_normalize(det.abs() * n - grad, n).to_array()])
}

/// The sign of det = s·(t × n) picks the gradient's orientation: derivatives that are (nearly)
/// parallel leave it to rounding.
fn surface_gradient_branch(x: &[f64; RECORD]) -> bool {
    let (s, t, n) = (v3(x, 0), v3(x, 4), v3(x, 8));
    let scale = s.length() * t.length() * n.length();
    scale > 0.0 && near(s.dot(t.cross(n)), 0.0, scale)
}

/// The harness's height field below the surface, as in `stress.comp`.
fn parallax_depth(scale: f64, uv: DVec2) -> f64 {
    let tau = std::f64::consts::TAU;
    let h = 0.5 + 0.25 * (tau * 3.0 * uv.x).sin() + 0.25 * (tau * 2.0 * uv.y).cos();
    scale * (1.0 - h)
}

/// The harness's record as the GPU's parallax parameters: p4 = (scale, min layers, max
/// layers, refinement steps), the mode a `mode::PARALLAX_*` value (any other refines by
/// bisection, as the shader's `mode != PARALLAX_OCCLUSION` branch does).
fn gpu_parallax(mode: u8, p4: DVec4) -> GpuParallax {
    use crate::render::constants::mode::{PARALLAX_OCCLUSION, PARALLAX_OFFSET, PARALLAX_STEEP};
    let mode = match mode {
        PARALLAX_OFFSET => ParallaxMode::Offset,
        PARALLAX_STEEP => ParallaxMode::Steep,
        PARALLAX_OCCLUSION => ParallaxMode::Occlusion,
        _ => ParallaxMode::Relief,
    };
    GpuParallax { mode, scale: p4.x, min_layers: p4.y, max_layers: p4.z, refine: p4.w as i32 }
}

fn parallax(x: &[f64; RECORD]) -> Output {
    let (uv0, mode, v, p4) = (DVec2::new(x[0], x[1]), x[2] as u8, v3(x, 4), DVec4::from_slice(&x[8..12]));
    let (uv, d) = gpu_hit(&|uv| parallax_depth(p4.x, uv), uv0, v, &gpu_parallax(mode, p4));
    out(&[&[uv.x, uv.y], &[d]])
}

fn parallax_self_shadow(x: &[f64; RECORD]) -> Output {
    let (uv, d, l, p4) = (DVec2::new(x[0], x[1]), x[2], v3(x, 4), DVec4::from_slice(&x[8..12]));
    // The mode does not enter the self-shadow.
    let lit = gpu_self_shadow(
        &|uv| parallax_depth(p4.x, uv),
        uv,
        d,
        l,
        &gpu_parallax(crate::render::constants::mode::PARALLAX_OCCLUSION, p4),
    );
    out(&[&[lit]])
}

fn shadow_project(m: &glam::DMat4, p: DVec3) -> DVec3 {
    let c = *m * p.extend(1.0);
    DVec3::new(0.5 + 0.5 * c.x / c.w, 0.5 - 0.5 * c.y / c.w, c.z / c.w)
}

/// The shadow receiver and whether it lies at one of its branches: the light's plane
/// (clip w = 1e-6, w a sum of terms |m_3j p_j|) or the edge-on cut of the receiver plane
/// (|det| = 1e-4 |s1| |s2|, a ratio of order 1). The twin takes s1 and s2 as differences of
/// projections, as the equation says; in f64 that loses nothing (the GPU's f32 takes them
/// from the clip-space difference instead, `shadow_project_delta`).
fn shadow_receiver_parts(x: &[f64; RECORD]) -> (Output, bool) {
    let m = glam::DMat4::from_cols_slice(&x[0..16]);
    let (texel, n, params, p) = (x[16], v3(x, 17), DVec4::from_slice(&x[20..24]), v3(x, 24));
    let clip_w = (m * p.extend(1.0)).w;
    let w_scale = m.row(3).abs().dot(p.abs().extend(1.0));
    let w_branch = near(clip_w, 1e-6, w_scale);
    if clip_w.is_nan() || clip_w <= 1e-6 {
        // On or behind the light's plane: no receiver (stress.comp writes zeros and false).
        return (out(&[&[0.0; 6], &[0.0]]), w_branch);
    }
    let w = texel * clip_w;
    let q = p + n * (params.y * w);
    let s = shadow_project(&m, q);
    let axis = if n.y.abs() < 0.9 { DVec3::Y } else { DVec3::X };
    let t = n.cross(axis).normalize();
    let b = n.cross(t);
    let s1 = shadow_project(&m, q + t * w) - s;
    let s2 = shadow_project(&m, q + b * w) - s;
    let det = s1.x * s2.y - s2.x * s1.y;
    let (l1, l2) = (s1.truncate().length(), s2.truncate().length());
    let g = if det.abs() <= 1e-4 * l1 * l2 {
        DVec2::ZERO
    } else {
        DVec2::new(s1.z * s2.y - s2.z * s1.y, s1.x * s2.z - s2.x * s1.z) / (det * params.z)
    };
    let det_branch = near(det.abs() / (l1 * l2).max(F32_TINY), 1e-4, 1.0);
    let bias = params.x * (g.x.abs() + g.y.abs());
    (out(&[&[s.x, s.y], &[s.z], &[bias], &[g.x, g.y], &[1.0]]), w_branch || det_branch)
}

fn shadow_receiver(x: &[f64; RECORD]) -> Output {
    shadow_receiver_parts(x).0
}

// --- the inputs ------------------------------------------------------------------------

fn gen_decode(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    put(&mut r, 0, &[rng.texel(), rng.texel(), rng.texel()]);
    if rng.chance(0.05) {
        // A float or 16-bit map can hold the exact middle: the zero vector.
        put(&mut r, 0, &[0.5, 0.5, rng.pick(&[0.5, 0.5000001, 1.0])]);
    }
    r
}

fn gen_decode_map(rng: &mut Rng, i: usize) -> Record {
    let mut r = gen_decode(rng, i);
    r[3] = (i % 6) as f32;
    r
}

fn gen_tangent_to_world(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    // Interpolated N and T: shorter than 1 between diverging vertex vectors.
    let n = vector(rng, 0.15) * if rng.chance(0.3) { rng.range(0.1, 1.0) } else { 1.0 };
    let t = match rng.below(8) {
        0 => n,                                           // T parallel to N: no bitangent
        1 => Vec3::from_array(rng.pick(SPECIAL_VECTORS)), // zero-area uv triangles
        _ => (rng.unit() - n * rng.unit().dot(n)) * rng.range(0.5, 1.0),
    };
    let ts = match rng.below(6) {
        0 => Vec3::from_array(rng.pick(SPECIAL_VECTORS)),
        _ => Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(0.0, 1.0)),
    };
    put(&mut r, 0, &n.to_array());
    r[3] = rng.pick(&[1.0, -1.0]);
    put(&mut r, 4, &t.to_array());
    put(&mut r, 8, &ts.to_array());
    r
}

fn gen_to_tangent_space(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let n = rng.unit();
    let t = n.any_orthonormal_vector();
    let x = vector(rng, 0.2) * rng.log(1e-6, 1e6);
    put(&mut r, 0, &x.to_array());
    put(&mut r, 4, &t.to_array());
    put(&mut r, 8, &n.cross(t).to_array());
    put(&mut r, 12, &n.to_array());
    r
}

fn colour(rng: &mut Rng) -> [f32; 3] {
    if rng.chance(0.2) {
        rng.pick(&[[0.0; 3], [1.0; 3], [1e-6, 0.0, 1.0], [4.0, 8.0, 16.0]])
    } else {
        [rng.f(), rng.f(), rng.f()]
    }
}

fn gen_lambert(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let n = vector(rng, 0.1);
    let l = related(rng, n, n);
    put(&mut r, 0, &n.to_array());
    put(&mut r, 4, &l.to_array());
    put(&mut r, 8, &colour(rng));
    put(&mut r, 12, &colour(rng));
    r
}

fn gen_specular(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let n = vector(rng, 0.1);
    let v = if rng.chance(0.2) {
        {
            let deg = rng.pick(&[89.9, 89.99]);
            at_angle(rng, n.normalize_or(Vec3::Z), deg)
        }
    } else {
        rng.unit()
    };
    let l = related(rng, n, v);
    put(&mut r, 0, &n.to_array());
    put(&mut r, 4, &l.to_array());
    put(&mut r, 8, &v.to_array());
    put(&mut r, 12, &colour(rng));
    r[15] = shininess(rng);
    put(&mut r, 16, &colour(rng));
    r
}

fn gen_gloss(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    r[0] = if rng.chance(0.5) { rng.texel() } else { rng.f() };
    r
}

fn gen_fresnel(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    // cos θ over [-1, 1], with the view angles up to 89.99° (cos 1.7e-4) and beyond.
    r[0] = match rng.below(4) {
        0 => rng.pick(&[-1.0, 0.0, 1e-6, 89.99f32.to_radians().cos(), 1.0]),
        _ => rng.range(-1.0, 1.0),
    };
    r[1] = if rng.chance(0.1) { rng.pick(&[1.0, 1.0001, 3.0]) } else { rng.range(1.0, 3.0) };
    r
}

fn gen_reflect_refract(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let n = rng.unit();
    let v = match rng.below(5) {
        0 => {
            let deg = rng.pick(&[0.0, 89.9, 89.99, 90.0]);
            at_angle(rng, n, deg)
        }
        1 => Vec3::from_array(rng.pick(SPECIAL_VECTORS)),
        _ => {
            let deg = rng.range(0.0, 90.0);
            at_angle(rng, n, deg)
        }
    };
    put(&mut r, 0, &v.to_array());
    put(&mut r, 4, &n.to_array());
    r[7] = if rng.chance(0.1) { rng.pick(&[1.0, 1.0001, 3.0]) } else { rng.range(1.0, 3.0) };
    r
}

fn gen_attenuation(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let mut k = || if rng.chance(0.3) { rng.pick(&[0.0, 1e-6, 1.0, 1e4]) } else { rng.f() };
    let k = [k(), k(), k()];
    put(&mut r, 0, &k);
    r[3] = if rng.chance(0.2) { rng.pick(&[0.0, 1e-30, 1e10, 1e18]) } else { rng.log(1e-4, 1e7) };
    r
}

fn gen_spot_cone(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let dir = rng.unit();
    let outer = rng.range(0.0, 1.0);
    let inner = if rng.chance(0.2) { outer } else { rng.range(outer, 1.0) };
    let angle = outer.acos().to_degrees();
    let l = if rng.chance(0.3) { -at_angle(rng, dir, angle) } else { vector(rng, 0.1) };
    put(&mut r, 0, &dir.to_array());
    put(&mut r, 4, &l.to_array());
    put(&mut r, 8, &[inner, outer]);
    r
}

fn gen_uv_transform(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let a = rng.range(0.0, std::f32::consts::TAU);
    let uv = if rng.chance(0.2) { [rng.range(-1e4, 1e4), rng.range(-1e4, 1e4)] } else { [rng.f(), rng.f()] };
    put(&mut r, 0, &uv);
    put(&mut r, 2, &[a.cos(), a.sin()]);
    put(&mut r, 4, &[rng.log(1e-3, 1e3), rng.log(1e-3, 1e3), rng.range(-10.0, 10.0), rng.range(-10.0, 10.0)]);
    r
}

fn gen_bump_differences(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let mut diff = || if rng.chance(0.2) { rng.pick(&[0.0, 1.0, -1.0, 1.0 / 255.0]) } else { rng.range(-1.0, 1.0) };
    let (du, dv) = (diff(), diff());
    let k = if rng.chance(0.2) { rng.pick(&[0.0, 1e-6, 1e4]) } else { rng.log(0.01, 100.0) };
    put(&mut r, 0, &[du, dv, k]);
    r
}

fn gen_surface_gradient(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let n = rng.unit();
    // Screen derivatives of position: a pixel's footprint, from 1e-20 (a far, tiny object) to
    // 1e3 (grazing), or degenerate (zero, parallel).
    let size = rng.pick(&[1e-20, 1e-12, 1e-6, 1e-3, 1.0, 1e3]) * rng.range(0.5, 2.0);
    let tangent = |rng: &mut Rng| (rng.unit() - n * rng.unit().dot(n)) * size;
    let s = tangent(rng);
    let t = match rng.below(10) {
        0 => Vec3::ZERO,
        1 => s * 0.5,
        _ => tangent(rng),
    };
    let s = if rng.chance(0.05) { Vec3::ZERO } else { s };
    let texels = rng.log(1e-3, 1e3);
    let duv = [rng.range(-1.0, 1.0) * texels, rng.range(-1.0, 1.0) * texels];
    let duv2 = [rng.range(-1.0, 1.0) * texels, rng.range(-1.0, 1.0) * texels];
    let dh = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
    put(&mut r, 0, &s.to_array());
    r[3] = duv[0];
    put(&mut r, 4, &t.to_array());
    r[7] = duv[1];
    put(&mut r, 8, &n.to_array());
    put(&mut r, 11, &duv2);
    put(&mut r, 13, &dh);
    r[15] = if rng.chance(0.2) { rng.pick(&[0.0, 1e4]) } else { rng.log(0.01, 100.0) };
    r
}

fn parallax_params(rng: &mut Rng) -> [f32; 4] {
    let scale = if rng.chance(0.1) { rng.pick(&[1e-6, 0.5]) } else { rng.range(0.01, 0.1) };
    let min_layers = rng.pick(&[1.0, 4.0, 8.0, 16.0]);
    let max_layers = min_layers * rng.pick(&[1.0, 2.0, 4.0]);
    [scale, max_layers, min_layers, rng.pick(&[0.0, 1.0, 5.0, 8.0])]
}

fn gen_parallax(rng: &mut Rng, i: usize) -> Record {
    use crate::render::constants::mode::{PARALLAX_OCCLUSION, PARALLAX_OFFSET, PARALLAX_RELIEF, PARALLAX_STEEP};
    let mut r = [0.0; RECORD];
    let mode = f32::from([PARALLAX_OFFSET, PARALLAX_STEEP, PARALLAX_OCCLUSION, PARALLAX_RELIEF][i % 4]);
    let v = match rng.below(4) {
        0 => {
            let deg = rng.pick(&[0.0, 89.0, 89.9, 89.99, 90.0]);
            at_angle(rng, Vec3::Z, deg)
        }
        _ => {
            let deg = rng.range(0.0, 89.0);
            at_angle(rng, Vec3::Z, deg)
        }
    };
    put(&mut r, 0, &[rng.f(), rng.f(), mode]);
    put(&mut r, 4, &v.to_array());
    put(&mut r, 8, &parallax_params(rng));
    r
}

fn gen_self_shadow(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let p = parallax_params(rng);
    let l = match rng.below(4) {
        0 => {
            let deg = rng.pick(&[0.0, 89.9, 89.99, 90.0, 120.0]);
            at_angle(rng, Vec3::Z, deg)
        }
        _ => {
            let deg = rng.range(0.0, 89.0);
            at_angle(rng, Vec3::Z, deg)
        }
    };
    let d = if rng.chance(0.1) { 0.0 } else { p[0] * rng.f() };
    put(&mut r, 0, &[rng.f(), rng.f(), d]);
    put(&mut r, 4, &l.to_array());
    put(&mut r, 8, &p);
    r
}

fn gen_shadow_receiver(rng: &mut Rng, _: usize) -> Record {
    let mut r = [0.0; RECORD];
    let size = rng.pick(&[256.0, 1024.0, 2048.0, 8192.0]);
    let eye = rng.unit() * rng.log(1.0, 1e3);
    let target = eye + rng.unit() * rng.log(0.5, 50.0);
    let view = Mat4::look_at_rh(eye, target, if rng.chance(0.5) { Vec3::Y } else { Vec3::X });
    let forward = (target - eye).normalize_or(Vec3::Z);
    let (proj, texel, p) = if rng.chance(0.5) {
        // A directional light's box: radius 0.5 .. 500, depth range 4 radii.
        let radius = rng.log(0.5, 500.0);
        let proj = Mat4::orthographic_rh(-radius, radius, -radius, radius, 0.0, 4.0 * radius);
        let side = forward.any_orthonormal_vector();
        let up = forward.cross(side);
        let p = eye
            + forward * rng.range(0.01, 3.99) * radius
            + side * rng.range(-1.0, 1.0) * radius
            + up * rng.range(-1.0, 1.0) * radius;
        (proj, 2.0 * radius / size, p)
    } else {
        // A spot or cube face: 90° (plus a guard band), near 0.05; the receiver anywhere in
        // the cone, or exactly on the light's plane (clip w = 0).
        let fov = rng.range(0.3, 1.7);
        let near = rng.pick(&[0.01, 0.05, 0.5]);
        let proj = Mat4::perspective_rh(fov, 1.0, near, 100.0);
        let dist = if rng.chance(0.05) { 0.0 } else { rng.log(near, 100.0) };
        let side = forward.any_orthonormal_vector();
        let up = forward.cross(side);
        let spread = (fov * 0.5).tan() * dist.max(1e-3);
        let p = eye + forward * dist + side * rng.range(-1.0, 1.0) * spread + up * rng.range(-1.0, 1.0) * spread;
        (proj, 2.0 * (fov * 0.5).tan() / size, p)
    };
    let m = proj * view;
    // The receiver's normal faces the light, up to 89.99° from it, or any way at all.
    let to_light = (eye - p).normalize_or(Vec3::Z);
    let n = match rng.below(4) {
        0 => {
            let deg = rng.pick(&[0.0, 60.0, 89.9, 89.99]);
            at_angle(rng, to_light, deg)
        }
        1 => rng.unit(),
        _ => {
            let deg = rng.range(0.0, 85.0);
            at_angle(rng, to_light, deg)
        }
    };
    put(&mut r, 0, &m.to_cols_array());
    r[16] = texel;
    put(&mut r, 17, &n.to_array());
    put(&mut r, 20, &[rng.range(0.5, 2.0), rng.range(0.0, 2.0), size, 0.0]);
    put(&mut r, 24, &p.to_array());
    r
}

/// Every function the harness checks, in table order.
pub(crate) fn all() -> Vec<Function> {
    const ONE: &[(usize, usize)] = &[(0, 1)];
    const VEC2: &[(usize, usize)] = &[(0, 2)];
    const VEC3: &[(usize, usize)] = &[(0, 3)];
    vec![
        Function {
            name: "decode_normal (RGB8, object space)",
            define: "F_DECODE_NORMAL",
            stride: 1,
            groups: VEC3,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_decode,
            twin: decode_normal,
            at_branch: no_branch,
        },
        Function {
            name: "decode_normal_map (xyz / xy / octahedral, green up / down)",
            define: "F_DECODE_NORMAL_MAP",
            stride: 1,
            groups: VEC3,
            discrete: &[3],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_decode_map,
            twin: decode_normal_map,
            at_branch: no_branch,
        },
        Function {
            name: "tangent_to_world (TBN, B = w N x T)",
            define: "F_TANGENT_TO_WORLD",
            stride: 3,
            groups: VEC3,
            discrete: &[3],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_tangent_to_world,
            twin: tangent_to_world,
            at_branch: no_branch,
        },
        Function {
            name: "to_tangent_space",
            define: "F_TO_TANGENT_SPACE",
            stride: 4,
            groups: VEC3,
            discrete: &[],
            floor: |x| v3(x, 0).abs().max_element().max(1e-30),
            bound: 1e-5,
            generate: gen_to_tangent_space,
            twin: to_tangent_space,
            at_branch: no_branch,
        },
        Function {
            name: "lambert",
            define: "F_LAMBERT",
            stride: 4,
            groups: VEC3,
            discrete: &[],
            floor: |x| (v3(x, 8) * v3(x, 12)).abs().max_element().max(1e-30),
            bound: 1e-5,
            generate: gen_lambert,
            twin: lambert,
            at_branch: no_branch,
        },
        Function {
            name: "phong_specular",
            define: "F_PHONG",
            stride: 5,
            groups: VEC3,
            discrete: &[],
            floor: |x| (v3(x, 12) * v3(x, 16)).abs().max_element().max(1e-30),
            bound: 1e-4,
            generate: gen_specular,
            twin: phong,
            at_branch: |x| specular_branch(x, false),
        },
        Function {
            name: "blinn_phong_specular",
            define: "F_BLINN_PHONG",
            stride: 5,
            groups: VEC3,
            discrete: &[],
            floor: |x| (v3(x, 12) * v3(x, 16)).abs().max_element().max(1e-30),
            bound: 1e-4,
            generate: gen_specular,
            twin: blinn_phong,
            at_branch: |x| specular_branch(x, true),
        },
        Function {
            name: "gloss_to_exponent",
            define: "F_GLOSS_TO_EXPONENT",
            stride: 1,
            groups: ONE,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_gloss,
            twin: gloss_to_exponent,
            at_branch: no_branch,
        },
        Function {
            name: "schlick_fresnel",
            define: "F_FRESNEL",
            stride: 1,
            groups: ONE,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_fresnel,
            twin: fresnel,
            at_branch: no_branch,
        },
        Function {
            name: "reflection / refraction_direction",
            define: "F_REFLECT_REFRACT",
            stride: 2,
            groups: &[(0, 3), (4, 3)],
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_reflect_refract,
            twin: reflect_refract,
            at_branch: refract_branch,
        },
        Function {
            name: "attenuation",
            define: "F_ATTENUATION",
            stride: 1,
            groups: ONE,
            discrete: &[],
            floor: |_| 1e-30,
            bound: 1e-5,
            generate: gen_attenuation,
            twin: attenuation,
            at_branch: no_branch,
        },
        Function {
            name: "spot_cone",
            define: "F_SPOT_CONE",
            stride: 3,
            groups: ONE,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-4,
            generate: gen_spot_cone,
            twin: spot_cone,
            at_branch: no_branch,
        },
        Function {
            name: "uv_transform",
            define: "F_UV_TRANSFORM",
            stride: 2,
            groups: VEC2,
            discrete: &[],
            floor: |_| 1e-6,
            bound: 1e-5,
            generate: gen_uv_transform,
            twin: uv_transform,
            at_branch: no_branch,
        },
        Function {
            name: "bump_from_differences",
            define: "F_BUMP_DIFFERENCES",
            stride: 1,
            groups: VEC3,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-5,
            generate: gen_bump_differences,
            twin: bump_differences,
            at_branch: no_branch,
        },
        Function {
            name: "surface_gradient_normal",
            define: "F_SURFACE_GRADIENT",
            stride: 4,
            groups: VEC3,
            discrete: &[],
            floor: |_| 1.0,
            bound: 1e-4,
            generate: gen_surface_gradient,
            twin: surface_gradient,
            at_branch: surface_gradient_branch,
        },
        Function {
            name: "parallax_hit (offset, steep, occlusion, relief)",
            define: "F_PARALLAX",
            stride: 3,
            groups: &[(0, 2), (2, 1)],
            discrete: &[2, 9, 10, 11],
            floor: |_| 1e-3,
            bound: 1e-4,
            generate: gen_parallax,
            twin: parallax,
            at_branch: no_branch,
        },
        Function {
            name: "parallax_self_shadow",
            define: "F_PARALLAX_SELF_SHADOW",
            stride: 3,
            groups: ONE,
            discrete: &[9, 10, 11],
            floor: |_| 1.0,
            bound: 1e-4,
            generate: gen_self_shadow,
            twin: parallax_self_shadow,
            at_branch: no_branch,
        },
        Function {
            name: "shadow_receiver (project, receiver plane, bias)",
            define: "F_SHADOW_RECEIVER",
            stride: 7,
            groups: &[(0, 2), (2, 1), (3, 1), (4, 2), (6, 1)],
            discrete: &[22],
            floor: |_| 1e-6,
            bound: 1e-3,
            generate: gen_shadow_receiver,
            twin: shadow_receiver,
            at_branch: |x| shadow_receiver_parts(x).1,
        },
    ]
}
