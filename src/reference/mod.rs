//! An f64 CPU evaluator of lamina's shading model: the ground truth for accuracy.
//!
//! It shares no code with the GPU path except the scene description: rays are cast through
//! pixel centres (or a stratified grid of `spp` sub-pixel samples), hit points come from
//! exact ray–triangle intersection (Möller–Trumbore) over a bounding-volume hierarchy, and
//! the lecture's equation is evaluated in f64 with textures sampled bilinearly at level 0.
//! Because it ray-casts, attribute interpolation is perspective-correct by construction.
//!
//! Shadows are exact: for every light that casts shadows, a ray from the surface point to the
//! light (to infinity for a directional light) is tested against every triangle of every
//! object that casts shadows, from both sides (the shadow pass culls nothing), and an
//! alpha-masked caster lets the ray through where its alpha test fails. The map's resolution,
//! bias and filter are the GPU's approximations of this visibility; the reference has none.

pub(crate) mod bvh;
mod displace;
pub mod mips;
pub mod parallax;
pub(crate) mod shadow_maps;

use glam::{DMat3, DMat4, DVec2, DVec3, DVec4};

use crate::error::{Error, Result};
use crate::metrics::encode_srgb8;
use crate::scene::{
    AlphaMode, BumpMode, EnvironmentMode, Light, MapKind, Material, Scene, SpecularModel, TextureMap, Wrap,
};

/// A reference image: linear RGB per pixel and its sRGB8 encoding.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Linear RGB, row-major, top row first.
    pub linear: Vec<DVec3>,
    /// sRGB-encoded RGBA8 (alpha 255).
    pub rgba8: Vec<u8>,
}

/// One world-space triangle with its per-vertex attributes.
#[derive(Clone, Debug)]
pub(crate) struct Tri {
    p: [DVec3; 3],
    n: [DVec3; 3],
    uv: [DVec2; 3],
    uv1: [DVec2; 3],
    t: [DVec4; 3],
    material: usize,
    normal_matrix: DMat3,
    double_sided: bool,
    /// The object casts shadows (occludes shadow rays).
    casts: bool,
    /// The object receives shadows (its shading traces shadow rays).
    receives: bool,
    /// Its object's index in the scene.
    object: usize,
}

/// Where a ray hit: triangle index, barycentrics (of vertices 1 and 2), distance.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    pub(crate) tri: usize,
    pub(crate) b1: f64,
    pub(crate) b2: f64,
    pub(crate) t: f64,
}

fn world_triangles(scene: &Scene) -> Vec<Tri> {
    let mut tris = Vec::new();
    // The displaced objects share the budget of pieces by their triangle counts.
    let displaced = |o: &&crate::scene::Object| scene.materials[o.material].displacement().is_some();
    let displaced_tris: usize = scene.objects.iter().filter(displaced).map(|o| o.mesh.indices.len() / 3).sum();
    for (object, o) in scene.objects.iter().enumerate() {
        let first = tris.len();
        let m = o.transform;
        let nm = DMat3::from_mat4(m).inverse().transpose();
        let m3 = DMat3::from_mat4(m);
        let mesh = &o.mesh;
        // A mirroring transform flips the winding (the GPU flips its front face) and the sign
        // of cross(N, T) (the GPU flips the handedness).
        let mirror = m3.determinant() < 0.0;
        let order: [usize; 3] = if mirror { [0, 2, 1] } else { [0, 1, 2] };
        let w_sign = if mirror { -1.0 } else { 1.0 };
        let normals = mesh.shading_normals();
        for f in mesh.indices.chunks_exact(3) {
            let v = |k: usize| f[order[k]] as usize;
            let tangent = |k: usize| {
                mesh.tangents.get(v(k)).map_or(DVec4::new(1.0, 0.0, 0.0, 1.0), |t| {
                    let t = t.as_dvec4();
                    // Unit length in object space, as the vertex stream holds it
                    // (`UNIT_FORMAT`), then transformed as the vertex shader transforms it:
                    // not normalised.
                    (m3 * t.truncate().normalize_or_zero()).extend(t.w * w_sign)
                })
            };
            tris.push(Tri {
                p: [0, 1, 2].map(|k| m.transform_point3(mesh.positions[v(k)].as_dvec3())),
                n: [0, 1, 2].map(|k| nm * normals[v(k)].as_dvec3()),
                uv: [0, 1, 2].map(|k| mesh.uvs[v(k)].as_dvec2()),
                uv1: [0, 1, 2].map(|k| mesh.uvs1.get(v(k)).unwrap_or(&mesh.uvs[v(k)]).as_dvec2()),
                t: [0, 1, 2].map(tangent),
                material: o.material,
                normal_matrix: nm,
                double_sided: scene.materials[o.material].double_sided,
                casts: o.casts_shadows,
                receives: o.receives_shadows,
                object,
            });
        }
        let material = &scene.materials[o.material];
        if let (Some(d), Some(height)) = (material.displacement(), material.map(MapKind::Bump)) {
            let base = tris.split_off(first);
            let budget = displace::MAX_TRIANGLES * base.len() / displaced_tris.max(1);
            let n = displace::level(&base, height, budget);
            for t in &base {
                displace::split(t, material, d, n, &mut tris);
            }
        }
    }
    tris
}

fn wrap_coord(i: i64, n: i64, wrap: Wrap) -> Option<i64> {
    match wrap {
        Wrap::Repeat => Some(i.rem_euclid(n)),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            Some(if m < n { m } else { 2 * n - 1 - m })
        }
        Wrap::ClampToEdge => Some(i.clamp(0, n - 1)),
        Wrap::ClampToBorder => (0..n).contains(&i).then_some(i),
    }
}

/// Samples `map` at `uv` (already transformed) with its wrap mode: nearest or bilinear at
/// level 0 (texel centres at half-integers), decoded to linear; the border is opaque black.
pub fn sample_map(map: &TextureMap, uv: DVec2) -> DVec4 {
    let tex = &map.texture;
    let (w, h) = (tex.width as i64, tex.height as i64);
    let at = |x: i64, y: i64| match (wrap_coord(x, w, map.wrap), wrap_coord(y, h, map.wrap)) {
        (Some(x), Some(y)) => DVec4::from_array(tex.texel_linear(x, y)),
        _ => DVec4::new(0.0, 0.0, 0.0, 1.0),
    };
    if !map.filter.linear_texels() {
        return at((uv.x * w as f64).floor() as i64, (uv.y * h as f64).floor() as i64);
    }
    bilinear(uv, w, h, at)
}

/// The bilinear filter of a `w`×`h` image at normalised `uv` (texel centres at
/// half-integers); `at(x, y)` gives a texel at integer coordinates, wrapped or clamped as
/// the caller's addressing says.
pub(crate) fn bilinear(uv: DVec2, w: i64, h: i64, at: impl Fn(i64, i64) -> DVec4) -> DVec4 {
    let (x, y) = (uv.x * w as f64 - 0.5, uv.y * h as f64 - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = at(x0, y0).lerp(at(x0 + 1, y0), fx);
    let bottom = at(x0, y0 + 1).lerp(at(x0 + 1, y0 + 1), fx);
    top.lerp(bottom, fy)
}

/// The footprint of a pixel, as the GPU's implicit derivatives give it: the differences to
/// the next pixel right and down, taken once per 2×2 quad of pixels (from its top-left pixel,
/// on the plane of the triangle being shaded). [`Mode::Truth`] takes the same differences over
/// a 1/64-pixel step at each sample (their limit: the exact derivatives).
#[derive(Clone, Copy, Debug, Default)]
pub struct Footprint {
    /// `(∂uv₀/∂x, ∂uv₀/∂y)`.
    pub uv0: [DVec2; 2],
    /// `(∂uv₁/∂x, ∂uv₁/∂y)`.
    pub uv1: [DVec2; 2],
    /// `(∂p/∂x, ∂p/∂y)`, world positions.
    pub position: [DVec3; 2],
    /// uv₀ at the three points the differences are taken between (origin, right, below).
    pub uv0_at: [DVec2; 3],
    /// The quad's four pixels on the triangle's plane (top-left, top-right, bottom-left,
    /// bottom-right): what a quantity the shader computes per pixel is differenced from.
    pub quad: [QuadPoint; 4],
    /// Which of them is this pixel: (column, row) in the quad.
    pub pixel: (usize, usize),
}

/// The interpolated attributes at one pixel of a quad (helper pixels included: they lie on
/// the triangle's plane, outside the triangle).
#[derive(Clone, Copy, Debug, Default)]
pub struct QuadPoint {
    /// World position.
    pub position: DVec3,
    /// Interpolated world normal.
    pub normal: DVec3,
    /// World tangent and handedness.
    pub tangent: DVec4,
    /// uv set 0.
    pub uv0: DVec2,
    /// uv set 1.
    pub uv1: DVec2,
}

/// What the reference needs at a surface point.
pub struct SurfacePoint<'a> {
    /// World position.
    pub position: DVec3,
    /// Interpolated world normal (not necessarily unit).
    pub normal: DVec3,
    /// World tangent (xyz) and handedness (w).
    pub tangent: DVec4,
    /// uv set 0.
    pub uv0: DVec2,
    /// uv set 1.
    pub uv1: DVec2,
    /// Object → world normal matrix (for object-space normal maps).
    pub normal_matrix: DMat3,
    /// The pixel's footprint, and the mip chains to select from by it (`Mode::Match`; without
    /// them every map is read at level 0).
    pub footprint: Option<(Footprint, Option<&'a mips::Mips>)>,
}

fn lookup(m: &Material, kind: MapKind, p: &SurfacePoint) -> Option<DVec4> {
    m.map(kind).map(|map| {
        let uv = if map.uv_set == 1 { p.uv1 } else { p.uv0 };
        match p.footprint {
            Some((f, Some(mips))) if mips.texel_aa && crate::render::variant::smooths(kind, map) => {
                smooth_sample_at(map, uv, &f, mips)
            }
            _ => sample_at(map, uv, p),
        }
    })
}

/// `match`'s read of a nearest map whose texel edges the shader anti-aliases
/// (`smooth_texel_uv` in `glsl/surface.glsl`): its `fwidth` as llvmpipe takes it, the
/// differences within this pixel's own row and column of the quad, of the transformed uv.
fn smooth_sample_at(map: &TextureMap, uv: DVec2, f: &Footprint, mips: &mips::Mips) -> DVec4 {
    let t = map.transform;
    let (sin, cos) = (t.rotation as f64).sin_cos();
    let linear = |d: DVec2| {
        let s = d * t.scale.as_dvec2();
        DVec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y)
    };
    let at = |q: &QuadPoint| if map.uv_set == 1 { q.uv1 } else { q.uv0 };
    let (col, row) = f.pixel;
    let q = &f.quad;
    let d = [linear(at(&q[2 * row + 1]) - at(&q[2 * row])), linear(at(&q[2 + col]) - at(&q[col]))];
    mips.sample_smooth(map, linear(uv) + t.offset.as_dvec2(), d)
}

/// `map` at (untransformed) `uv`: through its uv transform, with the footprint's level of
/// detail where there are mip chains, else at level 0.
fn sample_at(map: &TextureMap, uv: DVec2, p: &SurfacePoint) -> DVec4 {
    {
        let t = map.transform;
        let (sin, cos) = (t.rotation as f64).sin_cos();
        // uv' = R · (uv · scale) + offset, and its derivatives R · (∂uv · scale).
        let linear = |d: DVec2| {
            let s = d * t.scale.as_dvec2();
            DVec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y)
        };
        let uv = linear(uv) + t.offset.as_dvec2();
        match p.footprint {
            Some((f, Some(mips))) if map.filter.uses_mips() => {
                let d = if map.uv_set == 1 { f.uv1 } else { f.uv0 };
                mips.sample(map, uv, [linear(d[0]), linear(d[1])])
            }
            // `match` reads level 0 as the GPU's sampler does (in fixed point where it does).
            Some((_, Some(mips))) => mips.level0(map, uv),
            _ => sample_map(map, uv),
        }
    }
}

/// The bump map's perturbation of `n` (main.frag's `shading_normal`, after the normal maps),
/// where the material has one and it is not there for parallax alone.
fn bump_normal(m: &Material, p: &SurfacePoint, n: DVec3) -> DVec3 {
    let Some(map) = m.map(MapKind::Bump) else { return n };
    let height_for_parallax_only =
        (m.parallax().is_some() || m.displacement().is_some()) && m.map(MapKind::Normal).is_some();
    if height_for_parallax_only {
        return n;
    }
    let k = m.bump_scale as f64;
    let size = DVec2::new(map.texture.width as f64, map.texture.height as f64);
    match m.bump_mode {
        BumpMode::TexelDifferences => {
            // Central differences one texel either side, at level 0 (bump_texel_differences),
            // of the transformed uv; in the frame T = normalize(T_interp), B = w·cross(n, T).
            let t = map.transform;
            let (sin, cos) = (t.rotation as f64).sin_cos();
            let s = p.uv0 * t.scale.as_dvec2();
            let uv = DVec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y) + t.offset.as_dvec2();
            let matched = match p.footprint {
                Some((_, Some(mips))) => Some(mips),
                _ => None,
            };
            let h = |d: DVec2| matched.map_or_else(|| sample_map(map, uv + d).x, |mips| mips.level0(map, uv + d).x);
            let step = size.recip();
            let (du, dv) = match p.footprint {
                // Truth: the exact derivative of the (bilinear) height field, two texels' worth.
                Some((_, None)) => {
                    let e = 1e-3;
                    (
                        2.0 * (h(DVec2::new(e * step.x, 0.0)) - h(DVec2::new(-e * step.x, 0.0))) / (2.0 * e),
                        2.0 * (h(DVec2::new(0.0, e * step.y)) - h(DVec2::new(0.0, -e * step.y))) / (2.0 * e),
                    )
                }
                _ => (
                    h(DVec2::new(step.x, 0.0)) - h(DVec2::new(-step.x, 0.0)),
                    h(DVec2::new(0.0, step.y)) - h(DVec2::new(0.0, -step.y)),
                ),
            };
            let ts = DVec3::new(-k * 0.5 * du, k * 0.5 * dv, 1.0).normalize();
            let Some(t) = p.tangent.truncate().try_normalize() else { return n };
            let b = p.tangent.w * n.cross(t);
            (ts.x * t + ts.y * b + ts.z * n).try_normalize().unwrap_or(n)
        }
        BumpMode::SurfaceGradient => {
            // Mikkelsen's surface gradient from the differences of position, uv and height
            // (bump_surface_gradient / surface_gradient_normal). dFdx and dFdy as llvmpipe
            // takes them: within this pixel's own row and column of the quad (each height
            // read with the quad's level of detail).
            let Some((f, _)) = p.footprint else { return n };
            let (col, row) = f.pixel;
            let (x0, x1, y0, y1) = (2 * row, 2 * row + 1, col, 2 + col);
            let q = &f.quad;
            let h = q.map(|pt| sample_at(map, pt.uv0, p).x);
            let (mut s, mut t) = (q[x1].position - q[x0].position, q[y1].position - q[y0].position);
            // The shader differentiates the transformed uv (`uv_for(MAP_BUMP)`): R · (∂uv · scale).
            let xf = map.transform;
            let (sin, cos) = (xf.rotation as f64).sin_cos();
            let transformed = |d: DVec2| {
                let s = d * xf.scale.as_dvec2();
                DVec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y)
            };
            let duv = [transformed(q[x1].uv0 - q[x0].uv0), transformed(q[y1].uv0 - q[y0].uv0)];
            let largest = s.abs().max(t.abs()).max_element();
            if largest.is_nan() || largest <= 0.0 {
                return n;
            }
            s /= largest;
            t /= largest;
            let texels_per_pixel = ((duv[0] * size).length() + (duv[1] * size).length()).max(1e-8);
            let world_per_texel = (s.length() + t.length()) / texels_per_pixel;
            let (r1, r2) = (t.cross(n), n.cross(s));
            let det = s.dot(r1);
            let grad = det.signum() * k * world_per_texel * ((h[x1] - h[x0]) * r1 + (h[y1] - h[y0]) * r2);
            (det.abs() * n - grad).try_normalize().unwrap_or(n)
        }
    }
}

/// The shading normal: tangent-space map (`n' = x·T + y·B + z·N`, `B = w·cross(N, T)`), or
/// object-space map (`n' = M_n · n_obj`), else the interpolated normal; and the spread of
/// the normals the map's texel averages (its alpha is `1 − σ`, made with the mip chain; 0
/// without a normal map, and 0 at level 0, which `truth` reads).
fn shading_normal(m: &Material, p: &SurfacePoint) -> (DVec3, f64) {
    let spread = |texel: DVec4| if m.specular_aa == crate::scene::SpecularAa::Off { 0.0 } else { 1.0 - texel.w };
    if let Some(texel) = lookup(m, MapKind::Normal, p) {
        let mut ts = crate::scene::normal_encoding::decode(m.normal_encoding, texel.truncate());
        if m.normal_green_down {
            ts.y = -ts.y;
        }
        // MikkTSpace exactly: the interpolated N and T as they are, one normalisation at the end.
        let (big_n, t) = (p.normal, p.tangent.truncate());
        let b = p.tangent.w * big_n.cross(t);
        return (bump_normal(m, p, (ts.x * t + ts.y * b + ts.z * big_n).normalize()), spread(texel));
    }
    if let Some(texel) = lookup(m, MapKind::ObjectNormal, p) {
        let n = (p.normal_matrix * (2.0 * texel.truncate() - DVec3::ONE).normalize()).normalize();
        return (bump_normal(m, p, n), spread(texel));
    }
    (bump_normal(m, p, p.normal.normalize()), 0.0)
}

/// The specular lobe: Phong `max(0, r·v)^α` or Blinn-Phong `max(0, h·n)^α`, zero when the
/// light is behind the surface.
fn specular(model: SpecularModel, n: DVec3, l: DVec3, v: DVec3, alpha: f64) -> f64 {
    let ndl = n.dot(l);
    if ndl <= 0.0 {
        return 0.0;
    }
    let c = match model {
        SpecularModel::Phong => (2.0 * ndl * n - l).dot(v),
        // l = −v has no half vector: no highlight (as the shader).
        SpecularModel::BlinnPhong => (l + v).try_normalize().map_or(0.0, |h| h.dot(n)),
    };
    c.max(0.0).powf(alpha)
}

/// `k_s` and `α` after specular anti-aliasing (main.frag; [`crate::scene::SpecularAa`]):
/// Toksvig's `α' = α / (1 + k·α·σ²)` and `k_s·(1 + α')/(1 + α)`.
fn specular_aa(m: &Material, ks: DVec3, alpha: f64, spread: f64) -> (DVec3, f64) {
    if m.specular_aa != crate::scene::SpecularAa::Toksvig {
        return (ks, alpha);
    }
    let k = if m.specular_model == SpecularModel::Phong { 4.0 } else { 1.0 };
    let aa = alpha / (1.0 + k * alpha * spread * spread);
    (ks * (1.0 + aa) / (1.0 + alpha), aa)
}

/// The direction to `light` from `x`, and its attenuation `g` (distance and spot cone).
fn light_at(light: &Light, x: DVec3) -> (DVec3, f64, DVec3, DVec3) {
    let att = |k: glam::Vec3, d: f64| 1.0 / (k.x as f64 + k.y as f64 * d + k.z as f64 * d * d).max(1e-6);
    match *light {
        Light::Directional { direction, diffuse, specular, .. } => {
            (-direction.as_dvec3().normalize(), 1.0, diffuse.as_dvec3(), specular.as_dvec3())
        }
        Light::Point { position, diffuse, specular, attenuation, .. } => {
            let d = position - x;
            (d.normalize(), att(attenuation, d.length()), diffuse.as_dvec3(), specular.as_dvec3())
        }
        Light::Spot { position, direction, diffuse, specular, attenuation, inner, outer, .. } => {
            let d = position - x;
            let l = d.normalize();
            let c = (-l).dot(direction.as_dvec3().normalize());
            let (ci, co) = ((inner as f64).cos(), (outer as f64).cos());
            let t = ((c - co) / (ci - co).max(1e-12)).clamp(0.0, 1.0);
            let cone = t * t * (3.0 - 2.0 * t);
            (l, att(attenuation, d.length()) * cone, diffuse.as_dvec3(), specular.as_dvec3())
        }
    }
}

/// The shading equation at one surface point, in f64:
/// `k_e + Σ_i v_i g_i [L_d k_d max(0, n·l) + L_s k_s spec^α] + k_a L_a + k_d L_map`, with
/// `L_map` the light map's baked incident light and `v_i = visibility(i, l)` light `i`'s
/// visibility (1 unshadowed, 0 in shadow). Returns linear RGB and the opacity.
pub fn shade(scene: &Scene, m: &Material, p: &SurfacePoint, visibility: &dyn Fn(usize, DVec3) -> f64) -> (DVec3, f64) {
    let diffuse_texel = lookup(m, MapKind::Diffuse, p).unwrap_or(DVec4::ONE);
    let albedo = diffuse_texel.truncate();
    let opacity = surface_opacity(m, p);
    let (n, spread) = shading_normal(m, p);
    let v = (scene.camera.eye - p.position).normalize();
    let kd = m.diffuse_color.as_dvec3() * albedo;
    let ka = m.ambient_color.as_dvec3() * lookup(m, MapKind::Ambient, p).map_or(albedo, |t| t.truncate());
    let ks = m.specular_color.as_dvec3() * lookup(m, MapKind::Specular, p).map_or(DVec3::ONE, |t| t.truncate());
    let alpha = lookup(m, MapKind::Gloss, p).map_or(m.shininess as f64, |t| (11.0 * t.x).exp2());
    let (ks, alpha) = specular_aa(m, ks, alpha, spread);
    let ke = m.emission_color.as_dvec3() * lookup(m, MapKind::Emission, p).map_or(DVec3::ONE, |t| t.truncate());
    let (mut diffuse, mut spec) = (DVec3::ZERO, DVec3::ZERO);
    for (i, light) in scene.lights.iter().enumerate() {
        let (l, g, ld, ls) = light_at(light, p.position);
        if g == 0.0 || n.dot(l) <= 0.0 {
            continue; // no light arrives: no shadow ray needed
        }
        let g = g * visibility(i, l);
        diffuse += g * ld * kd * n.dot(l).max(0.0);
        spec += g * ls * ks * specular(m.specular_model, n, l, v, alpha);
    }
    let ambient = scene.ambient_light.as_dvec3() * ka;
    let baked = lookup(m, MapKind::LightMap, p).map_or(DVec3::ZERO, |l| kd * l.truncate());
    let color = ke + ambient + diffuse + spec + baked;
    let Some(env) = scene.environment.as_deref().filter(|_| m.environment.is_some()) else { return (color, opacity) };
    // Schlick's Fresnel with F0 from the index of refraction (environment.glsl).
    let ior = m.ior as f64;
    let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
    let f = f0 + (1.0 - f0) * (1.0 - n.dot(v).clamp(0.0, 1.0)).powi(5);
    let reflect = |n: DVec3, v: DVec3| 2.0 * n.dot(v) * n - v;
    // GLSL's refract(−v, n, 1/ior); under total internal reflection it returns zero, a
    // direction no cube lookup defines: the reference takes the reflection there.
    let refract = |n: DVec3, v: DVec3| {
        let eta = 1.0 / ior;
        let c = n.dot(v);
        let k = 1.0 - eta * eta * (1.0 - c * c);
        if k < 0.0 { reflect(n, v) } else { -eta * v + (eta * c - k.sqrt()) * n }
    };
    let eye = scene.camera.eye;
    let color = match m.environment {
        Some(EnvironmentMode::Reflect { strength }) => {
            color + strength as f64 * f * environment(env, m, p, eye, (n, v), &reflect)
        }
        Some(EnvironmentMode::Refract { strength }) => {
            let seen = f * environment(env, m, p, eye, (n, v), &reflect)
                + (1.0 - f) * environment(env, m, p, eye, (n, v), &refract);
            color.lerp(seen, strength as f64)
        }
        None => color,
    };
    (color, opacity)
}

/// The environment cube along `dir_of(n, v)` at `p` (unit shading normal and view vector
/// `nv`). In `Mode::Match`, with the level llvmpipe selects: the direction is computed at
/// each pixel of the quad (their own shading normals and view vectors, as the shader does),
/// and differenced within this pixel's row and column; otherwise at level 0.
fn environment(
    env: &crate::scene::Texture,
    m: &Material,
    p: &SurfacePoint,
    eye: DVec3,
    (n, v): (DVec3, DVec3),
    dir_of: &dyn Fn(DVec3, DVec3) -> DVec3,
) -> DVec3 {
    let own = dir_of(n, v);
    let Some((f, Some(mips))) = p.footprint else { return sample_cube(env, own) };
    let dirs = f.quad.map(|q| {
        let at = SurfacePoint {
            position: q.position,
            normal: q.normal,
            tangent: q.tangent,
            uv0: q.uv0,
            uv1: q.uv1,
            normal_matrix: p.normal_matrix,
            footprint: p.footprint,
        };
        dir_of(shading_normal(m, &at).0, (eye - q.position).normalize())
    });
    let (col, row) = f.pixel;
    mips.sample_cube(env, own, [dirs[2 * row + 1] - dirs[2 * row], dirs[2 + col] - dirs[col]])
}

/// The face of a cube map a direction selects, as the Vulkan specification's table gives it
/// (the major axis).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CubeFace {
    /// Layer: +x, −x, +y, −y, +z, −z.
    pub index: u32,
}

impl CubeFace {
    /// `(s_c, t_c, m_a)` of any vector under this face's mapping (the direction itself, or
    /// its derivatives: the mapping is linear).
    pub fn coords(self, v: DVec3) -> (f64, f64, f64) {
        match self.index {
            0 => (-v.z, -v.y, v.x),
            1 => (v.z, -v.y, -v.x),
            2 => (v.x, v.z, v.y),
            3 => (v.x, -v.z, -v.y),
            4 => (v.x, -v.y, v.z),
            _ => (-v.x, -v.y, -v.z),
        }
    }
}

/// The bilinear filter of an `n`² cube level at face coordinates `st` of `face`, seamless as
/// llvmpipe filters cube maps: a tap past an edge reads the neighbouring face's texel there
/// (the face its centre's direction selects — the texel of the same row or column across
/// the edge), and a tap past a corner, where three faces meet and no fourth texel exists,
/// gives its weight to the other three in equal parts (gallivm's `ACCURATE_CUBE_CORNERS`).
/// `texel(face, x, y)` reads one texel.
pub(crate) fn cube_bilinear(face: CubeFace, st: DVec2, n: i64, texel: impl Fn(u32, i64, i64) -> DVec4) -> DVec4 {
    let nf = n as f64;
    let (x, y) = (st.x.max(0.0) * nf - 0.5, st.y.max(0.0) * nf - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let mut taps = [
        (x0, y0, (1.0 - fx) * (1.0 - fy)),
        (x0 + 1, y0, fx * (1.0 - fy)),
        (x0, y0 + 1, (1.0 - fx) * fy),
        (x0 + 1, y0 + 1, fx * fy),
    ];
    let outside = |i: i64| i < 0 || i >= n;
    if let Some(c) = taps.iter().position(|&(x, y, _)| outside(x) && outside(y)) {
        let third = taps[c].2 / 3.0;
        taps.iter_mut().for_each(|t| t.2 += third);
        taps[c].2 = 0.0;
    }
    taps.iter()
        .filter(|t| t.2 != 0.0)
        .map(|&(x, y, w)| {
            let v = if !outside(x) && !outside(y) {
                texel(face.index, x, y)
            } else {
                let sc = 2.0 * (x as f64 + 0.5) / nf - 1.0;
                let tc = 2.0 * (y as f64 + 0.5) / nf - 1.0;
                let dir = crate::scene::procedural::face_direction(face.index, sc, tc);
                // One component is ±1: the direction always selects a face.
                let other = cube_face(dir).unwrap_or(face);
                let (sc, tc, ma) = other.coords(dir);
                let at = |c: f64| ((0.5 * (c / ma + 1.0) * nf).floor() as i64).clamp(0, n - 1);
                texel(other.index, at(sc), at(tc))
            };
            v * w
        })
        .sum()
}

/// The face `dir` selects; `None` for a zero or non-finite direction, which no face
/// defines. Ties go as llvmpipe breaks them: z over x and y, then y over x.
pub(crate) fn cube_face(dir: DVec3) -> Option<CubeFace> {
    if !dir.is_finite() {
        return None;
    }
    let a = dir.abs();
    let index = if a.z >= a.x.max(a.y) {
        if dir.z > 0.0 { 4 } else { 5 }
    } else if a.x > a.y {
        if dir.x > 0.0 { 0 } else { 1 }
    } else if dir.y > 0.0 {
        2
    } else {
        3
    };
    let ma = a.max_element();
    (ma > 0.0).then_some(CubeFace { index })
}

/// The environment cube along `dir`, bilinear at level 0 within the face the Vulkan
/// specification selects (the major axis; `s = (s_c/|m_a| + 1)/2`, `t = (t_c/|m_a| + 1)/2`
/// from its table), filtered across the edges (`cube_bilinear`). [`mips::Mips::sample_cube`]
/// adds the level of detail.
pub fn sample_cube(tex: &crate::scene::Texture, dir: DVec3) -> DVec3 {
    let Some(face) = cube_face(dir) else { return DVec3::ZERO };
    let (sc, tc, ma) = face.coords(dir);
    let texel = |face: u32, x: i64, y: i64| DVec4::from_array(tex.layer_texel_linear(face, x as usize, y as usize));
    cube_bilinear(face, DVec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)), tex.width as i64, texel).truncate()
}

/// A parallax hit kept for self-shadowing: the depth field, the tangent frame (T, B, N) and
/// the hit's depth.
type Relief<'a> = (Box<dyn Fn(DVec2) -> f64 + 'a>, [DVec3; 3], f64);

/// What `Mode::Match` adds to a primary ray: the rays through the centres of its quad's
/// four pixels (top-left, top-right, bottom-left, bottom-right; the first three give the
/// per-quad footprint) and which of them is this pixel's, the mip chains, the shadow maps and
/// the pixel's centre (the Poisson kernel's per-pixel rotation).
#[derive(Clone, Copy)]
struct QuadRays<'a> {
    rays: [DVec3; 4],
    pixel: (usize, usize),
    mips: Option<&'a mips::Mips>,
    shadows: Option<&'a shadow_maps::ShadowMaps>,
    frag: DVec2,
}

/// The footprint on `tri`'s plane of the quad's three rays from `origin` (`None` where a ray
/// runs parallel to the plane).
fn footprint(tri: &Tri, origin: DVec3, quad: &QuadRays) -> Option<Footprint> {
    let e1 = tri.p[1] - tri.p[0];
    let e2 = tri.p[2] - tri.p[0];
    let n = e1.cross(e2);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det.abs() < 1e-300 {
        return None;
    }
    let at = |dir: DVec3| -> Option<QuadPoint> {
        let along = n.dot(dir);
        if along.abs() < 1e-300 {
            return None;
        }
        let q = origin + dir * (n.dot(tri.p[0] - origin) / along) - tri.p[0];
        let (q1, q2) = (q.dot(e1), q.dot(e2));
        let b1 = (d22 * q1 - d12 * q2) / det;
        let b2 = (d11 * q2 - d12 * q1) / det;
        let w = [1.0 - b1 - b2, b1, b2];
        let mix = |a: &[DVec2; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
        let tangent = (tri.t[0] * w[0] + tri.t[1] * w[1] + tri.t[2] * w[2]).truncate().extend(tri.t[0].w);
        Some(QuadPoint {
            position: q + tri.p[0],
            normal: tri.n[0] * w[0] + tri.n[1] * w[1] + tri.n[2] * w[2],
            tangent,
            uv0: mix(&tri.uv),
            uv1: mix(&tri.uv1),
        })
    };
    let points = [at(quad.rays[0])?, at(quad.rays[1])?, at(quad.rays[2])?, at(quad.rays[3])?];
    let [c, r, d, _] = points;
    Some(Footprint {
        uv0: [r.uv0 - c.uv0, d.uv0 - c.uv0],
        uv1: [r.uv1 - c.uv1, d.uv1 - c.uv1],
        position: [r.position - c.position, d.position - c.position],
        uv0_at: [c.uv0, r.uv0, d.uv0],
        quad: points,
        pixel: quad.pixel,
    })
}

fn shade_hit(
    scene: &Scene,
    tris: &[Tri],
    bvh: &bvh::Bvh,
    hit: &Hit,
    origin: DVec3,
    dir: DVec3,
    quad: Option<&QuadRays>,
) -> (DVec3, f64) {
    let tri = &tris[hit.tri];
    let w = [1.0 - hit.b1 - hit.b2, hit.b1, hit.b2];
    let mix3 = |a: &[DVec3; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
    let mix2 = |a: &[DVec2; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
    let tangent = (tri.t[0] * w[0] + tri.t[1] * w[1] + tri.t[2] * w[2]).truncate().extend(tri.t[0].w);
    let mut normal = mix3(&tri.n);
    let m = &scene.materials[tri.material];
    let flipped = m.double_sided && normal.dot(dir) > 0.0;
    if flipped {
        normal = -normal;
    }
    let mut p = SurfacePoint {
        position: origin + dir * hit.t,
        normal,
        tangent,
        uv0: mix2(&tri.uv),
        uv1: mix2(&tri.uv1),
        normal_matrix: tri.normal_matrix,
        footprint: quad.and_then(|q| Some((footprint(tri, origin, q)?, q.mips))),
    };
    // The back face of a double-sided material: every pixel of the quad sees it flipped.
    if let (true, Some((f, _))) = (flipped, p.footprint.as_mut()) {
        f.quad.iter_mut().for_each(|q| q.normal = -q.normal);
    }
    // Parallax (front faces, as on the GPU): the exact hit of the view ray and the height field
    // moves every uv-set-0 lookup; its depth is kept for self-shadowing.
    let front = normal.dot(dir) < 0.0;
    let mut relief: Option<Relief<'_>> = None;
    // `match` follows the GPU's parallax mode and its self-shadow, reading the height
    // through the entry uv's footprint (textureGrad); `truth` takes the exact hit and the
    // exact (hard) self-shadow.
    let matched = p.footprint.as_ref().and_then(|(f, mips)| Some((*f, (*mips)?)));
    let parallax_mode = m.parallax().copied();
    if let (Some(px), Some(height_map), true) = (m.parallax(), m.map(MapKind::Bump), front) {
        let scale = f64::from(px.scale);
        let (h0, h1) = if height_map.depth { (1.0, -1.0) } else { (0.0, 1.0) };
        let t = height_map.transform;
        let grads = matched.map(|(f, mips)| (f.uv0.map(|d| d * t.scale.as_dvec2()), mips));
        let depth = move |uv: DVec2| {
            let uv = uv * t.scale.as_dvec2() + t.offset.as_dvec2();
            let texel = match grads {
                Some((d, mips)) if height_map.filter.uses_mips() => mips.sample(height_map, uv, d),
                Some((_, mips)) => mips.level0(height_map, uv),
                _ => sample_map(height_map, uv),
            };
            scale * (1.0 - (h0 + h1 * texel.x))
        };
        let n = normal.normalize();
        let tt = tangent.truncate().normalize();
        let b = tangent.w * n.cross(tt);
        let to_ts = move |w: DVec3| DVec3::new(w.dot(tt), w.dot(b), w.dot(n));
        let (uv, d) = if matched.is_some() {
            parallax::gpu_hit(&depth, p.uv0, to_ts(-dir), &px.into())
        } else {
            parallax::hit(&depth, p.uv0, to_ts(-dir), scale)
        };
        p.uv0 = uv;
        // The maps then read the displaced uv with its implicit derivatives, as the GPU takes
        // them: the quad's differences of the displaced uv at its top-left pixel and the
        // neighbours right and below (each displaced along its own view ray).
        if let (Some((mut f, mips)), Some(q)) = (matched, quad) {
            let at = |k: usize| parallax::gpu_hit(&depth, f.uv0_at[k], to_ts(-q.rays[k]), &px.into()).0;
            let (c, r, b) = (at(0), at(1), at(2));
            f.uv0 = [r - c, b - c];
            p.footprint = Some((f, Some(mips)));
        }
        if px.self_shadow {
            // `match` starts the self-shadow's rays from the height field at the hit's uv, as
            // the GPU does (its modes stop near, not on, the surface); `truth` from its exact
            // hit, which is on it.
            let from = if matched.is_some() { depth(uv) } else { d };
            relief = Some((Box::new(depth), [tt, b, n], from));
        }
    }
    let visibility = |i: usize, l: DVec3| {
        let mut v = 1.0;
        if let (Some((depth, [t, b, n], d)), Some(px)) = (&relief, &parallax_mode) {
            let l_ts = DVec3::new(l.dot(*t), l.dot(*b), l.dot(*n));
            if matched.is_some() {
                v = parallax::gpu_self_shadow(depth.as_ref(), p.uv0, *d, l_ts, &px.into());
            } else if parallax::shadowed(depth.as_ref(), p.uv0, *d, l_ts) {
                return 0.0;
            }
        }
        let light = &scene.lights[i];
        if !tri.receives || light.shadow().is_none() {
            return v;
        }
        if let Some((maps, frag)) = quad.and_then(|q| Some((q.shadows?, q.frag))) {
            // `match`: the GPU's shadow map, with the triangle's own plane facing the
            // interpolated normal's side (main.frag's n_geom).
            let ng = (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]).normalize_or_zero();
            let ng = if ng.dot(mix3(&tri.n)) < 0.0 { -ng } else { ng };
            return v * maps.visibility(i, p.position, ng, frag);
        }
        // Leave the surface on the light's side of its plane, a relative 1e-9 off it.
        let ng = (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]).normalize();
        let ng = if ng.dot(l) < 0.0 { -ng } else { ng };
        let scale = 1.0 + p.position.abs().max_element();
        let from = p.position + ng * (scale * 1e-9);
        let reach = match *light {
            Light::Directional { .. } => f64::INFINITY,
            Light::Point { position, .. } | Light::Spot { position, .. } => position.distance(from),
        };
        if occluded(scene, tris, bvh, from, l, reach, scale * 1e-9) { 0.0 } else { v }
    };
    shade(scene, m, &p, &visibility)
}

/// Whether a shadow ray from `from` along unit `l` meets a caster before `reach`: any
/// triangle of an object that casts shadows, from either side, whose alpha test passes.
fn occluded(scene: &Scene, tris: &[Tri], bvh: &bvh::Bvh, from: DVec3, l: DVec3, reach: f64, t_min: f64) -> bool {
    bvh.any_hit(tris, from, l, t_min, reach, &mut |hit: &Hit| blocks_light(scene, tris, hit, from, l))
}

/// Whether the surface `hit` along `dir` from `origin` stops light: its object casts shadows
/// and, if its material is alpha-tested, the test passes there (maps read at level 0).
fn blocks_light(scene: &Scene, tris: &[Tri], hit: &Hit, origin: DVec3, dir: DVec3) -> bool {
    let tri = &tris[hit.tri];
    if !tri.casts {
        return false;
    }
    let m = &scene.materials[tri.material];
    let AlphaMode::Mask { cutoff } = m.alpha_mode else { return true };
    let w = [1.0 - hit.b1 - hit.b2, hit.b1, hit.b2];
    let mix2 = |a: &[DVec2; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
    let p = SurfacePoint {
        position: origin + dir * hit.t,
        normal: tri.n[0],
        tangent: tri.t[0],
        uv0: mix2(&tri.uv),
        uv1: mix2(&tri.uv1),
        normal_matrix: tri.normal_matrix,
        footprint: None,
    };
    surface_opacity(m, &p) >= cutoff as f64
}

/// A material's opacity at a point: the factor times the diffuse map's alpha times the alpha
/// map (what the alpha test compares with its cutoff).
fn surface_opacity(m: &Material, p: &SurfacePoint) -> f64 {
    let diffuse_alpha = lookup(m, MapKind::Diffuse, p).map_or(1.0, |t| t.w);
    m.opacity as f64 * diffuse_alpha * lookup(m, MapKind::Alpha, p).map_or(1.0, |a| a.x)
}

/// The colour seen along a ray: the nearest hit whose alpha test passes (masked-out
/// fragments let the ray continue, as `discard` does on the GPU); a blended surface is laid
/// over what the ray sees behind it, `α·c + (1 − α)·behind` in linear light (the GPU's blend
/// of back-to-front sorted objects over the opaque image; where nothing is behind, the sky or
/// the background).
fn trace(
    scene: &Scene,
    tris: &[Tri],
    bvh: &bvh::Bvh,
    origin: DVec3,
    dir: DVec3,
    mut t_min: f64,
    quad: Option<&QuadRays>,
) -> Option<DVec3> {
    // Blended layers in front of the final surface: (colour, opacity), nearest first.
    let mut layers: Vec<(DVec3, f64)> = Vec::new();
    let mut behind = None;
    for _ in 0..64 {
        let Some(hit) = bvh.intersect(tris, origin, dir, t_min) else { break };
        let (color, opacity) = shade_hit(scene, tris, bvh, &hit, origin, dir, quad);
        let next = hit.t * (1.0 + 1e-9) + 1e-9;
        match scene.materials[tris[hit.tri].material].alpha_mode {
            AlphaMode::Mask { cutoff } if opacity < cutoff as f64 => t_min = next,
            AlphaMode::Blend => {
                layers.push((color, opacity.clamp(0.0, 1.0)));
                t_min = next;
            }
            _ => {
                behind = Some(color);
                break;
            }
        }
    }
    if layers.is_empty() {
        return behind;
    }
    let mut c = behind.unwrap_or_else(|| sky(scene, dir, quad));
    for (color, alpha) in layers.into_iter().rev() {
        c = color * alpha + c * (1.0 - alpha);
    }
    Some(c)
}

/// What a ray that hits nothing sees: the environment (the sky pass) or the background.
fn sky(scene: &Scene, dir: DVec3, quad: Option<&QuadRays>) -> DVec3 {
    match (&scene.environment, scene.sky) {
        // `match` reads the cube through the GPU's sRGB decode.
        (Some(env), true) => match quad.and_then(|q| q.mips) {
            Some(mips) => mips.cube_level0(env, dir),
            None => sample_cube(env, dir),
        },
        _ => scene.background.as_dvec3(),
    }
}

/// Which reference to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The GPU's algorithm in f64, to isolate precision: one ray through each pixel centre,
    /// and mipmapped maps read with the GPU's level of detail — 2D uv derivatives per 2×2
    /// quad from its top-left pixel (as llvmpipe takes them), `ρ = max(|∂uv/∂x|, |∂uv/∂y|)`
    /// in texels of level 0, `λ = ½ fastlog₂ ρ²` (llvmpipe's piecewise-linear log₂),
    /// trilinear between the levels of the same mip chain the GPU samples
    /// ([`crate::scene::mipmap::chain`]); the environment cube per pixel from its face
    /// coordinates' derivatives; bump derivatives as the fragment shader's `dFdx`/`dFdy`
    /// (differences within the pixel's own row and column of its quad); 8-bit maps filtered
    /// in llvmpipe's fixed point, sRGB textures in the storage the renderer gives them on a
    /// CPU device ([`crate::scene::SrgbStorage`]: 16-bit linear by default, or 8-bit sRGB
    /// decoded through llvmpipe's fitted cubic, [`mips::gpu_srgb_to_linear`]), the colour
    /// stored through its fitted sRGB curve
    /// ([`gpu_srgb8`]). Anisotropic filtering is implementation-defined: those maps are read
    /// trilinearly here.
    Match,
    /// Ground truth: a stratified grid of samples per pixel, every map at level 0 (no filter
    /// footprint, no mips), exact geometry and shadow rays.
    Truth,
}

impl Mode {
    /// `match` or `truth`.
    pub fn parse(s: &str) -> Result<Mode> {
        match s {
            "match" => Ok(Mode::Match),
            "truth" => Ok(Mode::Truth),
            _ => Err(Error::invalid("reference mode", format!("`{s}`: expected match or truth"))),
        }
    }
}

/// The most samples a pixel [`Mode::Truth`] takes (a 64 × 64 grid).
pub const MAX_SPP: u32 = 4096;

/// Renders `scene` at `width`×`height` with `spp` samples per pixel (a square number, 1 to
/// [`MAX_SPP`]), matching the GPU camera (same view, fov and aspect): the
/// [`Mode::Truth`] reference.
pub fn render(scene: &Scene, width: u32, height: u32, spp: u32) -> Result<ReferenceImage> {
    render_mode(scene, width, height, Mode::Truth, spp)
}

/// The side of the stratified grid of `spp` samples, or an error unless `spp` is a square
/// number from 1 to [`MAX_SPP`] (a grid of 2 or 3 samples would be a silent 1).
fn spp_grid(spp: u32) -> Result<u32> {
    let side = (1..=64).find(|&g| g * g >= spp).unwrap_or(65);
    if spp == 0 || spp > MAX_SPP || side * side != spp {
        let msg = format!("{spp} samples a pixel; truth takes a square grid: 1, 4, 9, 16, … {MAX_SPP}");
        return Err(Error::invalid("spp", msg));
    }
    Ok(side)
}

/// Renders the reference of `mode` (`spp` applies to [`Mode::Truth`]; [`Mode::Match`] takes
/// one sample at each pixel centre, as the GPU does without MSAA).
pub fn render_mode(scene: &Scene, width: u32, height: u32, mode: Mode, spp: u32) -> Result<ReferenceImage> {
    scene.validate()?;
    if width == 0 || height == 0 || width > 16384 || height > 16384 {
        return Err(Error::invalid("size", format!("{width}x{height}; allowed 1..=16384")));
    }
    let tris = world_triangles(scene);
    let bvh = bvh::Bvh::build(tris.as_slice());
    let cam = &scene.camera;
    let inv_view: DMat4 = cam.view_f64().inverse();
    let aspect = width as f64 / height as f64;
    let tan_half = (cam.fov_y as f64 / 2.0).tan();
    let grid = if mode == Mode::Match { 1 } else { spp_grid(spp)? };
    let mips = (mode == Mode::Match).then(|| mips::Mips::of(scene));
    let shadow_maps = (mode == Mode::Match && crate::render::shadow::any(scene))
        .then(|| shadow_maps::ShadowMaps::new(scene, &tris, &bvh, aspect));
    // Truth needs a footprint only for the surface-gradient bump (the exact derivatives).
    let derivatives = scene.materials.iter().any(|m| m.map(MapKind::Bump).is_some());
    let origin = cam.eye;
    let ray = |sx: f64, sy: f64| {
        let ndc = DVec2::new(2.0 * sx / width as f64 - 1.0, 1.0 - 2.0 * sy / height as f64);
        let view_dir = DVec3::new(ndc.x * tan_half * aspect, ndc.y * tan_half, -1.0);
        inv_view.transform_vector3(view_dir).normalize()
    };
    // Rows in parallel: every pixel is independent, and the result does not depend on the
    // thread count (each pixel's samples are summed in one fixed order).
    use rayon::prelude::*;
    let pixel = |x: u32, y: u32| {
        let quad = mips.as_ref().map(|mips| {
            let (x0, y0) = ((x & !1) as f64 + 0.5, (y & !1) as f64 + 0.5);
            QuadRays {
                rays: [ray(x0, y0), ray(x0 + 1.0, y0), ray(x0, y0 + 1.0), ray(x0 + 1.0, y0 + 1.0)],
                pixel: ((x & 1) as usize, (y & 1) as usize),
                mips: Some(mips),
                shadows: shadow_maps.as_ref(),
                frag: DVec2::new(x as f64 + 0.5, y as f64 + 0.5),
            }
        });
        let mut sum = DVec3::ZERO;
        for s in 0..grid * grid {
            let sx = x as f64 + (f64::from(s % grid) + 0.5) / grid as f64;
            let sy = y as f64 + (f64::from(s / grid) + 0.5) / grid as f64;
            let dir = ray(sx, sy);
            const STEP: f64 = 1.0 / 64.0;
            let micro = (quad.is_none() && derivatives).then(|| QuadRays {
                rays: [dir, ray(sx + STEP, sy), ray(sx, sy + STEP), ray(sx + STEP, sy + STEP)],
                pixel: (0, 0),
                mips: None,
                shadows: None,
                frag: DVec2::new(sx, sy),
            });
            let quad = quad.as_ref().or(micro.as_ref());
            sum +=
                trace(scene, &tris, &bvh, origin, dir, cam.near as f64, quad).unwrap_or_else(|| sky(scene, dir, quad));
        }
        sum / f64::from(grid * grid)
    };
    // A progress bar on a terminal for long renders (a million rays or more).
    let long = u64::from(width) * u64::from(height) * u64::from(grid * grid) >= 1 << 20;
    let bar = if long { indicatif::ProgressBar::new(u64::from(height)) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("reference {bar:40} {pos}/{len} rows, {eta} left")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let rows: Vec<Vec<DVec3>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let row = (0..width).map(|x| pixel(x, y)).collect();
            bar.inc(1);
            row
        })
        .collect();
    bar.finish_and_clear();
    let linear: Vec<DVec3> = rows.into_iter().flatten().collect();
    // `match` stores the colour as the GPU's render target does; `truth` exactly.
    let encode = if mode == Mode::Match { gpu_srgb8 } else { encode_srgb8 };
    let rgba8 = linear.iter().flat_map(|c| [encode(c.x), encode(c.y), encode(c.z), 255]).collect();
    Ok(ReferenceImage { width, height, linear, rgba8 })
}

/// A linear value stored to an sRGB8 target as llvmpipe stores it (gallivm's
/// `lp_build_linear_to_srgb`): not the exact curve but a fit, `a·x^0.375 + b·x^0.5 + c` with
/// `a = 0.675·1.0622·255`, `b = 0.325·1.0622·255`, `c = −0.062·255` above the linear
/// segment (`12.92·255·x` up to 0.0031308), within ±0.17 of the exact encoding before it
/// is rounded to nearest — enough to put 3–5 % of a scene's channels one step away from the
/// exact encoding. (llvmpipe takes the roots through the CPU's approximate reciprocal square
/// root, which this takes exactly.)
pub fn gpu_srgb8(x: f64) -> u8 {
    if x.is_nan() {
        return 0;
    }
    let x = x.clamp(0.0, 1.0);
    let v = if x <= 0.003_130_8 {
        x * f64::from(12.92f32 * 255.0)
    } else {
        let (a, b, c) = (0.675 * 1.0622 * 255.0, 0.325 * 1.0622 * 255.0, -0.0620 * 255.0);
        a * x.powf(0.375) + b * x.sqrt() + c
    };
    v.round_ties_even().clamp(0.0, 255.0) as u8
}
