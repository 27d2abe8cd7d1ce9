//! `match`'s shadows: the GPU's shadow-map algorithm in f64, so the GPU against `match` on a
//! shadowed scene measures precision, not the difference between a filtered shadow map and
//! an exact shadow ray (which `truth` keeps).
//!
//! The maps are fitted to the frame by the renderer's own code ([`shadow::fit`], from the
//! objects' bounding spheres and the camera's culling, as a frame computes them), so every
//! layer has the GPU's projection and texel grid. Each texel holds the depth of the nearest
//! caster through its centre — what rasterisation writes there — found by a ray against
//! the scene's BVH: from the light for spot and point lights, along the whole line for an
//! orthographic cascade (the pass clamps depth, so casters in front of the near plane write
//! 0), both faces, alpha-tested casters only where their test passes (at level 0, where the
//! GPU's pass reads the level its footprint in the map selects). Stored as f32, as `D32`.
//!
//! The lookups are `shadow.glsl`'s line by line: the normal offset, the receiver plane's
//! depth slope per texel and the bias it gives, the kernels (one hardware lookup, N×N of
//! them, the rotated Poisson disk with the same per-pixel noise), each hardware lookup a
//! bilinear blend of four `ref ≤ depth` compares with a white border, the cascade chosen by
//! view depth and blended over the last tenth, a cube face by the major axis.

use glam::{DMat4, DVec2, DVec3, DVec4, Mat4};

use super::{Tri, blocks_light, bvh};
use crate::render::shadow::{self, FitInputs, SlotFit, Sphere};
use crate::scene::{Light, Scene, ShadowFilter};

/// The fitted maps of a frame of `scene` at an aspect ratio.
pub(super) struct ShadowMaps {
    /// Per scene light (`Scene::lights` order): its map, if it casts shadows.
    lights: Vec<Option<LightMap>>,
    eye: DVec3,
    forward: DVec3,
}

struct LightMap {
    fit: SlotFit,
    /// Per layer, `size²` depths, row 0 at `v = 0` (the top row the pass's flipped viewport
    /// writes).
    depths: Vec<Vec<f32>>,
    /// A point light's position relative to the eye (the cube's faces are chosen from it).
    position: DVec3,
}

/// Interleaved gradient noise (Jimenez 2014) at pixel centre `frag` (`shadow_noise`), in
/// f32 as the shader computes it: the outer `fract` multiplies the inner one's rounding by 53,
/// so f64 would rotate the disk differently.
fn noise(frag: DVec2) -> f64 {
    let d = frag.x as f32 * 0.06711056f32 + frag.y as f32 * 0.00583715f32;
    f64::from((52.982_92_f32 * d.fract()).fract())
}

const POISSON_DISK: [[f64; 2]; 16] = [
    [-0.94201624, -0.39906216],
    [0.94558609, -0.76890725],
    [-0.09418410, -0.92938870],
    [0.34495938, 0.29387760],
    [-0.91588581, 0.45771432],
    [-0.81544232, -0.87912464],
    [-0.38277543, 0.27676845],
    [0.97484398, 0.75648379],
    [0.44323325, -0.97511554],
    [0.53742981, -0.47373420],
    [-0.26496911, -0.41893023],
    [0.79197514, 0.19090188],
    [-0.24188840, 0.99706507],
    [-0.81409955, 0.91437590],
    [0.19984126, 0.78641367],
    [0.14383161, -0.14100790],
];

impl ShadowMaps {
    /// Fits and renders the maps of every shadow-casting light of `scene`, seen at `aspect`.
    pub fn new(scene: &Scene, tris: &[Tri], bvh: &bvh::Bvh, aspect: f64) -> ShadowMaps {
        let eye = scene.camera.eye;
        let spheres = object_spheres(scene);
        let view_proj = scene.camera.projection(aspect as f32) * crate::render::uniforms::view_rotation(scene);
        let planes = crate::render::draws::frustum_planes(&view_proj);
        let visible: Vec<bool> = spheres
            .iter()
            .map(|s| crate::render::draws::visible(&planes, (s.center - eye).as_vec3(), s.radius as f32))
            .collect();
        let fits = shadow::fit(&FitInputs { scene, aspect: aspect as f32, spheres: &spheres, visible: &visible });
        // Packed slot k is scene light order[k] (the stable sort of `packed_lights`).
        let mut order: Vec<usize> = (0..scene.lights.len()).collect();
        order.sort_by_key(|&i| scene.lights[i].kind_index());
        let mut lights: Vec<Option<LightMap>> = (0..scene.lights.len()).map(|_| None).collect();
        let mesh_planes: Vec<Option<DVec4>> = scene.objects.iter().map(|o| shadow::mesh_plane(&o.mesh)).collect();
        for fit in fits {
            let index = order[fit.slot];
            let light = &scene.lights[index];
            // The casters the GPU leaves out of this light's passes stay out of its maps here.
            let idle = shadow::idle_casters(scene, light, &spheres, &visible, |k| mesh_planes[k]);
            let depths = fit
                .views
                .iter()
                .map(|v| render_layer(scene, tris, bvh, light, &v.world, fit.shadow.size, &idle))
                .collect();
            let position = match *light {
                Light::Point { position, .. } | Light::Spot { position, .. } => position - eye,
                Light::Directional { .. } => DVec3::ZERO,
            };
            lights[index] = Some(LightMap { fit, depths, position });
        }
        ShadowMaps { lights, eye, forward: (scene.camera.target - eye).normalize_or(DVec3::NEG_Z) }
    }

    /// Light `i`'s visibility at world point `p` with unit geometric normal `n` (facing the
    /// interpolated normal's side), for the pixel whose centre is `frag` (`shadow_visibility`).
    pub fn visibility(&self, i: usize, p: DVec3, n: DVec3, frag: DVec2) -> f64 {
        let Some(map) = &self.lights[i] else { return 1.0 };
        let p = p - self.eye;
        if map.fit.cube {
            return map.cube(p, n, frag);
        }
        map.cascades(p, n, p.dot(self.forward), frag)
    }
}

impl LightMap {
    fn cascades(&self, p: DVec3, n: DVec3, depth: f64, frag: DVec2) -> f64 {
        let u = &self.fit.uniform;
        let layers = self.fit.layers() as usize;
        let splits = u.splits.map(f64::from);
        let (mut c, mut start, mut end) = (0, 0.0, splits[0]);
        for (k, &split) in splits.iter().enumerate().take(layers).skip(1) {
            if depth > end {
                c = k;
                start = end;
                end = split;
            }
        }
        if depth > end {
            return 1.0;
        }
        let mut t = 0.0;
        if layers > 1 && c < layers - 1 {
            let band = 0.1 * (end - start);
            t = ((depth - (end - band)) / band).clamp(0.0, 1.0);
        }
        let v = self.lookup(c, f64::from(u.texel[c]), p, n, frag);
        if t > 0.0 {
            return v + (self.lookup(c + 1, f64::from(u.texel[c + 1]), p, n, frag) - v) * t;
        }
        v
    }

    fn cube(&self, p: DVec3, n: DVec3, frag: DVec2) -> f64 {
        let d = p - self.position;
        let a = d.abs();
        let face = if a.x >= a.y && a.x >= a.z {
            if d.x >= 0.0 { 0 } else { 1 }
        } else if a.y >= a.z {
            if d.y >= 0.0 { 2 } else { 3 }
        } else if d.z >= 0.0 {
            4
        } else {
            5
        };
        self.lookup(face, f64::from(self.fit.uniform.texel[0]), p, n, frag)
    }

    /// `shadow_lookup`: layer `layer` at eye-relative `p`.
    fn lookup(&self, layer: usize, texel: f64, p: DVec3, n: DVec3, frag: DVec2) -> f64 {
        let m = self.fit.uniform.view_proj[layer].as_dmat4();
        let [bias_texels, offset_texels, size, _] = self.fit.uniform.params.map(f64::from);
        // shadow_receiver
        let clip_w = (m * p.extend(1.0)).w;
        if clip_w.is_nan() || clip_w <= 1e-6 {
            return 1.0;
        }
        let w = texel * clip_w;
        let c = m * (p + n * (offset_texels * w)).extend(1.0);
        let s = DVec3::new(0.5 + 0.5 * c.x / c.w, 0.5 - 0.5 * c.y / c.w, c.z / c.w);
        let g = receiver_slope(&m, c, n, w, size);
        let bias = bias_texels * (g.x.abs() + g.y.abs());
        // shadow_filter
        let depths = &self.depths[layer];
        let tap = |uv: DVec2, reference: f64| compare_bilinear(depths, self.fit.shadow.size, uv, reference);
        match self.fit.shadow.filter {
            ShadowFilter::Hardware => tap(s.truncate(), s.z - bias),
            ShadowFilter::Poisson => {
                let a = std::f64::consts::TAU * noise(frag);
                let (sin, cos) = a.sin_cos();
                let sum: f64 = POISSON_DISK
                    .iter()
                    .map(|&[x, y]| {
                        let o = DVec2::new(cos * x - sin * y, sin * x + cos * y) * 2.5;
                        tap(s.truncate() + o / size, s.z + g.dot(o) - bias)
                    })
                    .sum();
                sum / 16.0
            }
            f => {
                let k: i32 = match f {
                    ShadowFilter::Pcf3 => 1,
                    ShadowFilter::Pcf5 => 2,
                    _ => 3,
                };
                // The (N + 1)² texels under N × N lookups a texel apart, weighted as those
                // weigh them, compared in 2 × 2 blocks against the plane at each block's
                // centre (the shader's gathers).
                let t = s.truncate() * size - 0.5;
                let base = t.floor();
                let f = t - base;
                let n = self.fit.shadow.size;
                let weight = |m: i32, f: f64| match m {
                    m if m == -k => 1.0 - f,
                    m if m == k + 1 => f,
                    _ => 1.0,
                };
                let mut sum = 0.0;
                for by in (-k..=k).step_by(2) {
                    for bx in (-k..=k).step_by(2) {
                        let b = DVec2::new(f64::from(bx), f64::from(by));
                        let reference = s.z + g.dot(b + 0.5 - f) - bias;
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let (i, j) = (base.x as i64 + i64::from(bx + dx), base.y as i64 + i64::from(by + dy));
                            sum += weight(bx + dx, f.x) * weight(by + dy, f.y) * lit(depths, n, i, j, reference);
                        }
                    }
                }
                sum / f64::from((2 * k + 1) * (2 * k + 1))
            }
        }
    }
}

/// `shadow_project_delta` and `shadow_receiver_slope`: the receiver plane's depth change per
/// texel step in u and v.
fn receiver_slope(m: &DMat4, c: DVec4, n: DVec3, w: f64, size: f64) -> DVec2 {
    let delta = |d: DVec3| {
        let dc = *m * d.extend(0.0);
        let r = (dc.truncate() * c.w - c.truncate() * dc.w) / (c.w * (c.w + dc.w));
        DVec3::new(0.5 * r.x, -0.5 * r.y, r.z)
    };
    let t = n.cross(if n.y.abs() < 0.9 { DVec3::Y } else { DVec3::X }).normalize();
    let b = n.cross(t);
    let (s1, s2) = (delta(t * w), delta(b * w));
    let det = s1.x * s2.y - s2.x * s1.y;
    if det.abs() <= 1e-4 * s1.truncate().length() * s2.truncate().length() {
        return DVec2::ZERO;
    }
    DVec2::new(s1.z * s2.y - s2.z * s1.y, s1.x * s2.z - s2.x * s1.z) / (det * size)
}

/// Texel (i, j) of a `size`² map compared: 1 where `reference ≤ depth`, else 0; outside the
/// map the white border, depth 1.
fn lit(depths: &[f32], size: u32, i: i64, j: i64, reference: f64) -> f64 {
    let n = i64::from(size);
    let d = if (0..n).contains(&i) && (0..n).contains(&j) { f64::from(depths[(j * n + i) as usize]) } else { 1.0 };
    if reference <= d { 1.0 } else { 0.0 }
}

/// One hardware lookup: the four texels around `uv` compared (`reference ≤ depth`, 1 where
/// it holds; outside the map the white border, depth 1), blended bilinearly.
fn compare_bilinear(depths: &[f32], size: u32, uv: DVec2, reference: f64) -> f64 {
    let x = uv.x * size as f64 - 0.5;
    let y = uv.y * size as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |i: i64, j: i64| lit(depths, size, i, j, reference);
    let (i, j) = (x0 as i64, y0 as i64);
    let top = texel(i, j) * (1.0 - fx) + texel(i + 1, j) * fx;
    let bottom = texel(i, j + 1) * (1.0 - fx) + texel(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// Every object's world bounding sphere, as the renderer computes it from the uploaded mesh
/// (`draws::object_spheres`: the bounds' centre and the farthest vertex from it, in f32).
pub(crate) fn object_spheres(scene: &Scene) -> Vec<Sphere> {
    scene
        .objects
        .iter()
        .map(|o| {
            let (lo, hi) = o.mesh.bounds();
            let center = (lo + hi) * 0.5;
            let radius = o.mesh.positions.iter().map(|p| p.distance(center)).fold(0.0, f32::max);
            let m = o.transform;
            let scale =
                m.x_axis.truncate().length().max(m.y_axis.truncate().length()).max(m.z_axis.truncate().length());
            Sphere { center: m.transform_point3(center.as_dvec3()), radius: f64::from(radius) * scale }
        })
        .collect()
}

/// One layer's depths: through each texel centre, the nearest caster's clip depth, clamped
/// to [0, 1] (depth clamping), 1 where none is hit (the clear value).
fn render_layer(
    scene: &Scene,
    tris: &[Tri],
    bvh: &bvh::Bvh,
    light: &Light,
    world: &Mat4,
    size: u32,
    idle: &[bool],
) -> Vec<f32> {
    use rayon::prelude::*;
    let m = world.as_dmat4();
    let inv = m.inverse();
    let unproject = |x: f64, y: f64, z: f64| {
        let q = inv * DVec4::new(x, y, z, 1.0);
        q.truncate() / q.w
    };
    let light_position = match *light {
        Light::Point { position, .. } | Light::Spot { position, .. } => Some(position),
        Light::Directional { .. } => None,
    };
    let n = size as usize;
    (0..n)
        .into_par_iter()
        .flat_map_iter(|y| {
            let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / size as f64;
            (0..n).map(move |x| {
                let ndc_x = 2.0 * (x as f64 + 0.5) / size as f64 - 1.0;
                let (a, b) = (unproject(ndc_x, ndc_y, 0.0), unproject(ndc_x, ndc_y, 1.0));
                let dir = (b - a).normalize();
                // From the light (perspective), or from far behind the near plane (orthographic:
                // clamped depth lets casters there write 0).
                let (origin, t_min) = match light_position {
                    Some(pos) => (pos, 0.0),
                    None => (a - dir * 1e4 * (b - a).length().max(1.0), 0.0),
                };
                let depth = nearest_caster(scene, tris, bvh, origin, dir, t_min, idle).map_or(1.0, |hit_point| {
                    let c = m * hit_point.extend(1.0);
                    (c.z / c.w).clamp(0.0, 1.0)
                });
                depth as f32
            })
        })
        .collect()
}

/// The nearest point along the ray of a surface that stops light (a caster, either face,
/// whose alpha test, if any, passes, and not `idle` for this light).
fn nearest_caster(
    scene: &Scene,
    tris: &[Tri],
    bvh: &bvh::Bvh,
    origin: DVec3,
    dir: DVec3,
    mut t_min: f64,
    idle: &[bool],
) -> Option<DVec3> {
    for _ in 0..64 {
        let hit = bvh.intersect(tris, origin, dir, t_min)?;
        if !idle[tris[hit.tri].object] && blocks_light(scene, tris, &hit, origin, dir) {
            return Some(origin + dir * hit.t);
        }
        t_min = hit.t * (1.0 + 1e-12) + 1e-12;
    }
    None
}
