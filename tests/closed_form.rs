//! Closed-form checks of both normal-mapping paths — the ported lecture shader
//! (`lecture_bump.vert/.frag`, lighting in tangent space) and the general path (`main.frag`,
//! lighting in world space): a quad with a constant normal-map texel is shaded, at every
//! pixel, with the value the equation gives on the CPU for the decoded texel — computed here
//! from first principles (ray–plane intersection, world-space vectors), not by lamina's own
//! reference renderer.

mod common;

use std::sync::Arc;

use glam::{DVec3, Mat4, Vec2, Vec3};
use lamina::metrics::encode_srgb8;
use lamina::scene::{Camera, ColorSpace, Light, MapKind, Material, Mesh, Object, Scene, Texture, shapes};
use lamina::{RenderOptions, Shading};

/// The two paths every check runs.
const PATHS: [Shading; 2] = [Shading::Lecture, Shading::Specialized];

const W: u32 = 96;
const H: u32 = 72;
const EYE: DVec3 = DVec3::new(0.0, 0.0, 3.0);
const FOV: f64 = std::f64::consts::FRAC_PI_4;

struct Setup {
    texel: [u8; 4],
    light: Vec3,
    kd: Vec3,
    ks: Vec3,
    ka: Vec3,
    shininess: f32,
    ambient: Vec3,
}

impl Setup {
    fn material(&self) -> Material {
        Material {
            diffuse_color: self.kd,
            specular_color: self.ks,
            ambient_color: self.ka,
            shininess: self.shininess,
            ..Material::named("constant normal")
        }
        .with_map(MapKind::Normal, Arc::new(Texture::solid("constant texel", self.texel, ColorSpace::Linear)))
    }

    fn scene(&self, mesh: Mesh) -> Scene {
        Scene {
            name: "closed-form quad".into(),
            camera: Camera { eye: EYE, target: DVec3::ZERO, up: Vec3::Y, fov_y: FOV as f32, near: 0.1 },
            lights: vec![Light::Directional {
                direction: self.light,
                diffuse: Vec3::new(0.9, 0.8, 0.7),
                specular: Vec3::ONE,
                shadow: None,
            }],
            ambient_light: self.ambient,
            background: Vec3::ZERO,
            materials: vec![self.material()],
            objects: vec![Object::new(Arc::new(mesh), 0, Mat4::IDENTITY)],
            environment: None,
            sky: false,
            anisotropy: 1,
            lod_bias: lamina::scene::DEFAULT_LOD_BIAS,
            pack_maps: true,
            srgb_storage: Default::default(),
            texel_aa: true,
            warnings: Vec::new(),
        }
    }

    /// The equation at world point `p` with world-space unit normal `n`.
    fn expected(&self, p: DVec3, n: DVec3) -> DVec3 {
        let l = -self.light.as_dvec3().normalize();
        let v = (EYE - p).normalize();
        let ndl = n.dot(l);
        let mut c = self.ambient.as_dvec3() * self.ka.as_dvec3();
        c += DVec3::new(0.9, 0.8, 0.7) * self.kd.as_dvec3() * ndl.max(0.0);
        if ndl > 0.0 {
            let r = 2.0 * ndl * n - l;
            c += self.ks.as_dvec3() * r.dot(v).max(0.0).powf(self.shininess as f64);
        }
        c
    }
}

/// n = normalize(2·texel/255 − 1), the lecture's decode of a UNORM texel.
fn decode(texel: [u8; 4]) -> DVec3 {
    (DVec3::new(texel[0] as f64, texel[1] as f64, texel[2] as f64) / 255.0 * 2.0 - DVec3::ONE).normalize()
}

/// The world point on the z = 0 plane seen through the centre of pixel (x, y).
fn hit(x: u32, y: u32) -> DVec3 {
    let t = (FOV / 2.0).tan();
    let ndc_x = 2.0 * (x as f64 + 0.5) / W as f64 - 1.0;
    let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / H as f64;
    let dir = DVec3::new(ndc_x * t * W as f64 / H as f64, ndc_y * t, -1.0);
    EYE + dir * (EYE.z / -dir.z)
}

/// Pixels whose centre sees the quad's interior (0.05 units away from its edges).
fn interior(half: f64) -> impl Iterator<Item = (u32, u32, DVec3)> {
    (0..H)
        .flat_map(move |y| (0..W).map(move |x| (x, y, hit(x, y))))
        .filter(move |(_, _, p)| p.x.abs() < half - 0.05 && p.y.abs() < half - 0.05)
}

fn srgb8(c: DVec3) -> [u8; 3] {
    [encode_srgb8(c.x), encode_srgb8(c.y), encode_srgb8(c.z)]
}

fn max_channel_error(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0)
}

/// Renders the quad with `setup` and checks every interior pixel against the closed form for
/// world normal `n_world`. Also proves the test can fail: `wrong` (a plausible bug's
/// normal) must differ from the right answer by more than the tolerance somewhere.
fn check(test: &str, setup: &Setup, n_world: DVec3, wrong: &[(&str, DVec3)]) {
    let Some(mut r) = common::renderer(test) else { return };
    let mesh = shapes::quad("quad", 2.0, 2.0, Vec2::ONE).with_tangents().unwrap();
    let scene = setup.scene(mesh);
    for shading in PATHS {
        let frame = common::render_checked_with(&mut r, &scene, &RenderOptions::new(W, H).shading(shading));
        assert!(frame.stats.variants.iter().all(|v| v.contains("+normal")), "{:?}", frame.stats.variants);
        let mut checked = 0;
        for (x, y, p) in interior(1.0) {
            let want = srgb8(setup.expected(p, n_world));
            let got = common::pixel(&frame, x, y);
            let e = max_channel_error(want, got);
            assert!(e <= 1, "{test} ({shading:?}): pixel ({x},{y}) is {got:?}, the equation gives {want:?}");
            checked += 1;
        }
        assert!(checked > (W * H / 3) as usize, "only {checked} pixels checked");
    }
    for (bug, n) in wrong {
        let caught = interior(1.0)
            .any(|(_, _, p)| max_channel_error(srgb8(setup.expected(p, n_world)), srgb8(setup.expected(p, *n))) > 1);
        assert!(caught, "{test}: the test could not tell {bug} from the right answer");
    }
}

#[test]
fn head_on_constant_normal_texel_matches_the_equation() {
    let setup = Setup {
        texel: [128, 128, 255, 255],
        light: Vec3::new(0.0, 0.0, -1.0),
        kd: Vec3::new(0.6, 0.5, 0.4),
        ks: Vec3::splat(0.5),
        ka: Vec3::new(0.6, 0.5, 0.4),
        shininess: 16.0,
        ambient: Vec3::splat(0.1),
    };
    // Tangent frame of the quad: T = +x (u grows to the right), B = +y (image-up), N = +z.
    check("head_on", &setup, decode(setup.texel), &[("no specular term", DVec3::new(0.0, 0.0, -1.0))]);
}

#[test]
fn tilted_constant_normal_matches_the_closed_form() {
    let setup = Setup {
        texel: [200, 80, 215, 255],
        light: Vec3::new(0.35, 0.45, -0.8),
        kd: Vec3::new(0.7, 0.6, 0.5),
        ks: Vec3::splat(0.4),
        ka: Vec3::splat(0.5),
        shininess: 12.0,
        ambient: Vec3::splat(0.05),
    };
    let n = decode(setup.texel);
    let srgb = |c: u8| lamina::metrics::srgb_to_linear(c as f64 / 255.0);
    let srgb_decoded =
        (DVec3::new(srgb(setup.texel[0]), srgb(setup.texel[1]), srgb(setup.texel[2])) * 2.0 - DVec3::ONE).normalize();
    check(
        "tilted",
        &setup,
        n,
        &[
            ("a flipped bitangent (handedness ignored)", DVec3::new(n.x, -n.y, n.z)),
            ("a flipped tangent", DVec3::new(-n.x, n.y, n.z)),
            ("an sRGB-decoded normal map", srgb_decoded),
            ("no normal map", DVec3::Z),
        ],
    );
}

/// A 4 × 2 quad whose right half mirrors U (u: 0 → 1 → 0 across), sharing the middle column
/// of vertices: MikkTSpace must give the right half T = −x with handedness −1, and the split
/// at the seam must keep the halves' tangents apart.
fn mirrored_quad() -> Mesh {
    let xs = [-2.0f32, 0.0, 2.0];
    let us = [0.0f32, 1.0, 0.0];
    let mut m = Mesh { name: "mirrored quad".into(), ..Default::default() };
    for (y, v) in [(1.0f32, 0.0f32), (-1.0, 1.0)] {
        for (x, u) in xs.iter().zip(us) {
            m.positions.push(Vec3::new(*x, y, 0.0));
            m.normals.push(Vec3::Z);
            m.uvs.push(Vec2::new(u, v));
        }
    }
    // Vertices: 0 1 2 (top), 3 4 5 (bottom); CCW seen from +z.
    m.indices = vec![0, 3, 4, 0, 4, 1, 1, 4, 5, 1, 5, 2];
    m
}

#[test]
fn mirrored_uvs_give_mirror_symmetric_lighting() {
    let Some(mut r) = common::renderer("mirrored") else { return };
    let setup = Setup {
        texel: [190, 175, 220, 255],
        light: Vec3::new(0.0, -0.5, -1.0),
        kd: Vec3::splat(0.7),
        ks: Vec3::splat(0.5),
        ka: Vec3::splat(0.5),
        shininess: 6.0,
        ambient: Vec3::splat(0.05),
    };
    let mut scene = setup.scene(mirrored_quad().with_tangents().unwrap());
    scene.camera.eye = DVec3::new(0.0, 0.0, 3.0);
    for shading in PATHS {
        let frame = common::render_checked_with(&mut r, &scene, &RenderOptions::new(128, 64).shading(shading));
        assert_mirror_symmetric(&frame);
    }
}

fn assert_mirror_symmetric(frame: &lamina::Frame) {
    let mut lit = 0;
    for y in 0..64 {
        for x in 0..64 {
            let (a, b) = (common::pixel(frame, x, y), common::pixel(frame, 127 - x, y));
            assert!(max_channel_error(a, b) <= 1, "pixel ({x},{y}) = {a:?} but its mirror = {b:?}");
            lit += (a != [0, 0, 0]) as u32;
        }
    }
    assert!(lit > 64 * 64 / 3, "the quad covers too little of the image ({lit} px)");
    // The two halves must not simply be flat: the tilt is visible as a left/right difference
    // within each half's highlight, so symmetric output is not trivially uniform.
    let row = 32;
    let distinct: std::collections::BTreeSet<[u8; 3]> = (8..56).map(|x| common::pixel(frame, x, row)).collect();
    assert!(distinct.len() > 4, "left half row is nearly uniform: {distinct:?}");
}
