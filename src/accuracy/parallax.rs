//! How far each parallax setting's hit lies from the exact ray–height-field hit, in texels.
//!
//! An image barely tells parallax settings apart once the march has found the right layer:
//! a tenth of a texel moves a pixel's colour by less than the filtering does, so FLIP against
//! the `truth` reference stops ranking them (the refinement sweeps' FLIP means agree to
//! 0.0001). This harness measures the hit itself. A unit quad carries the analytic height
//! field h = 0.5 + 0.5·sin(8πu)·sin(8πv) in a 512² map at depth 0.05, seen from several
//! angles off its normal; the renderer writes the uv each fragment's parallax found
//! (`RenderOptions::debug_parallax_uv`), and `reference::parallax::hit` marches the same
//! bilinear surface in f64 for the exact one. The exact hits depend only on the view, so they
//! are computed once and every setting is measured against them.

use std::sync::Arc;

use glam::{DVec2, DVec3, Mat4, Vec2, Vec3};

use crate::reference::{parallax, sample_map};
use crate::scene::{Camera, Filter, Light, MapKind, Material, Object, Parallax, Scene, TextureMap, shapes};
use crate::{Error, RenderOptions, Renderer, Result};

/// Texels a side of the height map.
const TEXELS: u32 = 512;
/// Pixels a side of each render.
const PIXELS: u32 = 160;
/// The parallax depth of the harness, in uv units.
const SCALE: f32 = 0.05;

/// The view angles the harness measures by default: head-on to grazing.
pub const ANGLES_DEG: [f64; 5] = [0.0, 20.0, 45.0, 60.0, 80.0];

/// The distances of a setting's hits from the exact ones over the pixels of one view (or of
/// all views pooled), texels of the 512² map.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct HitError {
    /// Degrees off the quad's normal (NaN for the pooled figures).
    pub angle_deg: f64,
    /// Mean distance.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
    /// Pixels measured: those whose entry uv lies inside [0.1, 0.9]².
    pub pixels: usize,
}

/// The exact hits of every view, ready to measure settings against.
pub struct HitTest {
    map: TextureMap,
    views: Vec<View>,
}

struct View {
    angle_deg: f64,
    camera: Camera,
    /// (pixel index, exact hit uv) of each measured pixel.
    hits: Vec<(usize, DVec2)>,
}

impl HitTest {
    /// Marches the exact hit of every measured pixel of every view (`angles_deg`, each below
    /// 90°): a few seconds on two cores.
    pub fn new(angles_deg: &[f64]) -> Result<Self> {
        let pi8 = 8.0 * std::f64::consts::PI;
        let n = TEXELS as usize;
        let heights: Vec<f32> = (0..n * n)
            .map(|i| {
                let (u, v) = (((i % n) as f64 + 0.5) / n as f64, ((i / n) as f64 + 0.5) / n as f64);
                (0.5 + 0.5 * (pi8 * u).sin() * (pi8 * v).sin()) as f32
            })
            .collect();
        let texture = crate::scene::procedural::height_texture("parallax test", &heights, TEXELS, TEXELS)?;
        let map = TextureMap::new(Arc::new(texture)).filter(Filter::Linear);
        let depth = |uv: DVec2| f64::from(SCALE) * (1.0 - sample_map(&map, uv).x);
        let mut views = Vec::with_capacity(angles_deg.len());
        for &angle_deg in angles_deg {
            if !(0.0..89.0).contains(&angle_deg) {
                return Err(Error::invalid("parallax hit test", format!("view angle {angle_deg}°: expected 0–89°")));
            }
            let a = angle_deg.to_radians();
            let camera = Camera {
                eye: DVec3::new(a.sin(), 0.0, a.cos()) * 1.6,
                target: DVec3::ZERO,
                up: Vec3::Y,
                fov_y: 0.7,
                near: 0.05,
            };
            let inv_view = camera.view_f64().inverse();
            let tan_half = (f64::from(camera.fov_y) / 2.0).tan();
            let eye = camera.eye;
            // Pixel centre → ray → the quad's plane (z = 0) → entry uv (u along +x, v down).
            let exact = |i: usize| -> Option<(usize, DVec2)> {
                let (x, y) = ((i % PIXELS as usize) as f64, (i / PIXELS as usize) as f64);
                let s = f64::from(PIXELS);
                let ndc = DVec2::new(2.0 * (x + 0.5) / s - 1.0, 1.0 - 2.0 * (y + 0.5) / s);
                let dir = inv_view.transform_vector3(DVec3::new(ndc.x * tan_half, ndc.y * tan_half, -1.0)).normalize();
                let t = -eye.z / dir.z;
                let p = eye + dir * t;
                let uv0 = DVec2::new(p.x + 0.5, 0.5 - p.y);
                if t <= 0.0 || uv0.min_element() < 0.1 || uv0.max_element() > 0.9 {
                    return None;
                }
                Some((i, parallax::hit(&depth, uv0, -dir, f64::from(SCALE)).0))
            };
            use rayon::prelude::*;
            let hits: Vec<(usize, DVec2)> = (0..(PIXELS * PIXELS) as usize).into_par_iter().filter_map(exact).collect();
            if hits.len() < 200 {
                let msg = format!("at {angle_deg}° only {} pixels see the quad", hits.len());
                return Err(Error::invalid("parallax hit test", msg));
            }
            views.push(View { angle_deg, camera, hits });
        }
        Ok(Self { map, views })
    }

    /// Renders the quad with `setting` (its depth replaced by the harness's) from every view
    /// and measures its hits: one figure per view, then all views pooled.
    pub fn measure(&self, r: &mut Renderer, setting: Parallax) -> Result<(Vec<HitError>, HitError)> {
        let mut per_view = Vec::with_capacity(self.views.len());
        let mut pooled = Vec::new();
        for (k, view) in self.views.iter().enumerate() {
            let frame = r.render_offscreen(&self.scene(k, setting)?, &self.options())?;
            let mut e: Vec<f64> = view
                .hits
                .iter()
                .map(|&(i, want)| {
                    let got = DVec2::new(f64::from(frame.linear[4 * i]), f64::from(frame.linear[4 * i + 1]));
                    (got - want).length() * f64::from(TEXELS)
                })
                .collect();
            per_view.push(figures(view.angle_deg, &mut e));
            pooled.extend(e);
        }
        Ok((per_view, figures(f64::NAN, &mut pooled)))
    }

    fn options(&self) -> RenderOptions {
        let mut opts = RenderOptions::new(PIXELS, PIXELS);
        opts.debug_parallax_uv = true;
        opts
    }

    /// The scene of view `k` (in the order of the angles given to [`HitTest::new`]): the unit
    /// quad facing +Z, lit head-on by a white directional light, under `setting` at the
    /// harness's depth.
    pub fn scene(&self, k: usize, setting: Parallax) -> Result<Scene> {
        let view = self
            .views
            .get(k)
            .ok_or_else(|| Error::invalid("parallax hit test", format!("no view {k} of {}", self.views.len())))?;
        let mut m = Material { parallax: Some(Parallax { scale: SCALE, ..setting }), ..Material::named("parallax") };
        m.set_map(MapKind::Bump, Some(self.map.clone()));
        let quad = shapes::quad("quad", 1.0, 1.0, Vec2::ONE).with_tangents()?;
        let mut scene = Scene::new(format!("parallax hit test at {}°", view.angle_deg), view.camera);
        scene.lights =
            vec![Light::Directional { direction: Vec3::NEG_Z, diffuse: Vec3::ONE, specular: Vec3::ZERO, shadow: None }];
        scene.materials.push(m);
        scene.objects.push(Object::new(Arc::new(quad), 0, Mat4::IDENTITY));
        Ok(scene)
    }
}

fn figures(angle_deg: f64, e: &mut [f64]) -> HitError {
    e.sort_by(f64::total_cmp);
    let at = |p: f64| e[((e.len() - 1) as f64 * p).round() as usize];
    HitError {
        angle_deg,
        mean: e.iter().sum::<f64>() / e.len() as f64,
        p50: at(0.5),
        p99: at(0.99),
        max: at(1.0),
        pixels: e.len(),
    }
}
