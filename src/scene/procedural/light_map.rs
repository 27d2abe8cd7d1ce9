//! Light-map baking: a small analytic bake of one point light (soft sphere shadows) and
//! ambient light (soft corner and contact occlusion) into a texel atlas laid out by
//! rectangle and sphere charts, stored as a float or an sRGB light map.

use glam::{Vec2, Vec3};

use super::common::{smoothstep, srgb_texel};
use super::normal_map::sphere_frame;
use crate::Error;
use crate::scene::{ColorSpace, Texture};

/// How strongly a perpendicular plane darkens ambient light right at the corner.
const CORNER_OCCLUSION: f32 = 0.7;
/// Distance (world units) over which a corner's darkening fades (e-folding).
const CORNER_FALLOFF: f32 = 0.45;
/// The most a sphere darkens ambient light (at contact, where it would hide the whole sky).
const SPHERE_OCCLUSION: f32 = 0.85;
/// Padding, in texels, baked around each rectangle chart.
const CHART_PADDING: f32 = 2.0;

/// A surface covered by a light map: which part of the atlas it occupies and where that
/// part lies in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BakeSurface {
    /// A flat rectangle: the atlas rectangle `atlas_min..atlas_max` (uv set 1, v down) maps
    /// linearly onto the world parallelogram `origin + s·u_edge + t·v_edge`, s, t ∈ [0, 1]
    /// (`origin` is the chart's top-left). Its normal is `normalize(v_edge × u_edge)`: u to
    /// the right and v downwards seen from the front. Two texels of padding around the
    /// rectangle are baked too (extending the plane), so filtering at a chart's edge never
    /// fetches unrelated texels.
    Rect {
        /// Top-left of the chart in the atlas.
        atlas_min: Vec2,
        /// Bottom-right of the chart in the atlas.
        atlas_max: Vec2,
        /// World position of the chart's top-left.
        origin: Vec3,
        /// World vector along the chart's top edge.
        u_edge: Vec3,
        /// World vector down the chart's left edge.
        v_edge: Vec3,
    },
    /// The whole atlas onto a sphere laid out like [`crate::scene::shapes::uv_sphere`] (u =
    /// longitude from −Z, v = 0 at the +Y pole), so that mesh's uv set 0 can serve as its uv
    /// set 1.
    Sphere {
        /// World centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
}

/// What [`bake_light_map`] bakes: one point light, ambient light, and the occluders that
/// shade them.
#[derive(Clone, Debug, PartialEq)]
pub struct Bake {
    /// World position of the point light.
    pub light_position: Vec3,
    /// Its diffuse radiance `L_d` (linear RGB).
    pub light_color: Vec3,
    /// `(k_c, k_l, k_q)`, as for [`crate::scene::Light::Point`].
    pub attenuation: Vec3,
    /// Radius of the light, which sets how soft shadow edges are.
    pub light_radius: f32,
    /// Ambient light `L_a` (linear RGB), darkened by occlusion.
    pub ambient: Vec3,
    /// Spheres `(centre, radius)` that cast soft shadows and darken ambient light near them.
    pub spheres: Vec<(Vec3, f32)>,
    /// Planes `(point, unit normal)` — floor, walls — that darken ambient light in the
    /// corners they form with other surfaces.
    pub planes: Vec<(Vec3, Vec3)>,
}

/// Bakes *incident light* — what arrives at each texel's surface point, before any albedo —
/// into a `width × height` atlas of linear RGB, row-major with row 0 at v = 0:
///
/// ```text
/// E(p, n) = L_a · occlusion(p, n) + L_d · max(n·l, 0) · 1/(k_c + k_l·d + k_q·d²) · shadow(p)
/// ```
///
/// It is a teaching bake, analytic and cheap, not global illumination:
///
/// * `shadow` — for each sphere between the point and the light, how far the ray to the
///   light's centre misses the sphere, against a penumbra that widens with the distance
///   behind the sphere (a light of `light_radius`): soft shadows.
/// * `occlusion` — each plane darkens surfaces facing it by up to 70 % at contact, fading
///   with an e-folding distance of 0.45 units (soft corners where floor meets wall); each
///   sphere by its projected solid-angle fraction `cos · (r/d)²`, at most 85 % (contact
///   shadows).
///
/// Texels outside every surface hold the ambient light, so filtering never bleeds black.
/// A surface's own sphere (a point on or inside it) neither shadows nor occludes it; its
/// `n·l` already does.
pub fn bake_light_map(width: u32, height: u32, surfaces: &[BakeSurface], bake: &Bake) -> crate::Result<Vec<Vec3>> {
    let bad = |m: String| Err(Error::invalid("light map bake", m));
    if width == 0 || height == 0 {
        return bad(format!("atlas is {width}x{height}"));
    }
    let finite = bake.light_position.is_finite()
        && bake.light_color.is_finite()
        && bake.attenuation.is_finite()
        && bake.ambient.is_finite()
        && bake.light_radius.is_finite()
        && bake.spheres.iter().all(|(c, r)| c.is_finite() && r.is_finite())
        && bake.planes.iter().all(|(p, n)| p.is_finite() && n.is_finite());
    if !finite || bake.attenuation.min_element() < 0.0 || bake.attenuation.max_element() <= 0.0 {
        return bad("values must be finite and the attenuation >= 0, not all zero".into());
    }
    let (w, h) = (width as usize, height as usize);
    let mut out = vec![bake.ambient; w * h];
    // 0: nothing yet, 1: another chart's padding, 2: a chart's interior.
    let mut owner = vec![0u8; w * h];
    for (i, surface) in surfaces.iter().enumerate() {
        match *surface {
            BakeSurface::Rect { atlas_min, atlas_max, origin, u_edge, v_edge } => {
                let normal = v_edge.cross(u_edge);
                let inside_atlas = atlas_min.cmpge(Vec2::ZERO).all() && atlas_max.cmple(Vec2::ONE).all();
                if !inside_atlas || atlas_min.cmpge(atlas_max).any() || !normal.is_finite() || normal.length() < 1e-9 {
                    return bad(format!(
                        "surface {i}: the atlas rectangle must lie in [0, 1]² and the edges span a plane"
                    ));
                }
                let normal = normal.normalize();
                let size = Vec2::new(width as f32, height as f32);
                let texels = (atlas_max - atlas_min) * size;
                let lo = ((atlas_min * size) - CHART_PADDING).floor().max(Vec2::ZERO);
                let hi = ((atlas_max * size) + CHART_PADDING).ceil().min(size);
                for y in lo.y as usize..hi.y as usize {
                    for x in lo.x as usize..hi.x as usize {
                        let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                        let st = (centre - atlas_min * size) / texels;
                        let interior = st.cmpge(Vec2::ZERO).all() && st.cmple(Vec2::ONE).all();
                        let k = y * w + x;
                        if interior || owner[k] == 0 {
                            owner[k] = if interior { 2 } else { 1 };
                            out[k] = incident(bake, origin + st.x * u_edge + st.y * v_edge, normal);
                        }
                    }
                }
            }
            BakeSurface::Sphere { center, radius } => {
                if !(center.is_finite() && radius.is_finite() && radius > 0.0) {
                    return bad(format!("surface {i}: the sphere needs a finite centre and a positive radius"));
                }
                for y in 0..h {
                    for x in 0..w {
                        let [_, _, n] = sphere_frame((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                        out[y * w + x] = incident(bake, center + n * radius, n);
                        owner[y * w + x] = 2;
                    }
                }
            }
        }
    }
    Ok(out)
}

/// [`bake_light_map`]'s `E(p, n)`.
fn incident(bake: &Bake, p: Vec3, n: Vec3) -> Vec3 {
    let mut occlusion = 1.0;
    for &(q, m) in &bake.planes {
        let m = m.normalize_or_zero();
        let d = (p - q).dot(m).max(0.0);
        let facing = 0.5 - 0.5 * n.dot(m);
        occlusion *= 1.0 - CORNER_OCCLUSION * facing * (-d / CORNER_FALLOFF).exp();
    }
    let outside = |c: Vec3, r: f32| (p - c).length() > r * 1.001;
    for &(c, r) in bake.spheres.iter().filter(|(c, r)| outside(*c, *r)) {
        let to = c - p;
        let d = to.length();
        occlusion *= 1.0 - SPHERE_OCCLUSION * (n.dot(to) / d).max(0.0) * (r / d).powi(2);
    }
    let ambient = bake.ambient * occlusion;
    let to_light = bake.light_position - p;
    let dist = to_light.length();
    if dist < 1e-6 {
        return ambient;
    }
    let l = to_light / dist;
    let lambert = n.dot(l).max(0.0);
    if lambert == 0.0 {
        return ambient;
    }
    let k = bake.attenuation;
    let attenuation = 1.0 / (k.x + k.y * dist + k.z * dist * dist).max(1e-6);
    let mut shadow = 1.0;
    for &(c, r) in bake.spheres.iter().filter(|(c, r)| outside(*c, *r)) {
        let t = (c - p).dot(l);
        if t <= 0.0 || t >= dist {
            continue;
        }
        let miss = (p + l * t - c).length();
        let penumbra = (bake.light_radius * t / dist).max(1e-3);
        shadow *= smoothstep(r - penumbra, r + penumbra, miss);
    }
    ambient + bake.light_color * (lambert * attenuation * shadow)
}

/// A baked atlas as a float light map ([`ColorSpace::Float`]): values above 1 (near the
/// light) survive.
pub fn light_map_float(name: &str, width: u32, height: u32, texels: &[Vec3]) -> crate::Result<Texture> {
    let rgba = texels.iter().flat_map(|c| [c.x, c.y, c.z, 1.0]).collect();
    Texture::new_float(name, width, height, rgba)
}

/// A baked atlas as an sRGB light map (8 bits, sRGB-encoded like a photo of the light):
/// values are clamped to [0, 1], so anything brighter than 1 is lost.
pub fn light_map_srgb(name: &str, width: u32, height: u32, texels: &[Vec3]) -> crate::Result<Texture> {
    let rgba = texels.iter().flat_map(|&c| srgb_texel(c)).collect();
    Texture::new(name, width, height, rgba, ColorSpace::Srgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room_bake() -> (Bake, [BakeSurface; 2]) {
        let bake = Bake {
            light_position: Vec3::new(0.0, 2.0, 0.0),
            light_color: Vec3::splat(3.0),
            attenuation: Vec3::new(1.0, 0.0, 0.1),
            light_radius: 0.2,
            ambient: Vec3::splat(0.1),
            spheres: vec![(Vec3::new(1.0, 0.5, 0.0), 0.5)],
            planes: vec![(Vec3::ZERO, Vec3::Y), (Vec3::new(-2.0, 0.0, 0.0), Vec3::X)],
        };
        let floor = BakeSurface::Rect {
            atlas_min: Vec2::new(0.0, 0.0),
            atlas_max: Vec2::new(0.5, 1.0),
            origin: Vec3::new(-2.0, 0.0, -2.0),
            u_edge: Vec3::new(4.0, 0.0, 0.0),
            v_edge: Vec3::new(0.0, 0.0, 4.0),
        };
        let sphere = BakeSurface::Sphere { center: Vec3::new(1.0, 0.5, 0.0), radius: 0.5 };
        (bake, [floor, sphere])
    }

    #[test]
    fn light_map_bake_lights_shadows_and_darkens_corners() {
        let (bake, [floor, _]) = room_bake();
        let (w, h) = (64u32, 32u32);
        let texels = bake_light_map(w, h, &[floor], &bake).unwrap();
        assert_eq!(texels.len(), (w * h) as usize);
        assert!(texels.iter().all(|c| c.is_finite() && c.min_element() >= 0.0));
        // Floor texel at world (x, z): s = (x + 2) / 4 over atlas u 0..0.5, t = (z + 2) / 4.
        let at = |x: f32, z: f32| {
            let (px, py) = (((x + 2.0) / 4.0 * 0.5 * w as f32) as usize, ((z + 2.0) / 4.0 * h as f32) as usize);
            texels[py.min(h as usize - 1) * w as usize + px.min(w as usize - 1)].x
        };
        let under_light = at(0.0, 0.0);
        assert!(under_light > 1.0, "a float map keeps HDR values: {under_light}");
        let shadowed = at(1.9, 0.0);
        assert!(shadowed < 0.5 * at(0.0, 1.9), "the sphere shadows the floor behind it: {shadowed}");
        assert!(at(-1.98, 1.9) < at(-1.0, 1.9), "the wall corner is darker ({} vs {})", at(-1.98, 1.9), at(-1.0, 1.9));
        // Outside every chart: ambient.
        assert_eq!(texels[(h as usize / 2) * w as usize + w as usize - 1], bake.ambient);
        let tex = light_map_float("lm", w, h, &texels).unwrap();
        assert_eq!((tex.color_space, tex.rgba32f.len()), (ColorSpace::Float, (w * h * 4) as usize));
        let srgb = light_map_srgb("lm", w, h, &texels).unwrap();
        assert_eq!(srgb.color_space, ColorSpace::Srgb);
    }

    #[test]
    fn light_map_bake_of_a_sphere_lights_its_top() {
        let (bake, [_, sphere]) = room_bake();
        let texels = bake_light_map(32, 16, &[sphere], &bake).unwrap();
        let top = texels[32 + 16].x;
        let bottom = texels[14 * 32 + 16].x;
        assert!(top > 4.0 * bottom, "top {top} vs bottom {bottom}");
        assert!(bottom > 0.0 && bottom < bake.ambient.x, "the floor occludes the underside: {bottom}");
    }

    #[test]
    fn light_map_bake_rejects_bad_input() {
        let (bake, [floor, _]) = room_bake();
        assert!(bake_light_map(0, 4, &[floor], &bake).is_err());
        let flat = BakeSurface::Rect {
            atlas_min: Vec2::ZERO,
            atlas_max: Vec2::ONE,
            origin: Vec3::ZERO,
            u_edge: Vec3::X,
            v_edge: Vec3::X,
        };
        assert!(bake_light_map(4, 4, &[flat], &bake).is_err());
        let outside = BakeSurface::Rect {
            atlas_min: Vec2::ZERO,
            atlas_max: Vec2::splat(1.5),
            origin: Vec3::ZERO,
            u_edge: Vec3::X,
            v_edge: Vec3::Z,
        };
        assert!(bake_light_map(4, 4, &[outside], &bake).is_err());
        let dark = Bake { attenuation: Vec3::ZERO, ..bake.clone() };
        assert!(bake_light_map(4, 4, &[floor], &dark).is_err());
        let nan = Bake { ambient: Vec3::NAN, ..bake };
        assert!(bake_light_map(4, 4, &[floor], &nan).is_err());
    }
}
