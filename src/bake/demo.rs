//! `lamina bake --demo`: the lecture's comparison, measured. A dense mesh made in code
//! ([`super::dense`], a million triangles by default) is simplified to a thousand, baked, and
//! rendered by lamina three ways under one camera: the dense mesh, the light mesh alone, and
//! the light mesh with its baked tangent-space normal map, under three light directions. FLIP
//! against the dense render says how close each comes: over the pixels both meshes cover
//! (one pixel in from either outline: the silhouette is what a normal map cannot move), and
//! over the whole image.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{Mat4, Vec3};

use super::BakeOptions;
use super::dense::{DenseShape, dense_mesh};
use super::output::{BakeJob, BakeOutput, Bits, NORMAL_MAP, bake_to_dir};
use crate::metrics::{flip_map, save_png};
use crate::scene::image_io::load_texture;
use crate::scene::{Camera, ColorSpace, Light, MapKind, Material, Mesh, Object, Scene};
use crate::{Error, PreparedScene, RenderOptions, Renderer, Result, Shading};

/// The demo's settings.
#[derive(Clone, Debug)]
pub struct DemoOptions {
    /// The dense surface.
    pub shape: DenseShape,
    /// Cells per cube face edge of the dense mesh: 12·grid² triangles.
    pub grid: u32,
    /// The simplification target.
    pub triangles: usize,
    /// The bake's settings.
    pub bake: BakeOptions,
    /// Bits per channel of the maps.
    pub bits: Bits,
    /// Width and height of each render.
    pub image: u32,
    /// Where the bake, the renders and the picture go.
    pub out: PathBuf,
}

impl Default for DemoOptions {
    fn default() -> Self {
        Self {
            shape: DenseShape::NoisySphere { amplitude: 0.04 },
            grid: 289,
            triangles: 1000,
            bake: BakeOptions::default(),
            bits: Bits::Eight,
            image: 512,
            out: PathBuf::from("target/bake-demo"),
        }
    }
}

/// The three light directions (where the light travels): upper left front, low from the
/// right, grazing from above.
pub const LIGHTS: [Vec3; 3] = [Vec3::new(-0.5, -0.6, -0.62), Vec3::new(0.85, -0.2, -0.5), Vec3::new(-0.1, -0.97, -0.2)];

/// FLIP of one light direction.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct LightRow {
    /// The direction the light travels.
    pub direction: [f32; 3],
    /// Light mesh with the baked map against the dense mesh, silhouettes excluded.
    pub baked_inside: f64,
    /// The same over the whole image.
    pub baked_all: f64,
    /// Light mesh without the map against the dense mesh, silhouettes excluded.
    pub flat_inside: f64,
    /// The same over the whole image.
    pub flat_all: f64,
    /// Pixels compared "inside".
    pub inside_pixels: usize,
    /// Pixels one mesh covers and the other does not.
    pub silhouette_pixels: usize,
}

/// What the demo made and measured.
#[derive(Clone, Debug)]
pub struct DemoReport {
    /// The bake.
    pub bake: BakeOutput,
    /// Wall time to make the dense mesh, ms.
    pub dense_ms: f64,
    /// Wall time to upload the three meshes once and render them under the three lights, ms.
    pub render_ms: f64,
    /// The displacement amplitude of the dense mesh.
    pub amplitude: f64,
    /// One row per light direction.
    pub lights: Vec<LightRow>,
    /// The side-by-side picture.
    pub picture: PathBuf,
}

/// The clear colour: bluish, so no pixel of the grey meshes under white light can equal it,
/// and coverage is exactly "not the clear colour" (read from a corner pixel).
const BACKGROUND: Vec3 = Vec3::new(0.010, 0.012, 0.022);

/// Runs the demo (see the module docs).
pub fn run(opts: &DemoOptions, renderer: &mut Renderer) -> Result<DemoReport> {
    let t = Instant::now();
    let dense = dense_mesh("dense", opts.shape, opts.grid);
    let dense_ms = t.elapsed().as_secs_f64() * 1e3;
    let job = BakeJob {
        high: &dense,
        low: None,
        triangles: opts.triangles,
        force_atlas: false,
        options: opts.bake.clone(),
        bits: opts.bits,
        out: opts.out.clone(),
    };
    let bake = bake_to_dir(&job)?;
    let normal_map = Arc::new(load_texture(&opts.out.join(NORMAL_MAP), ColorSpace::Linear)?);
    let size = opts.image;
    let t = Instant::now();
    // Uploaded once (the dense mesh is a million triangles); only the light moves.
    let low = Arc::new(bake.low.clone());
    let mut dense = renderer.prepare(demo_scene(Arc::new(dense), None, LIGHTS[0]), Shading::Specialized)?;
    let mut flat = renderer.prepare(demo_scene(low.clone(), None, LIGHTS[0]), Shading::Specialized)?;
    let mut baked = renderer.prepare(demo_scene(low, Some(normal_map), LIGHTS[0]), Shading::Specialized)?;
    let mut lights = Vec::new();
    let mut panels = Vec::new();
    for (li, &direction) in LIGHTS.iter().enumerate() {
        let mut render = |p: &mut PreparedScene| -> Result<Vec<u8>> {
            p.set_lights(vec![sun(direction)])?;
            Ok(renderer.render_prepared(p, &RenderOptions::new(size, size))?.rgba8)
        };
        let (reference, flat, baked) = (render(&mut dense)?, render(&mut flat)?, render(&mut baked)?);
        // The corner pixel is background in every render (the mesh is framed well inside).
        let covered = |img: &[u8]| -> Vec<bool> { img.chunks_exact(4).map(|p| p[..3] != img[..3]).collect() };
        let (cd, cl) = (covered(&reference), covered(&baked));
        let w = size as usize;
        let both: Vec<bool> = cd.iter().zip(&cl).map(|(a, b)| *a && *b).collect();
        // One pixel in from either outline.
        let inside: Vec<bool> = (0..both.len())
            .map(|i| {
                let (x, y) = (i % w, i / w);
                both[i]
                    && x > 0
                    && y > 0
                    && x + 1 < w
                    && y + 1 < w
                    && both[i - 1]
                    && both[i + 1]
                    && both[i - w]
                    && both[i + w]
            })
            .collect();
        let flip_of = |test: &[u8]| -> Result<(f64, f64)> {
            let map = flip_map(&reference, test, size, size)?;
            let all = map.iter().map(|&v| v as f64).sum::<f64>() / map.len() as f64;
            let (sum, n) = map
                .iter()
                .zip(&inside)
                .filter(|(_, m)| **m)
                .fold((0.0, 0usize), |(s, n), (v, _)| (s + *v as f64, n + 1));
            Ok((sum / n.max(1) as f64, all))
        };
        let (baked_inside, baked_all) = flip_of(&baked)?;
        let (flat_inside, flat_all) = flip_of(&flat)?;
        lights.push(LightRow {
            direction: direction.normalize().to_array(),
            baked_inside,
            baked_all,
            flat_inside,
            flat_all,
            inside_pixels: inside.iter().filter(|m| **m).count(),
            silhouette_pixels: cd.iter().zip(&cl).filter(|(a, b)| a != b).count(),
        });
        if li == 0 {
            panels = vec![reference, flat, baked];
        }
    }
    let render_ms = t.elapsed().as_secs_f64() * 1e3;
    let picture = opts.out.join("comparison.png");
    save_side_by_side(&picture, size, &panels)?;
    let validation = renderer.validation();
    if validation.errors() + validation.warnings() > 0 {
        return Err(Error::invalid(
            "validation",
            format!("{} errors, {} warnings", validation.errors(), validation.warnings()),
        ));
    }
    let report = DemoReport { bake, dense_ms, render_ms, amplitude: opts.shape.amplitude(), lights, picture };
    let json = serde_json::json!({
        "dense_triangles": report.bake.high_triangles,
        "low_triangles": report.bake.low_triangles,
        "amplitude": report.amplitude,
        "ao_rays": report.bake.report.ao_rays,
        "dense_ms": report.dense_ms,
        "render_ms": report.render_ms,
        "bake_ms": report.bake.timings.iter().map(|(_, ms)| ms).sum::<f64>(),
        "image": size,
        "lights": report.lights,
    });
    let path = opts.out.join("demo.json");
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::invalid("bake", e.to_string()))?;
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    Ok(report)
}

/// The demo's scene: one mesh, grey, a little specular, one white directional light.
fn demo_scene(mesh: Arc<Mesh>, normal_map: Option<Arc<crate::scene::Texture>>, light: Vec3) -> Scene {
    let mut scene = Scene::new("bake demo", Camera::looking_at(Vec3::new(0.0, 0.45, 2.85), Vec3::ZERO));
    scene.background = BACKGROUND;
    scene.ambient_light = Vec3::splat(0.06);
    scene.lights.push(sun(light));
    let mut material = Material {
        diffuse_color: Vec3::splat(0.8),
        specular_color: Vec3::splat(0.12),
        shininess: 24.0,
        ..Material::named("clay")
    };
    if let Some(map) = normal_map {
        material = material.with_map(MapKind::Normal, map);
    }
    scene.materials.push(material);
    scene.objects.push(Object::new(mesh, 0, Mat4::IDENTITY));
    scene
}

/// A white directional light travelling along `direction`.
fn sun(direction: Vec3) -> Light {
    Light::Directional { direction: direction.normalize(), diffuse: Vec3::ONE, specular: Vec3::ONE, shadow: None }
}

/// The panels side by side, 6 px apart, on the demo's background.
fn save_side_by_side(path: &std::path::Path, size: u32, panels: &[Vec<u8>]) -> Result<()> {
    const GAP: u32 = 6;
    let n = panels.len() as u32;
    let width = n * size + (n - 1) * GAP;
    let mut sheet = vec![255u8; (width * size * 4) as usize];
    for (i, p) in panels.iter().enumerate() {
        let x0 = i as u32 * (size + GAP);
        for y in 0..size {
            let src = &p[(y * size * 4) as usize..((y + 1) * size * 4) as usize];
            let at = ((y * width + x0) * 4) as usize;
            sheet[at..at + src.len()].copy_from_slice(src);
        }
    }
    save_png(path, width, size, &sheet)
}
