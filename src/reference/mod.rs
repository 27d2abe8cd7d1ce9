//! An f64 CPU evaluator of lamina's shading model: the ground truth for accuracy.
//!
//! It shares no code with the GPU path except the scene description: rays are cast through
//! pixel centres (or a stratified grid of `spp` sub-pixel samples), hit points come from
//! exact ray–triangle intersection (Möller–Trumbore) over a bounding-volume hierarchy, and
//! the lecture's equation is evaluated in f64 with textures sampled bilinearly at level 0.
//! Because it ray-casts, attribute interpolation is perspective-correct by construction.

mod bvh;

use glam::{DMat3, DMat4, DVec2, DVec3, DVec4};

use crate::error::{Error, Result};
use crate::metrics::{encode_srgb8, srgb_to_linear};
use crate::scene::{ColorSpace, Light, Material, Scene, Texture};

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
    t: [DVec4; 3],
    material: usize,
}

/// Where a ray hit: triangle index, barycentrics (of vertices 1 and 2), distance.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    tri: usize,
    b1: f64,
    b2: f64,
    t: f64,
}

fn world_triangles(scene: &Scene) -> Vec<Tri> {
    let mut tris = Vec::new();
    for o in &scene.objects {
        let m = o.transform.as_dmat4();
        let nm = DMat3::from_mat4(m).inverse().transpose();
        let m3 = DMat3::from_mat4(m);
        let mesh = &o.mesh;
        for f in mesh.indices.chunks_exact(3) {
            let v = |k: usize| f[k] as usize;
            let tangent = |k: usize| {
                mesh.tangents.get(v(k)).map_or(DVec4::new(1.0, 0.0, 0.0, 1.0), |t| {
                    let t = t.as_dvec4();
                    (m3 * t.truncate()).normalize_or_zero().extend(t.w)
                })
            };
            tris.push(Tri {
                p: [0, 1, 2].map(|k| m.transform_point3(mesh.positions[v(k)].as_dvec3())),
                n: [0, 1, 2].map(|k| (nm * mesh.normals[v(k)].as_dvec3()).normalize_or_zero()),
                uv: [0, 1, 2].map(|k| mesh.uvs[v(k)].as_dvec2()),
                t: [0, 1, 2].map(tangent),
                material: o.material,
            });
        }
    }
    tris
}

/// Bilinear sample at `uv` (repeat wrap, texel centres at half-integers), decoded to linear.
pub fn sample_bilinear(tex: &Texture, uv: DVec2) -> DVec4 {
    let x = uv.x * tex.width as f64 - 0.5;
    let y = uv.y * tex.height as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let decode = |t: [u8; 4]| {
        let c = |i: usize| t[i] as f64 / 255.0;
        match tex.color_space {
            ColorSpace::Srgb => DVec4::new(srgb_to_linear(c(0)), srgb_to_linear(c(1)), srgb_to_linear(c(2)), c(3)),
            ColorSpace::Linear => DVec4::new(c(0), c(1), c(2), c(3)),
        }
    };
    let at = |dx: i64, dy: i64| decode(tex.texel(x0 as i64 + dx, y0 as i64 + dy));
    let top = at(0, 0).lerp(at(1, 0), fx);
    let bottom = at(0, 1).lerp(at(1, 1), fx);
    top.lerp(bottom, fy)
}

/// The lecture's equation at one surface point, in f64:
/// `Σ_i [L_d k_d max(0, n·l) + L_s k_s max(0, r·v)^α] + L_a k_a`, where both `k_d` and `k_a`
/// are their colour factor times the diffuse map's texel.
/// With a normal map the vectors are moved into tangent space, `x_ts = (x·T, x·B, x·N)`,
/// `B = w·cross(N, T)`, and `n = normalize(2·texel − 1)`.
pub fn shade(scene: &Scene, m: &Material, normal: DVec3, tangent: DVec4, uv: DVec2, to_eye: DVec3) -> DVec3 {
    let albedo = m.diffuse_map.as_ref().map_or(DVec3::ONE, |t| sample_bilinear(t, uv).truncate());
    let kd = m.diffuse_color.as_dvec3() * albedo;
    let ka = m.ambient_color.as_dvec3() * albedo;
    let nn = normal.normalize();
    let (n, basis) = match &m.normal_map {
        Some(map) => {
            let t = tangent.truncate().normalize();
            let b = tangent.w * nn.cross(t);
            let texel = sample_bilinear(map, uv).truncate();
            ((2.0 * texel - DVec3::ONE).normalize(), Some((t, b, nn)))
        }
        None => (nn, None),
    };
    let space = |x: DVec3| match basis {
        Some((t, b, nrm)) => DVec3::new(x.dot(t), x.dot(b), x.dot(nrm)),
        None => x,
    };
    let v = space(to_eye).normalize();
    let mut color = scene.ambient_light.as_dvec3() * ka;
    for light in &scene.lights {
        let Light::Directional { direction, diffuse, specular } = light;
        let l = space(-direction.as_dvec3().normalize()).normalize();
        let ndl = n.dot(l);
        color += diffuse.as_dvec3() * kd * ndl.max(0.0);
        if ndl > 0.0 {
            let r = 2.0 * ndl * n - l;
            color += specular.as_dvec3() * m.specular_color.as_dvec3() * r.dot(v).max(0.0).powf(m.shininess as f64);
        }
    }
    color
}

fn shade_hit(scene: &Scene, tris: &[Tri], hit: &Hit, origin: DVec3, dir: DVec3) -> DVec3 {
    let tri = &tris[hit.tri];
    let w = [1.0 - hit.b1 - hit.b2, hit.b1, hit.b2];
    let mix3 = |a: &[DVec3; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
    let normal = mix3(&tri.n);
    let uv = tri.uv[0] * w[0] + tri.uv[1] * w[1] + tri.uv[2] * w[2];
    let tangent = (tri.t[0] * w[0] + tri.t[1] * w[1] + tri.t[2] * w[2]).truncate().extend(tri.t[0].w);
    let point = origin + dir * hit.t;
    let eye = scene.camera.eye.as_dvec3();
    shade(scene, &scene.materials[tri.material], normal, tangent, uv, eye - point)
}

/// Renders `scene` at `width`×`height` with `spp` samples per pixel (rounded down to a
/// square number, at least 1), matching the GPU camera (same view, fov and aspect).
pub fn render(scene: &Scene, width: u32, height: u32, spp: u32) -> Result<ReferenceImage> {
    scene.validate()?;
    if width == 0 || height == 0 || width > 16384 || height > 16384 {
        return Err(Error::invalid("size", format!("{width}x{height}; allowed 1..=16384")));
    }
    let tris = world_triangles(scene);
    let bvh = bvh::Bvh::build(&tris);
    let cam = &scene.camera;
    let inv_view: DMat4 = cam.view().as_dmat4().inverse();
    let aspect = width as f64 / height as f64;
    let tan_half = (cam.fov_y as f64 / 2.0).tan();
    let grid = (spp.max(1) as f64).sqrt().floor().max(1.0) as u32;
    let origin = cam.eye.as_dvec3();
    let background = scene.background.as_dvec3();
    let mut linear = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let mut sum = DVec3::ZERO;
            for s in 0..grid * grid {
                let sx = x as f64 + (f64::from(s % grid) + 0.5) / grid as f64;
                let sy = y as f64 + (f64::from(s / grid) + 0.5) / grid as f64;
                let ndc = DVec2::new(2.0 * sx / width as f64 - 1.0, 1.0 - 2.0 * sy / height as f64);
                let view_dir = DVec3::new(ndc.x * tan_half * aspect, ndc.y * tan_half, -1.0);
                let dir = inv_view.transform_vector3(view_dir).normalize();
                sum += match bvh.intersect(&tris, origin, dir, cam.near as f64) {
                    Some(hit) => shade_hit(scene, &tris, &hit, origin, dir),
                    None => background,
                };
            }
            linear.push(sum / f64::from(grid * grid));
        }
    }
    let rgba8 = linear.iter().flat_map(|c| [encode_srgb8(c.x), encode_srgb8(c.y), encode_srgb8(c.z), 255]).collect();
    Ok(ReferenceImage { width, height, linear, rgba8 })
}
