//! The environment: a procedural sky (gradient, sun disc and glow over a gridded ground)
//! as a six-face cube map, with the cube-map face convention written out and implemented
//! both ways — direction from face and uv, and face and uv from direction.

use glam::{Vec2, Vec3};

use super::common::{smoothstep, srgb_texel, supersample};
use crate::Error;
use crate::scene::{ColorSpace, Texture};

/// Angular radius of [`sky_cube`]'s sun disc, radians (≈ 2.6°, five times the real sun, so
/// its reflection is easy to find).
pub const SUN_ANGULAR_RADIUS: f32 = 0.045;

/// Unit direction *toward* [`sky_cube`]'s sun: up, to the left and behind a camera on +Z
/// looking down −Z. A directional light matching the sky travels along its negation.
pub fn sky_sun_direction() -> Vec3 {
    Vec3::new(-0.4, 0.5, 0.75).normalize()
}

/// The unit direction through point (u, v) of cube-map face `face` (0..6 in Vulkan's
/// order +X, −X, +Y, −Y, +Z, −Z), u, v in [0, 1] with v = 0 at the face's top row.
///
/// This is the standard cube-map convention (Vulkan spec, "Cube Map Face Selection";
/// identical in OpenGL and D3D). With `sc = 2u − 1`, `tc = 2v − 1`:
///
/// | face | direction | u grows toward | v grows toward |
/// | --- | --- | --- | --- |
/// | +X | `( 1, −tc, −sc)` | −Z | −Y |
/// | −X | `(−1, −tc,  sc)` | +Z | −Y |
/// | +Y | `( sc,  1,  tc)` | +X | +Z |
/// | −Y | `( sc, −1, −tc)` | +X | −Z |
/// | +Z | `( sc, −tc,  1)` | +X | −Y |
/// | −Z | `(−sc, −tc, −1)` | −X | −Y |
///
/// Each side face is thus stored upright (v toward −Y) as seen from the cube's centre in a
/// *left-handed* view — the convention's RenderMan heritage — which is why, seen from
/// inside a right-handed world, the side faces look mirrored as images. Only sampling
/// matters: a renderer that samples `texture(cube, d)` with world direction `d` sees each
/// texel in the direction this function gives it. [`cube_face_uv`] is the inverse.
pub fn cube_face_direction(face: u32, u: f32, v: f32) -> Vec3 {
    let (sc, tc) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    // Sign flips only: through f64 and back, the values are the f32 ones exactly.
    face_direction(face, f64::from(sc), f64::from(tc)).as_vec3().normalize()
}

/// The table above, unnormalised: the direction whose face coordinates on `face` are
/// `(s_c, t_c)` with `m_a = 1` (beyond ±1 it points into a neighbouring face). The f64
/// reference's seamless cube filter reads it too.
pub fn face_direction(face: u32, sc: f64, tc: f64) -> glam::DVec3 {
    use glam::DVec3;
    match face {
        0 => DVec3::new(1.0, -tc, -sc),
        1 => DVec3::new(-1.0, -tc, sc),
        2 => DVec3::new(sc, 1.0, tc),
        3 => DVec3::new(sc, -1.0, -tc),
        4 => DVec3::new(sc, -tc, 1.0),
        _ => DVec3::new(-sc, -tc, -1.0),
    }
}

/// The face and (u, v) a cube-map lookup in direction `d` reads, by the spec's major-axis
/// rule (ties go to X, then Y); the inverse of [`cube_face_direction`].
pub fn cube_face_uv(d: Vec3) -> (u32, Vec2) {
    let a = d.abs();
    let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 { (0, -d.z, -d.y, a.x) } else { (1, d.z, -d.y, a.x) }
    } else if a.y >= a.z {
        if d.y >= 0.0 { (2, d.x, d.z, a.y) } else { (3, d.x, -d.z, a.y) }
    } else if d.z >= 0.0 {
        (4, d.x, -d.y, a.z)
    } else {
        (5, -d.x, -d.y, a.z)
    };
    let ma = ma.max(f32::MIN_POSITIVE);
    (face, Vec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)))
}

/// The linear radiance [`sky_cube`] stores for direction `d`: above the horizon a gradient
/// from a pale horizon to a deep-blue zenith with a warm glow around the sun and the sun's
/// disc; below it a sandy ground plane one unit down, ruled with a light one-unit grid that
/// fades, with the ground, into haze toward the horizon.
pub fn sky_radiance(d: Vec3) -> Vec3 {
    let d = d.normalize_or(Vec3::Y);
    let horizon = Vec3::new(0.62, 0.72, 0.85);
    if d.y >= 0.0 {
        let zenith = Vec3::new(0.06, 0.17, 0.48);
        let sky = horizon.lerp(zenith, d.y.powf(0.6));
        let angle = d.dot(sky_sun_direction()).clamp(-1.0, 1.0).acos();
        let glow = Vec3::new(1.0, 0.8, 0.55) * (0.45 * (-angle / 0.1).exp() + 0.12 * (-angle / 0.6).exp());
        let disc = 1.0 - smoothstep(SUN_ANGULAR_RADIUS * 0.8, SUN_ANGULAR_RADIUS, angle);
        (sky + glow).lerp(Vec3::new(1.0, 0.97, 0.9), disc)
    } else {
        let hit = d * (1.0 / -d.y);
        let distance = Vec2::new(hit.x, hit.z).length();
        let line = |c: f32| (c - c.round()).abs();
        let grid = 1.0 - smoothstep(0.02, 0.045, line(hit.x).min(line(hit.z)));
        let ground = Vec3::new(0.30, 0.25, 0.18).lerp(Vec3::new(0.80, 0.78, 0.72), grid * (-distance / 14.0).exp());
        ground.lerp(horizon * 0.8, 1.0 - (-distance / 30.0).exp())
    }
}

/// A procedural sky as a cube map (sRGB, `size × size` faces, ≤ 256 recommended): the
/// [`sky_radiance`] of each texel's direction ([`cube_face_direction`] gives the face
/// layout), averaged over 2 × 2 samples per texel. Faces in Vulkan's order +X, −X, +Y, −Y,
/// +Z, −Z, each with v = 0 at its top row.
pub fn sky_cube(size: u32) -> crate::Result<Texture> {
    if size == 0 || size > 2048 {
        return Err(Error::invalid("cube map", format!("sky face size {size} must be in 1..=2048")));
    }
    let n = size as f32;
    let face = |f: u32| {
        let texels = supersample(size, size, 2, |x, y| sky_radiance(cube_face_direction(f, x / n, y / n)).extend(1.0));
        let rgba = texels.iter().flat_map(|c| srgb_texel(c.truncate())).collect();
        Texture::new(
            format!("sky {}", ["+X", "-X", "+Y", "-Y", "+Z", "-Z"][f as usize]),
            size,
            size,
            rgba,
            ColorSpace::Srgb,
        )
    };
    Texture::cube("sky", [face(0)?, face(1)?, face(2)?, face(3)?, face(4)?, face(5)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sky_cube_is_a_six_layer_cube_with_sky_above_and_ground_below() {
        let sky = sky_cube(32).unwrap();
        assert_eq!((sky.layers, sky.width, sky.height), (6, 32, 32));
        assert!(sky.is_cube());
        assert_eq!(sky.color_space, ColorSpace::Srgb);
        assert_eq!(sky.rgba8.len(), 6 * 32 * 32 * 4);
        let face_texel = |face: usize, x: usize, y: usize| {
            let i = ((face * 32 + y) * 32 + x) * 4;
            [sky.rgba8[i], sky.rgba8[i + 1], sky.rgba8[i + 2]]
        };
        let zenith = face_texel(2, 16, 16);
        assert!(zenith[2] > zenith[0] + 60, "the +Y face is blue sky: {zenith:?}");
        let nadir = face_texel(3, 8, 8);
        assert!(nadir[0] > nadir[2], "the -Y face is warm ground: {nadir:?}");
        // Side faces: sky in the top rows (v = 0 is the top), ground in the bottom rows.
        for face in [0, 1, 4, 5] {
            let (top, bottom) = (face_texel(face, 16, 2), face_texel(face, 16, 29));
            assert!(top[2] > top[0] && bottom[0] > bottom[2], "face {face}: top {top:?}, bottom {bottom:?}");
        }
        assert!(sky_cube(0).is_err());
    }

    #[test]
    fn sky_shows_the_sun_where_sky_sun_direction_points() {
        let sun = sky_radiance(sky_sun_direction());
        assert!(sun.min_element() > 0.85, "sun disc {sun}");
        let away = sky_radiance(Vec3::new(0.4, 0.5, -0.75));
        assert!(away.x < 0.6, "sky away from the sun {away}");
        assert!(sky_sun_direction().y > 0.0 && (sky_sun_direction().length() - 1.0).abs() < 1e-6);
        let sky = sky_cube(64).unwrap();
        let (face, uv) = cube_face_uv(sky_sun_direction());
        let (x, y) = ((uv.x * 64.0) as usize, (uv.y * 64.0) as usize);
        let i = ((face as usize * 64 + y) * 64 + x) * 4;
        assert!(sky.rgba8[i..i + 3].iter().all(|&b| b > 230), "sun texel {:?}", &sky.rgba8[i..i + 3]);
    }

    #[test]
    fn cube_faces_follow_the_standard_orientation() {
        let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
        // (u grows toward, v grows toward), as documented.
        let growth = [
            (Vec3::NEG_Z, Vec3::NEG_Y),
            (Vec3::Z, Vec3::NEG_Y),
            (Vec3::X, Vec3::Z),
            (Vec3::X, Vec3::NEG_Z),
            (Vec3::X, Vec3::NEG_Y),
            (Vec3::NEG_X, Vec3::NEG_Y),
        ];
        for face in 0..6u32 {
            let f = face as usize;
            assert!(cube_face_direction(face, 0.5, 0.5).abs_diff_eq(axes[f], 1e-6));
            let du = cube_face_direction(face, 0.6, 0.5) - cube_face_direction(face, 0.4, 0.5);
            let dv = cube_face_direction(face, 0.5, 0.6) - cube_face_direction(face, 0.5, 0.4);
            assert!(du.normalize().dot(growth[f].0) > 0.99, "face {face}: u grows along {du}");
            assert!(dv.normalize().dot(growth[f].1) > 0.99, "face {face}: v grows along {dv}");
        }
        for i in 0..40 {
            for j in 0..40 {
                let (u, v) = ((i as f32 + 0.5) / 40.0, (j as f32 + 0.5) / 40.0);
                for face in 0..6 {
                    let (back, uv) = cube_face_uv(cube_face_direction(face, u, v));
                    assert_eq!(back, face);
                    assert!(uv.abs_diff_eq(Vec2::new(u, v), 1e-5), "face {face} ({u}, {v}) -> {uv}");
                }
            }
        }
    }
}
