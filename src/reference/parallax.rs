//! Exact parallax: where the view ray meets the height field, in f64.
//!
//! The height field is the GPU's (`glsl/parallax.glsl`): in the tangent frame, with uv as the
//! horizontal units, the surface point at `uv` lies `D(uv) = scale · (1 − h(uv))` below the
//! surface, `h` the height map sampled bilinearly. The ray entering at `uv0` with unit
//! tangent-space direction `v` to the eye is at depth `d` at `uv0 + d · (−v.x, v.y) / v.z`;
//! the hit is the first `d` with `d ≥ D(uv(d))`, found by a fine march (a step of 1/4096 of the
//! depth range, far finer than a texel along the ray for any view above 1°) and 60 bisection
//! steps of the bracket — exact to f64 for the sampled (bilinear) surface. That is `truth`'s.
//!
//! `match` evaluates the GPU's own modes instead ([`gpu_hit`], [`gpu_self_shadow`]:
//! `parallax.glsl` line by line — offset limiting, the layered march with its view-dependent
//! layer count, secant or bisection refinement, the self-shadow), with the height read
//! through the entry uv's footprint as the shader's `textureGrad` reads it.

use glam::{DVec2, DVec3};

use crate::scene::{Parallax, ParallaxMode};

/// What the GPU's parallax reads of a material (its `parallax` uniform and mode), as floats
/// the way the shader holds them: the stability harness feeds it values no material has.
#[derive(Clone, Copy, Debug)]
pub struct GpuParallax {
    /// The mode (`PARALLAX_MODE`).
    pub mode: ParallaxMode,
    /// Depth of the deepest point, uv units.
    pub scale: f64,
    /// Layers head-on.
    pub min_layers: f64,
    /// Layers at grazing angles.
    pub max_layers: f64,
    /// Refinement steps (none when at most 0).
    pub refine: i32,
}

impl From<&Parallax> for GpuParallax {
    fn from(p: &Parallax) -> Self {
        Self {
            mode: p.mode,
            scale: f64::from(p.scale),
            min_layers: f64::from(p.min_layers),
            max_layers: f64::from(p.max_layers),
            refine: p.refine as i32,
        }
    }
}

impl GpuParallax {
    /// `mix(max_layers, min_layers, t)`: the layer count for a direction whose normal part is t.
    fn layers(&self, t: f64) -> f64 {
        mix(self.max_layers, self.min_layers, t)
    }
}

/// GLSL's `mix`, in its defined form `a (1 − t) + b t` (its rounding decides where `int()`
/// truncates the layer count).
fn mix(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

/// The GPU's hit (`parallax_hit`) in mode `px.mode`: the uv and the depth.
pub fn gpu_hit(depth: &dyn Fn(DVec2) -> f64, uv0: DVec2, v: DVec3, px: &GpuParallax) -> (DVec2, f64) {
    let scale = px.scale;
    let vz = v.z.max(0.02);
    if px.mode == ParallaxMode::Offset {
        let d = depth(uv0);
        return (uv0 + d * DVec2::new(-v.x, v.y), d);
    }
    let p = DVec2::new(-v.x, v.y) / vz;
    let step = scale / px.layers(vz);
    let (mut d0, mut d1) = (0.0, 0.0);
    let mut f0 = -depth(uv0);
    let mut f1 = f0;
    for _ in 0..256 {
        if f1 >= 0.0 {
            break;
        }
        d0 = d1;
        f0 = f1;
        d1 = (d1 + step).min(scale);
        f1 = d1 - depth(uv0 + d1 * p);
        if d1 >= scale {
            break;
        }
    }
    let mut d = d1;
    if f0 < 0.0 && f1 >= 0.0 && px.mode != ParallaxMode::Steep {
        let occlusion = px.mode == ParallaxMode::Occlusion;
        for _ in 0..px.refine {
            let t = if occlusion { f0 / (f0 - f1) } else { 0.5 };
            let dm = mix(d0, d1, t);
            let fm = dm - depth(uv0 + dm * p);
            if fm < 0.0 {
                (d0, f0) = (dm, fm);
            } else {
                (d1, f1) = (dm, fm);
            }
        }
        d = if occlusion { mix(d0, d1, f0 / (f0 - f1).min(-1e-12)) } else { 0.5 * (d0 + d1) };
    }
    (uv0 + d * p, d)
}

/// Depth, as a fraction of the scale, by which an occluder above the light's ray darkens the
/// GPU's self-shadow fully (`PARALLAX_PENUMBRA` in `parallax.glsl`).
pub const PENUMBRA: f64 = 1.0 / 64.0;

/// The GPU's self-shadow (`parallax_self_shadow`): the light reaching the hit at `uv`,
/// depth `d`, along tangent-space `l`, in [0, 1]: hard, with its edge spread over
/// [`PENUMBRA`] of the depth scale.
pub fn gpu_self_shadow(depth: &dyn Fn(DVec2) -> f64, uv: DVec2, d: f64, l: DVec3, px: &GpuParallax) -> f64 {
    if l.z <= 0.0 || d <= 0.0 {
        return 1.0;
    }
    let q = DVec2::new(l.x, -l.y) / l.z.max(0.02);
    // int(mix(params.z, params.y, l.z)): truncated, as GLSL's int() does.
    let n = px.layers(l.z) as i32;
    let mut above: f64 = 0.0;
    for k in 1..=n {
        let s = d * f64::from(k) / f64::from(n);
        above = above.max((d - s) - depth(uv + s * q));
    }
    1.0 - (above / (PENUMBRA * px.scale)).clamp(0.0, 1.0)
}

/// The hit of the ray entering at `uv0` along tangent-space `v` (unit, toward the eye):
/// the uv there and its depth. `depth(uv)` is `D`, at most `scale`.
pub fn hit(depth: &dyn Fn(DVec2) -> f64, uv0: DVec2, v: DVec3, scale: f64) -> (DVec2, f64) {
    // The GPU cuts the ray off at v.z = 0.02 (about 1.1° above the tangent plane); so does this.
    let p = DVec2::new(-v.x, v.y) / v.z.max(0.02);
    let f = |d: f64| d - depth(uv0 + d * p);
    const STEPS: u32 = 4096;
    let mut d0 = 0.0;
    if f(0.0) >= 0.0 {
        return (uv0, 0.0);
    }
    for k in 1..=STEPS {
        let d1 = scale * f64::from(k) / f64::from(STEPS);
        let f1 = f(d1);
        if f1 >= 0.0 {
            let (mut lo, mut hi) = (d0, d1);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 { lo = mid } else { hi = mid }
            }
            let d = 0.5 * (lo + hi);
            return (uv0 + d * p, d);
        }
        d0 = d1;
    }
    (uv0 + scale * p, scale)
}

/// Whether the height field hides the light along tangent-space `l` (unit, toward the light)
/// from the hit at `uv` and depth `d`: the ray up toward the light passes below the surface
/// somewhere before it leaves the height field (hard self-shadowing, the truth the GPU's soft
/// shadow approximates).
pub fn shadowed(depth: &dyn Fn(DVec2) -> f64, uv: DVec2, d: f64, l: DVec3) -> bool {
    if l.z <= 0.0 || d <= 0.0 {
        return false;
    }
    let q = DVec2::new(l.x, -l.y) / l.z.max(0.02);
    const STEPS: u32 = 2048;
    // Skip the first step: the hit itself lies on the surface.
    (2..=STEPS).any(|k| {
        let s = d * f64::from(k) / f64::from(STEPS);
        depth(uv + s * q) < d - s - 1e-9 * d
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_field_at_depth_c_is_hit_at_c() {
        let c = 0.03;
        let v = DVec3::new(0.5, -0.3, 0.8).normalize();
        let (uv, d) = hit(&|_| c, DVec2::new(0.2, 0.7), v, 0.05);
        assert!((d - c).abs() < 1e-12);
        let want = DVec2::new(0.2, 0.7) + c * DVec2::new(-v.x, v.y) / v.z;
        assert!((uv - want).length() < 1e-12, "{uv} vs {want}");
    }

    #[test]
    fn a_step_hides_what_lies_behind_it() {
        // A wall (depth 0) for u > 0.5, a floor at depth 0.05 before it: a ray entering at
        // u = 0.45 heading toward +u meets the wall's face at u = 0.5 before the floor.
        let depth = |uv: DVec2| if uv.x > 0.5 { 0.0 } else { 0.05 };
        let v = DVec3::new(-1.0, 0.0, 1.0).normalize(); // the eye is toward -u: the ray goes +u
        let (uv, d) = hit(&depth, DVec2::new(0.45, 0.5), v, 0.05);
        assert!((uv.x - 0.5).abs() < 1e-6 && (d - 0.05).abs() < 1e-6, "{uv} {d}");
        // And the floor just before the wall is in the wall's shadow for a light beyond it.
        assert!(shadowed(&depth, DVec2::new(0.48, 0.5), 0.05, DVec3::new(1.0, 0.0, 1.0).normalize()));
        assert!(!shadowed(&depth, DVec2::new(0.48, 0.5), 0.05, DVec3::new(-1.0, 0.0, 1.0).normalize()));
    }
}
