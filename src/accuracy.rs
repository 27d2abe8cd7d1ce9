//! Accuracy measurements on the GPU path that need a closed form rather than an image:
//! the angular error of each normal-map encoding (here) and the distance of each parallax
//! setting's hit from the exact one ([`parallax`]).
//!
//! A flat quad faces the camera with a normal map of known unit normals — spread over the
//! hemisphere, many near the horizon where rebuilding z is worst — read with nearest
//! filtering, each texel magnified over several pixels. The renderer writes its shading
//! normal exactly (`RenderOptions::debug_shading_normal`); at the pixels well inside a texel
//! that normal is the decoded texel carried through the tangent frame, and its angle to the
//! exact normal, carried through the same frame in f64, is the encoding's error as the GPU
//! decodes it.

pub mod parallax;

use std::sync::Arc;

use glam::{DVec3, Mat4, Vec2, Vec3};

use crate::scene::{Camera, Filter, MapKind, Material, NormalFormat, Object, Scene, TextureMap, Wrap, shapes};
use crate::{Error, RenderOptions, Renderer, Result};

/// The angle between the GPU's decoded normals and the exact ones, over the texels of the
/// test map.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct EncodingError {
    /// Largest angle, degrees.
    pub max_deg: f64,
    /// Mean angle, degrees.
    pub mean_deg: f64,
    /// Largest angle between the GPU's decode and the f64 decode of the same texels: the
    /// shader's own precision, apart from the encoding.
    pub max_deg_vs_f64_decode: f64,
    /// Texels measured.
    pub texels: usize,
}

/// Texels a side of the test map, and pixels a side of the render.
const TEXELS: u32 = 32;
const PIXELS: u32 = 384;

/// The exact normals of the test map: a golden-angle spiral over the hemisphere with
/// `z = u²`, so half of them lie within 30° of the horizon.
pub fn test_normals(count: usize) -> Vec<DVec3> {
    (0..count)
        .map(|i| {
            let u = (i as f64 + 0.5) / count as f64;
            let phi = i as f64 * 2.399_963_229_728_653;
            let z = u * u;
            let r = (1.0 - z * z).sqrt();
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Renders the test map stored in `format` and measures it (see the module docs).
pub fn normal_encoding_error(r: &mut Renderer, format: NormalFormat) -> Result<EncodingError> {
    let normals = test_normals((TEXELS * TEXELS) as usize);
    let texture = Arc::new(format.encode("encoding test", TEXELS, TEXELS, &normals)?);
    let mut m = Material { ambient_color: Vec3::ZERO, specular_color: Vec3::ZERO, ..Material::named("normals") };
    // The encoding first: the map is prepared for specular anti-aliasing in it.
    m.normal_encoding = format.encoding();
    m.set_map(MapKind::Normal, Some(TextureMap::new(texture).filter(Filter::Nearest).wrap(Wrap::ClampToEdge)));
    // The quad fills 80 % of the view's height, 2 units wide, 3 units away.
    let (side, distance) = (2.0f32, 3.0f32);
    let fov_y = 2.0 * (side / 2.0 / 0.8 / distance).atan();
    let mesh = shapes::quad("quad", side, side, Vec2::ONE).with_tangents()?;
    let (t, n) = (mesh.tangents[0], mesh.normals[0].as_dvec3());
    let tangent = t.truncate().as_dvec3();
    let bitangent = f64::from(t.w) * n.cross(tangent);
    let mut scene = Scene::new(
        "normal encoding",
        Camera { eye: DVec3::new(0.0, 0.0, f64::from(distance)), target: DVec3::ZERO, up: Vec3::Y, fov_y, near: 0.1 },
    );
    scene.materials.push(m);
    scene.objects.push(Object::new(Arc::new(mesh), 0, Mat4::IDENTITY));
    let mut opts = RenderOptions::new(PIXELS, PIXELS);
    opts.debug_shading_normal = true;
    let frame = r.render_offscreen(&scene, &opts)?;
    // Pixel centre → point of the quad's plane → uv (u along +x, v down) → texel.
    let px_per_unit = f64::from(PIXELS) / 2.0 / (f64::from(distance) * (f64::from(fov_y) / 2.0).tan());
    let texel_px = px_per_unit * f64::from(side) / f64::from(TEXELS);
    let mut worst = vec![(0.0f64, 0.0f64, false); normals.len()];
    for y in 0..PIXELS {
        for x in 0..PIXELS {
            let wx = (f64::from(x) + 0.5 - f64::from(PIXELS) / 2.0) / px_per_unit;
            let wy = (f64::from(PIXELS) / 2.0 - f64::from(y) - 0.5) / px_per_unit;
            let (u, v) = (wx / f64::from(side) + 0.5, 0.5 - wy / f64::from(side));
            let (tu, tv) = (u * f64::from(TEXELS), v * f64::from(TEXELS));
            // Only pixels two pixels or more inside a texel: no doubt which texel they read.
            let margin = 2.0 / texel_px;
            let inside = |c: f64| c - c.floor() > margin && c.ceil() - c > margin;
            if !(0.0..f64::from(TEXELS)).contains(&tu) || !(0.0..f64::from(TEXELS)).contains(&tv) {
                continue;
            }
            if !inside(tu) || !inside(tv) {
                continue;
            }
            let i = (tv as usize) * TEXELS as usize + tu as usize;
            let p = ((y * PIXELS + x) * 4) as usize;
            let got = DVec3::new(frame.linear[p].into(), frame.linear[p + 1].into(), frame.linear[p + 2].into());
            let frame_of = |ts: DVec3| (ts.x * tangent + ts.y * bitangent + ts.z * n).normalize();
            let exact = frame_of(normals[i]);
            let texel = texture_texel(&scene, i);
            let decoded = frame_of(crate::scene::normal_encoding::decode(format.encoding(), texel).normalize());
            let w = &mut worst[i];
            w.0 = w.0.max(angle_deg(got, exact));
            w.1 = w.1.max(angle_deg(got, decoded));
            w.2 = true;
        }
    }
    let measured: Vec<_> = worst.iter().filter(|w| w.2).collect();
    if measured.len() < normals.len() {
        let msg = format!("{} of {} texels were seen", measured.len(), normals.len());
        return Err(Error::invalid("normal encoding test", msg));
    }
    Ok(EncodingError {
        max_deg: measured.iter().map(|w| w.0).fold(0.0, f64::max),
        mean_deg: measured.iter().map(|w| w.0).sum::<f64>() / measured.len() as f64,
        max_deg_vs_f64_decode: measured.iter().map(|w| w.1).fold(0.0, f64::max),
        texels: measured.len(),
    })
}

/// Texel `i` of the scene's normal map, in [0, 1].
fn texture_texel(scene: &Scene, i: usize) -> DVec3 {
    let tex = &scene.materials[0].map(MapKind::Normal).expect("the test map").texture;
    let [r, g, b, _] = tex.texel_linear((i % TEXELS as usize) as i64, (i / TEXELS as usize) as i64);
    DVec3::new(r, g, b)
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.normalize_or_zero(), b.normalize_or_zero());
    // atan2 of |a × b| and a · b: accurate for tiny angles, where acos is not.
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}
