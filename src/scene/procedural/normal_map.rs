//! From height fields to normal maps: the tangent-space normal map by central differences
//! (see the module docs of [`super`]), its RGBA8 encoding and decoding, a grayscale view of
//! the height itself, and the object-space normal map of a height on the uv sphere through
//! that sphere's analytic tangent frame.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::common::{check_height_field, unorm8};
use crate::Error;
use crate::scene::{ColorSpace, NormalEncoding, Texture};

/// A grayscale view of a height field (`h` in [0, 1], clamped), linear — for inspection
/// and for renderers that want the height itself (parallax).
pub fn height_texture(name: &str, h: &[f32], width: u32, height: u32) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    let rgba = h.iter().flat_map(|&v| {
        let g = unorm8(v);
        [g, g, g, 255]
    });
    Texture::new(name, width, height, rgba.collect(), ColorSpace::Linear)
}

/// The tangent-space normal map of height field `h` (see the module docs), linear.
///
/// `strength` multiplies the per-texel slopes: with heights in [0, 1], a bevel rising over
/// 15 texels has slope ≈ 0.07, and `strength = 5` tilts it by ≈ 19°. Differences wrap
/// around, so a tileable height gives a tileable normal map.
pub fn normal_map_from_height(name: &str, h: &[f32], width: u32, height: u32, strength: f32) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    if !strength.is_finite() {
        let msg = format!("`{name}`: normal strength {strength} is not finite");
        return Err(Error::invalid("normal map", msg));
    }
    let rgba = tangent_normals(h, width, height, strength).into_iter().flat_map(encode_normal).collect();
    // Prepared for specular anti-aliasing (on by default), so the materials sharing it share it.
    Ok(Texture::new(name, width, height, rgba, ColorSpace::Linear)?.with_normal_spread(NormalEncoding::Xyz))
}

/// The unit tangent-space normals of a (checked) height field, row-major: central
/// differences that wrap around the edges, scaled by `strength`.
fn tangent_normals(h: &[f32], width: u32, height: u32, strength: f32) -> Vec<Vec3> {
    let (w, rows) = (width as i64, height as i64);
    let at = |x: i64, y: i64| h[(y.rem_euclid(rows) * w + x.rem_euclid(w)) as usize];
    let mut normals = Vec::with_capacity(h.len());
    for y in 0..rows {
        for x in 0..w {
            let dh_dx = (at(x + 1, y) - at(x - 1, y)) * 0.5;
            let dh_dy_up = -(at(x, y + 1) - at(x, y - 1)) * 0.5;
            normals.push(Vec3::new(-strength * dh_dx, -strength * dh_dy_up, 1.0).normalize());
        }
    }
    normals
}

/// Encodes a unit tangent-space normal as an RGBA8 texel: `round((n · 0.5 + 0.5) · 255)`,
/// alpha 255.
pub fn encode_normal(n: Vec3) -> [u8; 4] {
    let e = (n * 0.5 + 0.5) * 255.0;
    let byte = |v: f32| v.round().clamp(0.0, 255.0) as u8;
    [byte(e.x), byte(e.y), byte(e.z), 255]
}

/// Decodes a normal-map texel as the renderer does: `n = 2 · texel / 255 − 1` (not
/// renormalised; quantisation leaves it within ≈ 0.4 % of unit length).
pub fn decode_normal(texel: [u8; 4]) -> Vec3 {
    Vec3::new(texel[0] as f32, texel[1] as f32, texel[2] as f32) * (2.0 / 255.0) - 1.0
}

/// The **object-space** normal map of height field `h` on a
/// [`crate::scene::shapes::uv_sphere`] (UNORM; 2:1 images suit the sphere's uv layout).
///
/// Each texel's tangent-space normal is computed exactly as [`normal_map_from_height`] does,
/// then rotated into the sphere's analytic tangent frame at that texel's uv — T eastward
/// (along increasing u), B northward (image-up), N radially out — and stored as an object
/// direction. That is the frame MikkTSpace produces on the sphere (up to its per-vertex
/// interpolation), so this map lights the sphere like the tangent-space map of the same
/// height, without needing tangents. It is only valid on that sphere layout, unrotated in
/// object space.
pub fn sphere_object_normal_map(
    name: &str,
    h: &[f32],
    width: u32,
    height: u32,
    strength: f32,
) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    if !strength.is_finite() {
        let msg = format!("`{name}`: normal strength {strength} is not finite");
        return Err(Error::invalid("normal map", msg));
    }
    let normals = tangent_normals(h, width, height, strength);
    let mut rgba = Vec::with_capacity(normals.len() * 4);
    for (i, ts) in normals.iter().enumerate() {
        let (x, y) = (i % width as usize, i / width as usize);
        let [t, b, n] = sphere_frame((x as f32 + 0.5) / width as f32, (y as f32 + 0.5) / height as f32);
        rgba.extend(encode_normal((ts.x * t + ts.y * b + ts.z * n).normalize()));
    }
    Ok(Texture::new(name, width, height, rgba, ColorSpace::Linear)?.with_normal_spread(NormalEncoding::Xyz))
}

/// The analytic tangent frame `[T, B, N]` of [`crate::scene::shapes::uv_sphere`] at uv
/// (u, v): longitude φ = 2πu from −Z, polar angle θ = πv from +Y; `B = N × T` points toward
/// decreasing v.
pub fn sphere_frame(u: f32, v: f32) -> [Vec3; 3] {
    let (st, ct) = (PI * v).sin_cos();
    let (sp, cp) = (TAU * u).sin_cos();
    let n = Vec3::new(-st * sp, ct, -st * cp);
    let t = Vec3::new(-cp, 0.0, sp);
    let b = Vec3::new(ct * sp, st, ct * cp);
    [t, b, n]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::dimple_height;

    fn normals(tex: &Texture) -> impl Iterator<Item = (i64, i64, Vec3)> + '_ {
        let (w, h) = (tex.width as i64, tex.height as i64);
        (0..h).flat_map(move |y| (0..w).map(move |x| (x, y, decode_normal(tex.texel(x, y)))))
    }

    #[test]
    fn ramp_to_the_right_tilts_normal_left() {
        let (w, h) = (16, 8);
        let ramp: Vec<f32> = (0..w * h).map(|i| (i % w) as f32 / w as f32).collect();
        let tex = normal_map_from_height("ramp", &ramp, w, h, 4.0).unwrap();
        for (x, _, n) in normals(&tex).filter(|&(x, _, _)| x > 0 && x < w as i64 - 1) {
            assert!(n.x < -0.1, "column {x}: n = {n}");
            assert_eq!(tex.texel(x, 0)[1], 128, "column {x}: n = {n}, expected n.y = 0");
        }
    }

    #[test]
    fn ramp_toward_image_up_tilts_normal_down() {
        let (w, h) = (8, 16);
        let ramp: Vec<f32> = (0..w * h).map(|i| (h - 1 - i / w) as f32 / h as f32).collect();
        let tex = normal_map_from_height("ramp", &ramp, w, h, 4.0).unwrap();
        for (_, y, n) in normals(&tex).filter(|&(_, y, _)| y > 0 && y < h as i64 - 1) {
            assert!(n.y < -0.1, "row {y}: n = {n}");
            assert_eq!(tex.texel(0, y)[0], 128, "row {y}: n = {n}, expected n.x = 0");
        }
    }

    #[test]
    fn constant_height_is_the_flat_texel() {
        let tex = normal_map_from_height("flat", &[0.3; 12], 4, 3, 10.0).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Linear);
        assert!(tex.rgba8.chunks(4).all(|t| t == [128, 128, 255, 255]));
        assert_eq!(encode_normal(Vec3::Z), [128, 128, 255, 255]);
    }

    #[test]
    fn normal_map_wraps_around() {
        let (w, h) = (64u32, 32u32);
        let field = dimple_height(w, h);
        let tex = normal_map_from_height("d", &field, w, h, 5.0).unwrap();
        // Rolling the height by (dx, dy) must roll the normal map exactly: the edges use
        // the opposite side's texels, as every interior texel uses its neighbours.
        let (dx, dy) = (5i64, 3i64);
        let rolled: Vec<f32> = (0..h as i64)
            .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
            .map(|(x, y)| {
                let (sx, sy) = ((x - dx).rem_euclid(w as i64), (y - dy).rem_euclid(h as i64));
                field[(sy * w as i64 + sx) as usize]
            })
            .collect();
        let tex_rolled = normal_map_from_height("r", &rolled, w, h, 5.0).unwrap();
        for (x, y, _) in normals(&tex) {
            assert_eq!(tex.texel(x, y), tex_rolled.texel(x + dx, y + dy), "texel ({x}, {y})");
        }
    }

    #[test]
    fn grayscale_and_size_checks() {
        let tex = height_texture("h", &[0.0, 0.5, 1.0, 2.0], 2, 2).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Linear);
        assert_eq!(tex.texel(1, 0), [128, 128, 128, 255]);
        assert_eq!(tex.texel(1, 1), [255, 255, 255, 255], "clamped");
        assert!(height_texture("h", &[0.0; 3], 2, 2).is_err());
        assert!(normal_map_from_height("h", &[], 0, 0, 1.0).is_err());
        assert!(normal_map_from_height("h", &[f32::NAN; 4], 2, 2, 1.0).is_err());
        assert!(normal_map_from_height("h", &[0.0; 4], 2, 2, f32::INFINITY).is_err());
    }

    #[test]
    fn object_space_map_matches_the_tangent_space_map_through_the_sphere_frame() {
        let (w, h) = (64u32, 32u32);
        let field = dimple_height(w, h);
        let tangent = normal_map_from_height("t", &field, w, h, 4.0).unwrap();
        let object = sphere_object_normal_map("o", &field, w, h, 4.0).unwrap();
        assert_eq!(object.color_space, ColorSpace::Linear);
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let [t, b, n] = sphere_frame((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let ts = decode_normal(tangent.texel(x, y));
                let expected = (ts.x * t + ts.y * b + ts.z * n).normalize();
                let got = decode_normal(object.texel(x, y));
                assert!(got.abs_diff_eq(expected, 0.02), "texel ({x}, {y}): {got} vs {expected}");
            }
        }
        // A flat height gives the radial direction.
        let flat = sphere_object_normal_map("f", &[0.5; 8 * 4], 8, 4, 4.0).unwrap();
        let [_, _, n] = sphere_frame(0.5 / 8.0, 1.5 / 4.0);
        assert!(decode_normal(flat.texel(0, 1)).abs_diff_eq(n, 0.01));
        assert!(sphere_object_normal_map("f", &[0.5; 3], 2, 2, 1.0).is_err());
    }

    #[test]
    fn sphere_frame_is_the_mikktspace_frame_of_uv_sphere() {
        let mesh = crate::scene::shapes::uv_sphere("s", 1.0, 32, 16).with_tangents().unwrap();
        for i in 0..mesh.positions.len() {
            let uv = mesh.uvs[i];
            if uv.y < 0.1 || uv.y > 0.9 {
                continue; // pole fans: MikkTSpace averages over the fan
            }
            let [t, b, n] = sphere_frame(uv.x, uv.y);
            let tan = mesh.tangents[i];
            assert!(n.abs_diff_eq(mesh.normals[i], 1e-4), "vertex {i}: normal");
            assert!(tan.truncate().dot(t) > 0.99, "vertex {i} at {uv}: tangent {tan} vs {t}");
            assert_eq!(tan.w, 1.0);
            assert!(n.cross(t).abs_diff_eq(b, 1e-5));
        }
    }
}
