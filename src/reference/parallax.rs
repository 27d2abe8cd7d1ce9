//! Exact parallax: where the view ray meets the height field, in f64.
//!
//! The height field is the GPU's (`glsl/parallax.glsl`): in the tangent frame, with uv as the
//! horizontal units, the surface point at `uv` lies `D(uv) = scale · (1 − h(uv))` below the
//! surface, `h` the height map sampled bilinearly. The ray entering at `uv0` with unit
//! tangent-space direction `v` to the eye is at depth `d` at `uv0 + d · (−v.x, v.y) / v.z`;
//! the hit is the first `d` with `d ≥ D(uv(d))`, found by a fine march (a step of 1/4096 of the
//! depth range, far finer than a texel along the ray for any view above 1°) and 60 bisection
//! steps of the bracket — exact to f64 for the sampled (bilinear) surface.

use glam::{DVec2, DVec3};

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
