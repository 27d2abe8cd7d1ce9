//! Closed-form and equivalence checks of the material system: each map does what the
//! equation says, and two ways of expressing the same surface give the same image.

mod common;

use std::sync::Arc;

use glam::{Mat4, Quat, Vec2, Vec3};
use lamina::metrics::{encode_srgb8, srgb_to_linear};
use lamina::scene::{
    Camera, ColorSpace, Filter, Light, MapKind, Material, Mesh, Object, Scene, SpecularModel, Texture, TextureMap,
    UvTransform, Wrap, procedural, shapes,
};
use lamina::{Frame, RenderOptions, Renderer, Shading};

const W: u32 = 96;
const H: u32 = 72;

fn scene(material: Material, mesh: Mesh, lights: Vec<Light>) -> Scene {
    Scene {
        name: "material test".into(),
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 3.0).as_dvec3(),
            target: Vec3::ZERO.as_dvec3(),
            up: Vec3::Y,
            fov_y: 0.8,
            near: 0.1,
        },
        lights,
        ambient_light: Vec3::splat(0.1),
        background: Vec3::ZERO,
        materials: vec![material],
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

fn sun(direction: Vec3) -> Light {
    Light::Directional { direction, diffuse: Vec3::new(0.9, 0.85, 0.8), specular: Vec3::ONE, shadow: None }
}

fn quad() -> Mesh {
    shapes::quad("quad", 2.0, 2.0, Vec2::ONE).with_tangents().unwrap()
}

fn render(r: &mut Renderer, s: &Scene) -> Frame {
    common::render_checked(r, s, W, H)
}

fn max_diff(a: &Frame, b: &Frame) -> u8 {
    a.rgba8.iter().zip(&b.rgba8).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

fn solid(texel: [u8; 4], cs: ColorSpace) -> Arc<Texture> {
    Arc::new(Texture::solid("solid", texel, cs))
}

#[test]
fn emission_only_material_renders_k_e_whatever_the_lights_and_normals() {
    let Some(mut r) = common::renderer("emission") else { return };
    let texel = [200, 90, 30, 255];
    let ke = Vec3::new(0.8, 1.0, 0.5);
    let base = Material {
        diffuse_color: Vec3::ZERO,
        ambient_color: Vec3::ZERO,
        specular_color: Vec3::ZERO,
        emission_color: ke,
        ..Material::named("glow")
    }
    .with_map(MapKind::Emission, solid(texel, ColorSpace::Srgb));
    let tilted = base.clone().with_map(MapKind::Normal, solid([220, 60, 200, 255], ColorSpace::Linear));
    let want: Vec<u8> = (0..3).map(|c| encode_srgb8(ke[c] as f64 * srgb_to_linear(texel[c] as f64 / 255.0))).collect();
    for (m, lights) in [
        (base.clone(), vec![sun(Vec3::NEG_Z)]),
        (tilted, vec![sun(Vec3::new(0.5, -0.3, -1.0)), sun(Vec3::new(-1.0, 0.0, -0.2))]),
        (base, vec![]),
    ] {
        let f = render(&mut r, &scene(m, quad(), lights));
        let centre = common::pixel(&f, W / 2, H / 2);
        for c in 0..3 {
            assert!(centre[c].abs_diff(want[c]) <= 1, "emission pixel {centre:?}, want {want:?}");
        }
    }
}

/// The benchmark floor (`Shading::Floor`: floor.vert passes the uv alone, floor.frag writes
/// the diffuse texel unlit) shows each half of a two-texel map as it is, and without a diffuse
/// map the diffuse colour, whatever the lights.
#[test]
fn the_floor_shows_the_diffuse_texel_unlit() {
    let Some(mut r) = common::renderer("floor") else { return };
    let (a, b) = ([200u8, 90, 30, 255], [20, 140, 230, 255]);
    let halves = Arc::new(Texture::new("halves", 2, 1, [a, b].concat(), ColorSpace::Srgb).unwrap());
    let mut m = Material { diffuse_color: Vec3::ONE, ..Material::named("floor") };
    m.set_map(MapKind::Diffuse, Some(TextureMap::new(halves).filter(Filter::Nearest)));
    let opts = RenderOptions { shading: Shading::Floor, ..RenderOptions::new(W, H) };
    let f = common::render_checked_with(&mut r, &scene(m, quad(), vec![sun(Vec3::new(0.3, -0.5, -1.0))]), &opts);
    assert!(f.stats.variants.iter().all(|v| v.starts_with("floor+diffuse")), "{:?}", f.stats.variants);
    for (x, want) in [(W / 2 - 8, a), (W / 2 + 8, b)] {
        let got = common::pixel(&f, x, H / 2);
        assert!((0..3).all(|c| got[c].abs_diff(want[c]) <= 1), "pixel {x}: {got:?}, want {want:?}");
    }
    let plain = Material { diffuse_color: Vec3::new(0.2, 0.5, 0.8), ..Material::named("plain") };
    let f = common::render_checked_with(&mut r, &scene(plain, quad(), vec![]), &opts);
    let want: Vec<u8> = [0.2, 0.5, 0.8].iter().map(|&c| encode_srgb8(c)).collect();
    let got = common::pixel(&f, W / 2, H / 2);
    assert!((0..3).all(|c| got[c].abs_diff(want[c]) <= 1), "{got:?}, want {want:?}");
}

/// Every sRGB code, read through each storage of colour maps (`SrgbStorage`): a 16×16 map of
/// all 256 codes, one texel a code, on the unlit floor shader, whose float output is the
/// sampled value itself. Stored as 16-bit linear, every code reads within a 16-bit step of
/// the exact decode; stored as 8-bit sRGB, within the sampler's own decode (on llvmpipe a
/// fitted cubic, a third of an 8-bit step off: the storage is what the test tells apart).
#[test]
fn every_srgb_code_decodes_in_both_storages() {
    use lamina::scene::SrgbStorage;
    let Some(mut r) = common::renderer("srgb_storage") else { return };
    let codes: Vec<u8> = (0..=255u8).flat_map(|c| [c, 255 - c, c / 2 + 64, 255]).collect();
    let all = Arc::new(Texture::new("every code", 16, 16, codes.clone(), ColorSpace::Srgb).unwrap());
    let mut m = Material { diffuse_color: Vec3::ONE, ..Material::named("codes") };
    m.set_map(MapKind::Diffuse, Some(TextureMap::new(all).filter(Filter::Nearest)));
    let opts = RenderOptions { shading: Shading::Floor, ..RenderOptions::new(W, H).float_output(true) };
    // The quad spans ±1 at z = 0, seen from z = 3 with a vertical field of view of 0.8: the
    // pixel nearest the centre of texel (i, j), u to the right and v down.
    let half_h = 3.0 * 0.4f64.tan();
    let half_w = half_h * f64::from(W) / f64::from(H);
    let px = |world: f64, half: f64, n: u32| (((world / half + 1.0) / 2.0) * f64::from(n) - 0.5).round() as u32;
    let cpu = r.device_info().is_cpu();
    let mut worst = Vec::new();
    for storage in [SrgbStorage::Srgb8, SrgbStorage::Linear16, SrgbStorage::Auto] {
        let mut s = scene(m.clone(), quad(), vec![]);
        s.srgb_storage = storage;
        let f = common::render_checked_with(&mut r, &s, &opts);
        assert_eq!(f.stats.srgb_storage, storage.resolve(cpu).name());
        assert_eq!(f.linear.len(), (4 * W * H) as usize, "the float output is read back");
        let mut max_err = 0.0f64;
        for t in 0..256u32 {
            let (i, j) = (t % 16, t / 16);
            let (x, y) =
                (px(-1.0 + (f64::from(i) + 0.5) / 8.0, half_w, W), px(-1.0 + (f64::from(j) + 0.5) / 8.0, half_h, H));
            for c in 0..3 {
                let code = codes[4 * t as usize + c];
                let exact = srgb_to_linear(f64::from(code) / 255.0);
                let got = f64::from(f.linear[((y * W + x) * 4) as usize + c]);
                max_err = max_err.max((got - exact).abs());
                let step = srgb_to_linear((f64::from(code) + 0.5).min(255.0) / 255.0)
                    - srgb_to_linear((f64::from(code) - 0.5).max(0.0) / 255.0);
                assert!(
                    (got - exact).abs() <= 0.5 * step,
                    "{storage:?}: code {code} (texel {t}, channel {c}) reads {got}, exact {exact}"
                );
            }
        }
        worst.push(max_err);
    }
    assert!(worst[1] <= 0.5 / 65535.0 + 1e-6, "16-bit linear storage: {} off the exact decode", worst[1]);
    assert_eq!(worst[2], worst[usize::from(cpu)], "auto is the device's storage");
    if cpu {
        // llvmpipe's own decode of 8-bit sRGB is measurably coarser: what 16 bits remove.
        assert!(worst[0] > 10.0 * worst[1], "8-bit sRGB {} vs 16-bit linear {}", worst[0], worst[1]);
    }
}

/// A UV sphere of 256 segments walks its meridians ring by ring, 257 vertices apart, and
/// thrashes llvmpipe's vertex cache (indices 256 apart share an entry): on a CPU device it is
/// uploaded with its vertices renumbered, the triangles and their order unchanged. Against the
/// `match` reference, which traces the mesh as the scene holds it, the image is the same
/// surface to the GPU's precision; a renumbering that moved an attribute without its vertex,
/// or an index without its vertex, would tear the checker and the highlight apart.
#[test]
fn renumbered_vertices_draw_the_same_surface() {
    use lamina::reference::{Mode, render_mode};
    let Some(mut r) = common::renderer("vertex_order") else { return };
    let texels: Vec<u8> =
        (0..64).flat_map(|i| if (i % 8 + i / 8) % 2 == 0 { [230, 40, 20, 255] } else { [20, 60, 200, 255] }).collect();
    let checker = Arc::new(Texture::new("checker", 8, 8, texels, ColorSpace::Srgb).unwrap());
    let mut m = Material { specular_color: Vec3::splat(0.5), shininess: 16.0, ..Material::named("checker") };
    m.set_map(MapKind::Diffuse, Some(TextureMap::new(checker).filter(Filter::Nearest)));
    let sphere = shapes::uv_sphere("sphere", 1.0, 256, 24);
    let s = scene(m, sphere, vec![sun(Vec3::new(0.3, -0.4, -1.0))]);
    let (w, h) = (128, 96);
    let gpu = common::render_checked(&mut r, &s, w, h);
    let cpu = r.device_info().is_cpu();
    assert_eq!(gpu.stats.meshes_renumbered, u32::from(cpu));
    let matched = render_mode(&s, w, h, Mode::Match, 1).unwrap();
    let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
    // Measured 75.1 dB, FLIP 0.0005; with the streams left unpermuted, 12.0 dB.
    assert!(c.psnr_db >= 60.0 && c.flip_mean <= 0.005, "{c:?}");
}

#[test]
fn zero_specular_map_removes_the_highlight_exactly() {
    let Some(mut r) = common::renderer("specular_map") else { return };
    let lit = |spec: Vec3, map: Option<[u8; 4]>| {
        let mut m = Material { specular_color: spec, shininess: 8.0, ..Material::named("shiny") };
        if let Some(t) = map {
            m = m.with_map(MapKind::Specular, solid(t, ColorSpace::Srgb));
        }
        scene(m, quad(), vec![sun(Vec3::new(0.0, 0.0, -1.0))])
    };
    let with_highlight = render(&mut r, &lit(Vec3::ONE, None));
    let masked = render(&mut r, &lit(Vec3::ONE, Some([0, 0, 0, 255])));
    let matte = render(&mut r, &lit(Vec3::ZERO, None));
    assert_eq!(masked.rgba8, matte.rgba8, "a black specular map must remove the highlight exactly");
    assert!(max_diff(&with_highlight, &matte) > 20, "the test scene must have a visible highlight");
}

/// Expected sRGB bytes at the quad's centre pixel for a head-on light and eye: n.as_dvec3() = v = l =
/// +z, so Phong and Blinn-Phong both give L_s k_s · 1^α and the exponent only matters off
/// centre; off centre we compare with the closed form for α = 2^(11 g). The gloss map is read
/// as itself, and packed (exactly: it is UNORM) into the alpha of a diffuse or specular map.
#[test]
fn gloss_texel_maps_to_the_documented_exponent() {
    let Some(mut r) = common::renderer("gloss") else { return };
    let hosts = [
        (None, "+gloss+"),
        (Some((MapKind::Diffuse, [0, 0, 0, 255])), "+gloss-in-diffuse"),
        (Some((MapKind::Specular, [255, 255, 255, 9])), "+gloss-in-specular"),
    ];
    for (g, (kind_texel, flag)) in [40u8, 128, 220].into_iter().flat_map(|g| hosts.map(|h| (g, h))) {
        let alpha = (11.0 * g as f64 / 255.0).exp2();
        let mut m = Material {
            diffuse_color: Vec3::ZERO,
            ambient_color: Vec3::ZERO,
            specular_color: Vec3::ONE,
            specular_model: SpecularModel::BlinnPhong,
            ..Material::named("gloss")
        }
        .with_map(MapKind::Gloss, solid([g, g, g, 255], ColorSpace::Linear));
        if let Some((kind, texel)) = kind_texel {
            m = m.with_map(kind, solid(texel, ColorSpace::Srgb));
        }
        let f = render(&mut r, &scene(m, quad(), vec![sun(Vec3::NEG_Z)]));
        assert!(f.stats.variants.iter().all(|v| v.contains(flag)), "{flag}: {:?}", f.stats.variants);
        // Pixel centres along the middle row: world point, view vector, half vector.
        let t = (0.4f64).tan();
        for x in (W / 2..W).step_by(6) {
            let ndc_x = 2.0 * (x as f64 + 0.5) / W as f64 - 1.0;
            let ndc_y = 1.0 - 2.0 * ((H / 2) as f64 + 0.5) / H as f64;
            let dir = glam::DVec3::new(ndc_x * t * W as f64 / H as f64, ndc_y * t, -1.0);
            let p = glam::DVec3::new(0.0, 0.0, 3.0) + dir * 3.0;
            if p.x.abs() > 0.95 {
                break;
            }
            let v = (glam::DVec3::new(0.0, 0.0, 3.0) - p).normalize();
            let h = (glam::DVec3::Z + v).normalize();
            let spec = h.z.max(0.0).powf(alpha);
            let want = encode_srgb8(spec);
            let got = common::pixel(&f, x, H / 2)[0];
            assert!(got.abs_diff(want) <= 1, "gloss {g}: pixel {x} is {got}, α = {alpha:.2} gives {want}");
        }
    }
}

/// A grey specular map carried in an opaque diffuse map's alpha (`Scene::pack_maps`, on by
/// default) gives the closed-form highlight: Blinn-Phong with α = 1 along the middle row is
/// `L_s k_s (n·h)`, with `k_s` the specular texel in linear light, which packing stores in 8
/// bits linear (`round(255 k_s) / 255`). Each half of the quad reads its own texel, so a
/// packed lookup at the wrong place would show; unpacked, `k_s` is the texel exactly.
#[test]
fn a_specular_map_packed_into_the_diffuse_alpha_gives_the_closed_form_highlight() {
    let Some(mut r) = common::renderer("packed_specular") else { return };
    let codes = [40u8, 200];
    let spec = Arc::new(
        Texture::new("grey", 2, 1, codes.iter().flat_map(|&c| [c, c, c, 255]).collect(), ColorSpace::Srgb).unwrap(),
    );
    let black = Arc::new(Texture::new("black", 2, 1, [0, 0, 0, 255].repeat(2), ColorSpace::Srgb).unwrap());
    let map = |t: &Arc<Texture>| Some(TextureMap::new(t.clone()).filter(Filter::Nearest));
    let mut m = Material {
        ambient_color: Vec3::ZERO,
        specular_color: Vec3::ONE,
        shininess: 1.0,
        specular_model: SpecularModel::BlinnPhong,
        ..Material::named("packed")
    };
    m.set_map(MapKind::Diffuse, map(&black));
    m.set_map(MapKind::Specular, map(&spec));
    let light = Light::Directional { direction: Vec3::NEG_Z, diffuse: Vec3::ONE, specular: Vec3::ONE, shadow: None };
    for pack in [true, false] {
        let mut s = scene(m.clone(), quad(), vec![light]);
        s.pack_maps = pack;
        let f = render(&mut r, &s);
        let packed = f.stats.variants.iter().any(|v| v.contains("+packed-specular"));
        assert_eq!(packed, pack, "variants {:?}", f.stats.variants);
        let t = (0.4f64).tan();
        let mut checked = [0; 2];
        for x in 0..W {
            let ndc_x = 2.0 * (x as f64 + 0.5) / W as f64 - 1.0;
            let ndc_y = 1.0 - 2.0 * ((H / 2) as f64 + 0.5) / H as f64;
            let eye = glam::DVec3::new(0.0, 0.0, 3.0);
            let p = eye + glam::DVec3::new(ndc_x * t * W as f64 / H as f64, ndc_y * t, -1.0) * 3.0;
            // Away from the quad's edges and from the texel boundary at u = 0.5.
            if !(0.1..0.9).contains(&p.x.abs()) {
                continue;
            }
            let texel = usize::from(p.x > 0.0);
            let linear = srgb_to_linear(codes[texel] as f64 / 255.0);
            let ks = if pack { (linear * 255.0).round() / 255.0 } else { linear };
            let h = (glam::DVec3::Z + (eye - p).normalize()).normalize();
            let want = encode_srgb8(ks * h.z);
            let got = common::pixel(&f, x, H / 2);
            assert!(got.iter().all(|g| g.abs_diff(want) <= 1), "pack {pack}: pixel {x} is {got:?}, want {want}");
            checked[texel] += 1;
        }
        assert!(checked.iter().all(|&n| n > 10), "{checked:?}");
    }
    common::assert_clean(&r);
}

#[test]
fn flat_normal_map_renders_like_no_normal_map() {
    let Some(mut r) = common::renderer("flat_normal") else { return };
    let m = Material { specular_color: Vec3::splat(0.5), shininess: 16.0, ..Material::named("plain") };
    let light = vec![sun(Vec3::new(0.3, -0.4, -0.8))];
    let plain = render(&mut r, &scene(m.clone(), quad(), light.clone()));
    let flat = m.with_map(MapKind::Normal, solid([128, 128, 255, 255], ColorSpace::Linear));
    let mapped = render(&mut r, &scene(flat, quad(), light));
    // 8-bit UNORM cannot hold 0 exactly under n = 2·texel − 1 (128 decodes to 0.0039), so
    // "exactly" means within one step of the 8-bit output.
    assert!(max_diff(&plain, &mapped) <= 1, "flat normal map differs by {}", max_diff(&plain, &mapped));
}

#[test]
fn object_space_map_equals_the_equivalent_tangent_space_map() {
    let Some(mut r) = common::renderer("object_normal") else { return };
    // On the quad, object space and tangent space coincide (T = +x, B = +y, N = +z), so the
    // same texel means the same normal; the object is rotated so the two paths (normal
    // matrix vs TBN) are exercised for real.
    let texel = [170, 100, 230, 255];
    let rotation = Mat4::from_quat(Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.4, 0.2));
    let base = Material { specular_color: Vec3::splat(0.4), shininess: 20.0, ..Material::named("n") };
    let mut a = scene(
        base.clone().with_map(MapKind::Normal, solid(texel, ColorSpace::Linear)),
        quad(),
        vec![sun(Vec3::new(0.2, -0.5, -1.0))],
    );
    let mut b = scene(base.with_map(MapKind::ObjectNormal, solid(texel, ColorSpace::Linear)), quad(), a.lights.clone());
    a.objects[0].transform = rotation.as_dmat4();
    b.objects[0].transform = rotation.as_dmat4();
    let (fa, fb) = (render(&mut r, &a), render(&mut r, &b));
    assert!(max_diff(&fa, &fb) <= 1, "tangent vs object space differ by {}", max_diff(&fa, &fb));
    assert!(fb.stats.vertex_streams.iter().all(|s| !s.starts_with("tangent")), "object-space maps need no tangents");
}

#[test]
fn bump_from_height_agrees_with_the_normal_map_derived_from_it() {
    let Some(mut r) = common::renderer("bump_vs_normal") else { return };
    let n = 64;
    // Quantise the height first, so both paths see the same 8-bit heights.
    let h: Vec<f32> = procedural::brick_height(n, n).iter().map(|v| (v * 255.0).round() / 255.0).collect();
    let height = Arc::new(procedural::height_texture("height", &h, n, n).unwrap());
    let normal = Arc::new(procedural::normal_map_from_height("normal", &h, n, n, 3.0).unwrap());
    let light = vec![sun(Vec3::new(0.5, -0.5, -0.7))];
    let nearest = |t: Arc<Texture>| Some(TextureMap::new(t).filter(Filter::Nearest));
    let mut bumped = Material { bump_scale: 3.0, ..Material::named("bumped") };
    bumped.set_map(MapKind::Bump, nearest(height));
    let mut mapped = Material::named("mapped");
    mapped.set_map(MapKind::Normal, nearest(normal));
    // Both read their nearest texels as they are (the bump map's slopes are its own texel
    // differences, which texel anti-aliasing leaves alone; the normal map's edges it would blend).
    let plain = |m: Material, light: Vec<Light>| Scene { texel_aa: false, ..scene(m, quad(), light) };
    let fa = render(&mut r, &plain(bumped, light.clone()));
    let fb = render(&mut r, &plain(mapped, light));
    let c = lamina::metrics::compare(&fa.rgba8, &fb.rgba8, W, H).unwrap();
    assert!(c.flip_mean < 0.02, "bump vs derived normal map: {c:?}");
    let flat = render(&mut r, &scene(Material::named("flat"), quad(), vec![sun(Vec3::new(0.5, -0.5, -0.7))]));
    let vs_flat = lamina::metrics::compare(&fa.rgba8, &flat.rgba8, W, H).unwrap();
    assert!(vs_flat.flip_mean > 4.0 * c.flip_mean.max(0.005), "the bump must be visible: {vs_flat:?} vs {c:?}");
}

/// An 8×1 texture of distinct colours, sampled with nearest filtering through an emission-only
/// material (so the pixel is the texel), with the UV transform u' = 3u − 1 spreading the quad
/// over u' ∈ [−1, 2]. The pixels at u' = 1.25 and u' = −0.25 must show the texel each wrap mode
/// predicts.
#[test]
fn wrap_modes_sample_the_predicted_texels_outside_0_1() {
    let Some(mut r) = common::renderer("wrap") else { return };
    // Eight texels, so mirrored repeat (0.75 → texel 6 at u' = 1.25) and clamp (texel 7)
    // differ as well as repeat (texel 2) and the black border.
    let texels: [[u8; 4]; 8] = [
        [255, 0, 0, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [255, 255, 0, 255],
        [255, 0, 255, 255],
        [0, 255, 255, 255],
        [255, 128, 0, 255],
        [128, 0, 255, 255],
    ];
    let tex = Arc::new(Texture::new("strip", 8, 1, texels.concat(), ColorSpace::Srgb).unwrap());
    let expect = |wrap: Wrap, u: f64| -> [u8; 3] {
        let i = (u * 8.0).floor() as i64;
        let pick = match wrap {
            Wrap::Repeat => Some(i.rem_euclid(8)),
            Wrap::MirroredRepeat => Some({
                let m = i.rem_euclid(16);
                if m < 8 { m } else { 15 - m }
            }),
            Wrap::ClampToEdge => Some(i.clamp(0, 7)),
            Wrap::ClampToBorder => (0..8).contains(&i).then_some(i),
        };
        pick.map_or([0, 0, 0], |i| [texels[i as usize][0], texels[i as usize][1], texels[i as usize][2]])
    };
    for wrap in [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder] {
        let map = TextureMap::new(tex.clone()).wrap(wrap).filter(Filter::Nearest).transform(UvTransform {
            scale: Vec2::new(3.0, 1.0),
            offset: Vec2::new(-1.0, 0.0),
            rotation: 0.0,
        });
        let mut m = Material {
            diffuse_color: Vec3::ZERO,
            ambient_color: Vec3::ZERO,
            emission_color: Vec3::ONE,
            ..Material::named("wrap")
        };
        m.set_map(MapKind::Emission, Some(map));
        // The sampler's own texel: the pixels below sit at texel edges, which texel
        // anti-aliasing would blend (nearest_texel_edges_are_the_pixels_coverage_with_texel_aa).
        let f = render(&mut r, &Scene { texel_aa: false, ..scene(m, quad(), vec![]) });
        let half_w = 3.0 * (0.4f64).tan() * W as f64 / H as f64;
        for target in [1.25f64, -0.25, 0.6] {
            // u = (u' + 1) / 3 on the quad and x = 2u − 1: the pixel nearest the target, then
            // the u' its centre really samples (so no pixel straddles a texel boundary).
            let x_world = 2.0 * (target + 1.0) / 3.0 - 1.0;
            let px = ((x_world / half_w + 1.0) * 0.5 * W as f64) as u32;
            let x_centre = (2.0 * (px as f64 + 0.5) / W as f64 - 1.0) * half_w;
            let u_prime = 3.0 * (x_centre + 1.0) / 2.0 - 1.0;
            assert!((u_prime - target).abs() < 0.1, "pixel {px} samples u' = {u_prime}, far from {target}");
            let got = common::pixel(&f, px, H / 2);
            assert_eq!(got, expect(wrap, u_prime), "{wrap:?} at u' = {u_prime:.4} (pixel {px})");
        }
    }
}

/// `m` with a bilinear brick diffuse map and a dimple normal map (128², linear filtering, so
/// the f64 reference, which samples level 0, sees what the GPU sees).
fn with_brick_maps(mut m: Material) -> Material {
    let n = 128;
    let h = procedural::dimple_height(n, n);
    m.set_map(
        MapKind::Diffuse,
        Some(TextureMap::new(Arc::new(procedural::brick_diffuse(n, n).unwrap())).filter(Filter::Linear)),
    );
    m.set_map(
        MapKind::Normal,
        Some(
            TextureMap::new(Arc::new(procedural::normal_map_from_height("n", &h, n, n, 2.0).unwrap()))
                .filter(Filter::Linear),
        ),
    );
    m
}

#[test]
fn gpu_matches_the_cpu_reference_for_local_shading_with_every_light_type() {
    let Some(mut r) = common::renderer("reference") else { return };
    let m = with_brick_maps(Material {
        specular_color: Vec3::splat(0.6),
        shininess: 24.0,
        specular_model: SpecularModel::BlinnPhong,
        ..Material::named("dimples")
    });
    let lights = vec![
        sun(Vec3::new(0.3, -0.5, -0.8)),
        Light::Point {
            position: Vec3::new(-0.8, 0.6, 1.0).as_dvec3(),
            diffuse: Vec3::new(0.8, 0.4, 0.2),
            specular: Vec3::splat(0.5),
            attenuation: Vec3::new(1.0, 0.1, 0.3),
            shadow: None,
        },
        Light::Spot {
            position: Vec3::new(0.6, -0.6, 1.5).as_dvec3(),
            direction: Vec3::new(-0.3, 0.3, -1.0),
            diffuse: Vec3::new(0.2, 0.5, 0.9),
            specular: Vec3::splat(0.5),
            attenuation: Vec3::new(1.0, 0.0, 0.1),
            inner: 0.25,
            outer: 0.45,
            shadow: None,
        },
    ];
    let s = scene(m, shapes::uv_sphere("sphere", 1.0, 64, 32).with_tangents().unwrap(), lights);
    let gpu = r.render_offscreen(&s, &RenderOptions::new(160, 120)).unwrap();
    common::assert_clean(&r);
    let cpu = lamina::reference::render(&s, 160, 120, 1).unwrap();
    let c = lamina::metrics::compare(&cpu.rgba8, &gpu.rgba8, 160, 120).unwrap();
    assert!(c.flip_mean < 0.03, "GPU vs f64 reference: {c:?}");
    // And the uber-shader agrees with the specialised variant.
    let uber = r.render_offscreen(&s, &RenderOptions::new(160, 120).shading(Shading::Uber)).unwrap();
    assert_eq!(uber.rgba8, gpu.rgba8);
}

/// A 64×64 black/white texel checker on a quad seen so small that the sampler reads mip
/// levels ≥ 3: the GPU-generated mips must average in linear light, giving linear 0.5 —
/// sRGB byte 188 — not the 128 an sRGB-space average would give.
#[test]
fn srgb_mipmaps_average_in_linear_light() {
    let Some(mut r) = common::renderer("srgb_mips") else { return };
    let checker: Vec<u8> =
        (0..64 * 64).flat_map(|i| if (i % 64 + i / 64) % 2 == 0 { [0, 0, 0, 255] } else { [255; 4] }).collect();
    let tex = Arc::new(Texture::new("checker", 64, 64, checker, ColorSpace::Srgb).unwrap());
    let mut m = Material {
        diffuse_color: Vec3::ZERO,
        ambient_color: Vec3::ZERO,
        emission_color: Vec3::ONE,
        ..Material::named("minified")
    };
    m.set_map(MapKind::Emission, Some(TextureMap::new(tex).filter(Filter::Mipmapped)));
    let mut s = scene(m, quad(), vec![]);
    s.camera.eye = glam::DVec3::new(0.0, 0.0, 40.0); // the 2×2 quad covers about 6×6 pixels
    let f = render(&mut r, &s);
    let centre = common::pixel(&f, W / 2, H / 2);
    for c in centre {
        assert!(c.abs_diff(188) <= 3, "minified checker is {centre:?}; linear-light average is 188, sRGB-space 128");
    }
}

/// A mirroring transform (negative determinant) flips the winding and the sign of
/// cross(N, T): the renderer must flip its front face and the handedness, so the mirrored,
/// normal-mapped sphere is not drawn inside-out and matches the f64 reference.
#[test]
fn mirrored_objects_render_right_side_out_and_match_the_reference() {
    let Some(mut r) = common::renderer("mirrored_object") else { return };
    let m =
        with_brick_maps(Material { specular_color: Vec3::splat(0.5), shininess: 24.0, ..Material::named("mirrored") });
    let mut s = scene(
        m,
        shapes::uv_sphere("sphere", 1.0, 64, 32).with_tangents().unwrap(),
        vec![sun(Vec3::new(0.5, -0.4, -0.8))],
    );
    s.objects[0].transform = (Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * Mat4::from_rotation_y(0.4)).as_dmat4();
    let gpu = r.render_offscreen(&s, &RenderOptions::new(160, 120)).unwrap();
    common::assert_clean(&r);
    let cpu = lamina::reference::render(&s, 160, 120, 1).unwrap();
    let c = lamina::metrics::compare(&cpu.rgba8, &gpu.rgba8, 160, 120).unwrap();
    assert!(c.flip_mean < 0.03, "mirrored sphere, GPU vs reference: {c:?}");
    let lit = gpu.rgba8.chunks_exact(4).filter(|p| p[0] > 20).count();
    assert!(lit > 160 * 120 / 5, "the mirrored sphere must be visible ({lit} lit pixels)");
}

/// The light map is incident light: `I = k_a L_a + k_d L_map` (+ the dynamic lights), so it
/// lights a surface with no ambient light at all, and adds to a light rather than scaling it.
#[test]
fn light_map_adds_k_d_times_baked_light_to_ambient_and_dynamic_light() {
    let Some(mut r) = common::renderer("light_map") else { return };
    let albedo_texel = [180u8, 140, 100, 255];
    let albedo = Vec3::from_array(std::array::from_fn(|c| srgb_to_linear(albedo_texel[c] as f64 / 255.0) as f32));
    let baked = Vec3::new(0.6, 0.45, 0.3);
    let map = Arc::new(Texture::new_float("baked", 1, 1, vec![baked.x, baked.y, baked.z, 1.0]).unwrap());
    let kd_factor = Vec3::new(0.9, 0.8, 1.0);
    let ka_factor = Vec3::new(0.5, 0.6, 0.7);
    let m = Material {
        diffuse_color: kd_factor,
        ambient_color: ka_factor,
        specular_color: Vec3::ZERO,
        ..Material::named("baked")
    }
    .with_map(MapKind::Diffuse, solid(albedo_texel, ColorSpace::Srgb))
    .with_map(MapKind::LightMap, map);
    let mut mesh = quad();
    mesh.uvs1 = mesh.uvs.clone();
    let (kd, ka) = (kd_factor * albedo, ka_factor * albedo);
    let head_on = Light::Directional {
        direction: Vec3::NEG_Z,
        diffuse: Vec3::new(0.3, 0.2, 0.1),
        specular: Vec3::ZERO,
        shadow: None,
    };
    for (ambient, lights, want) in [
        (Vec3::ZERO, vec![], kd * baked),
        (Vec3::splat(0.2), vec![], kd * baked + ka * 0.2),
        (Vec3::splat(0.2), vec![head_on], kd * baked + ka * 0.2 + kd * Vec3::new(0.3, 0.2, 0.1)),
    ] {
        let mut s = scene(m.clone(), mesh.clone(), lights);
        s.ambient_light = ambient;
        let f = render(&mut r, &s);
        let got = common::pixel(&f, W / 2, H / 2);
        let want: [u8; 3] = std::array::from_fn(|c| encode_srgb8(want[c] as f64));
        for c in 0..3 {
            assert!(got[c].abs_diff(want[c]) <= 1, "ambient {ambient}: pixel {got:?}, want {want:?}");
        }
    }
}

/// The `gloss` teaching scene shows what its description says: in every band a highlight,
/// all on one vertical line, whose lobe narrows band by band as the exponent grows. The
/// highlight is measured alone, as the linear difference between the scene and the same
/// scene without specular light, along the centre row of each band.
#[test]
fn gloss_scene_highlight_narrows_band_by_band_at_one_place() {
    let Some(mut r) = common::renderer("gloss_scene") else { return };
    let (w, h) = (640, 480);
    let scene = lamina::scene::builtin::build("gloss").unwrap();
    let mut matte = scene.clone();
    matte.materials.iter_mut().for_each(|m| m.specular_color = Vec3::ZERO);
    let lit = common::render_linear(&mut r, &scene, w, h);
    let flat = common::render_linear(&mut r, &matte, w, h);
    let clip = scene.camera.projection(w as f32 / h as f32) * scene.camera.view();
    let bands = 8;
    let mut measured = Vec::new();
    for b in 0..bands {
        let y_world = 1.5 - 3.0 * (b as f32 + 0.5) / bands as f32;
        let ndc = clip.project_point3(Vec3::new(0.0, y_world, 0.95));
        let row = ((1.0 - ndc.y) * 0.5 * h as f32) as u32;
        let spec: Vec<f32> = (0..w)
            .map(|x| {
                let i = ((row * w + x) * 4) as usize;
                lit.linear[i] - flat.linear[i]
            })
            .collect();
        let (peak_x, peak) =
            spec.iter().copied().enumerate().fold((0, 0.0f32), |a, (x, v)| if v > a.1 { (x, v) } else { a });
        // Full width at half maximum, with the crossings interpolated between pixels.
        let half = peak * 0.5;
        let crossing = |step: isize| {
            let mut x = peak_x as isize;
            while x + step >= 0 && ((x + step) as usize) < spec.len() && spec[(x + step) as usize] > half {
                x += step;
            }
            let (inside, outside) = (spec[x as usize], spec.get((x + step) as usize).copied().unwrap_or(0.0));
            x as f32 + step as f32 * (inside - half) / (inside - outside).max(1e-9)
        };
        measured.push((peak, crossing(1) - crossing(-1), peak_x));
    }
    let strongest = measured.iter().map(|m| m.0).fold(0.0, f32::max);
    for (b, (peak, _, x)) in measured.iter().enumerate() {
        assert!(*peak > 0.8 * strongest, "band {b}: peak {peak} of {strongest}: {measured:?}");
        assert!((*x as i32 - measured[bands - 1].2 as i32).abs() <= 3, "band {b}: highlight at x = {x}: {measured:?}");
    }
    for pair in measured.windows(2) {
        assert!(pair[1].1 < pair[0].1 * 0.9, "the lobe must narrow band by band: {measured:?}");
    }
}

/// The `ambient` teaching scene: lit by ambient light alone, the corner without an ambient
/// map is one flat colour per surface (`k_a L_a` exactly), the corner with it is darker where
/// floor meets wall than in the open.
#[test]
fn ambient_scene_darkens_only_the_corner_with_the_ambient_map() {
    let Some(mut r) = common::renderer("ambient_scene") else { return };
    let (w, h) = (320, 240);
    let scene = lamina::scene::builtin::build("ambient").unwrap();
    let f = common::render_checked(&mut r, &scene, w, h);
    let clip = scene.camera.projection(w as f32 / h as f32) * scene.camera.view();
    let at = |p: Vec3| {
        let ndc = clip.project_point3(p);
        common::pixel(&f, ((ndc.x + 1.0) * 0.5 * w as f32) as u32, ((1.0 - ndc.y) * 0.5 * h as f32) as u32)
    };
    // Floor points in each corner's local frame: by the side wall, and in the open.
    let (by_walls, open) = (Vec3::new(-0.93, 0.0, 0.6), Vec3::new(0.7, 0.0, 0.8));
    let left = |p: Vec3| at(p + Vec3::new(-1.2, 0.0, 0.0));
    let right = |p: Vec3| at(Vec3::new(1.2 - p.x, p.y, p.z));
    let floor = scene.materials.iter().find(|m| m.name == "floor").unwrap().ambient_color;
    let flat: [u8; 3] = std::array::from_fn(|c| encode_srgb8(floor[c] as f64));
    for p in [by_walls, open] {
        let got = right(p);
        assert!((0..3).all(|c| got[c].abs_diff(flat[c]) <= 1), "plain corner at {p}: {got:?}, want {flat:?}");
    }
    let (dark, light) = (left(by_walls), left(open));
    assert!(light[1] > dark[1] + 15, "occlusion must darken the corner: {dark:?} vs {light:?}");
    assert!(light[1] <= flat[1] + 1, "occlusion only darkens: {light:?} vs {flat:?}");
}

/// A quad that exactly fills a 64×64 view head-on, its emission a 256² checker of 4×4-texel
/// cells: every pixel covers one cell, so ρ = 4 and λ = 2 exactly. Level 2 of the chain is the
/// checker at one texel a pixel, pure black and white at the pixel centres; level 3 is its
/// average, grey (linear 0.5). So with the scene's bias b the pixels are, in closed form: 0
/// or 1 at b = 0 (and at b = −0.5: level 1.5 reads same-coloured 2×2 blocks of level 1), 0.25
/// or 0.75 at b = +0.5 (levels 2 and 3 half and half), 0.5 at b = +1.
fn lod_checker(lod_bias: f32) -> Scene {
    let d = 3.0f32;
    let size = 2.0 * d * (22.5f32).to_radians().tan();
    let texels: Vec<u8> = (0..256 * 256)
        .flat_map(|i| if ((i % 256) / 4 + (i / 256) / 4) % 2 == 0 { [255; 4] } else { [0, 0, 0, 255] })
        .collect();
    let checker = Arc::new(Texture::new("checker", 256, 256, texels, ColorSpace::Srgb).unwrap());
    let mut scene = Scene::new("lod-bias checker", Camera::looking_at(Vec3::new(0.0, 0.0, d), Vec3::ZERO));
    scene.lod_bias = lod_bias;
    let glow = Material { diffuse_color: Vec3::ZERO, emission_color: Vec3::ONE, ..Material::named("glow") };
    scene.materials.push(glow.with_map(MapKind::Emission, checker));
    scene.objects.push(Object::new(Arc::new(shapes::quad("q", size, size, Vec2::ONE)), 0, Mat4::IDENTITY));
    scene
}

#[test]
fn the_lod_bias_moves_the_mip_level_by_its_closed_form() {
    let Some(mut r) = common::renderer("lod_bias") else { return };
    for (bias, want) in [(0.0, [0.0, 1.0]), (-0.5, [0.0, 1.0]), (0.5, [0.25, 0.75]), (1.0, [0.5, 0.5])] {
        let f = common::render_linear(&mut r, &lod_checker(bias), 64, 64);
        // The interior (the quad's edge pixels may straddle it).
        let mut worst = 0.0f32;
        for y in 2..62 {
            for x in 2..62 {
                let c = f.linear[(y * 64 + x) * 4];
                worst = worst.max(want.iter().map(|w| (c - w).abs()).fold(f32::MAX, f32::min));
            }
        }
        // 8-bit sRGB levels of the grey: within 0.01 of linear 0.5.
        assert!(worst < 0.012, "lod_bias {bias}: a pixel {worst} from {want:?}");
    }
    // The scene checks the range.
    let mut bad = lod_checker(0.0);
    bad.lod_bias = 3.0;
    let e = r.render_offscreen(&bad, &RenderOptions::new(16, 16)).unwrap_err();
    assert!(e.to_string().contains("lod_bias"), "{e}");
}

/// Texel anti-aliasing (`Scene::texel_aa`) of a nearest map is the box filter of each pixel
/// over the crisp texels. Five alternating black and white texels across a quad facing the
/// camera (uv affine in screen x) are magnified about 11 pixels a texel. On, every pixel of
/// the middle row shows the share of its width the white texels cover, within a 1/200 step,
/// at one sample a pixel and shading 4. Off, it shows the texel under its centre. The match
/// reference models both to 8 bits.
#[test]
fn nearest_texel_edges_are_the_pixels_coverage_with_texel_aa() {
    let Some(mut r) = common::renderer("texel_aa") else { return };
    let texels: Vec<u8> = (0..5).flat_map(|i| if i % 2 == 1 { [255u8; 4] } else { [0, 0, 0, 255] }).collect();
    let bars = Arc::new(Texture::new("bars", 5, 1, texels, ColorSpace::Srgb).unwrap());
    let mut m = Material {
        diffuse_color: Vec3::ZERO,
        ambient_color: Vec3::ZERO,
        specular_color: Vec3::ZERO,
        emission_color: Vec3::ONE,
        ..Material::named("bars")
    };
    m.set_map(MapKind::Emission, Some(TextureMap::new(bars).filter(Filter::Nearest)));
    // The quad spans ±1 at z = 0, seen from z = 3 with a vertical field of view of 0.8:
    // world x to pixels across, and the white texels' spans in pixels.
    let half_w = 3.0 * 0.4f64.tan() * f64::from(W) / f64::from(H);
    let px = |x: f64| (x / half_w + 1.0) / 2.0 * f64::from(W);
    let white: Vec<(f64, f64)> = [1.0, 3.0].iter().map(|&i| (px(-1.0 + 0.4 * i), px(-1.0 + 0.4 * (i + 1.0)))).collect();
    let covered = |x: u32| {
        let (a, b) = (f64::from(x), f64::from(x + 1));
        white.iter().map(|&(lo, hi)| (b.min(hi) - a.max(lo)).max(0.0)).sum::<f64>()
    };
    let centre_white = |x: u32| white.iter().any(|&(lo, hi)| (lo..hi).contains(&(f64::from(x) + 0.5)));
    let (first, last) = (px(-1.0).ceil() as u32, px(1.0).floor() as u32 - 1);
    for on in [true, false] {
        let mut s = scene(m.clone(), quad(), vec![]);
        s.ambient_light = Vec3::ZERO;
        s.texel_aa = on;
        let f = common::render_linear(&mut r, &s, W, H);
        let mut blended = 0;
        for x in first..=last {
            let got = f64::from(f.linear[((H / 2 * W + x) * 4) as usize]);
            let want = if on { covered(x) } else { f64::from(u8::from(centre_white(x))) };
            assert!((got - want).abs() <= 0.005, "texel_aa {on}: pixel {x} is {got}, want {want}");
            blended += usize::from(got > 0.01 && got < 0.99);
        }
        // Each of the four edges falls within a pixel, which blends on and not off.
        assert_eq!(blended, if on { 4 } else { 0 }, "texel_aa {on}: blended pixels");
        // Shading each of 4 samples, each blends over its quarter of the pixel's width (the
        // standard locations' 4 columns): their average is the pixel's coverage again, where a
        // sample's share of the pixel's area (a half across) would blur the edge over 1.25 pixels.
        if on && r.device_info().sample_rate_shading && r.device_info().msaa_samples.contains(&4) {
            let opts = RenderOptions::new(W, H).msaa(4).sample_shading(true).float_output(true);
            let f = common::render_checked_with(&mut r, &s, &opts);
            for x in first..=last {
                let got = f64::from(f.linear[((H / 2 * W + x) * 4) as usize]);
                assert!((got - covered(x)).abs() <= 0.005, "4 shaded samples: pixel {x} is {got}, want {}", covered(x));
            }
        }
        let matched = lamina::reference::render_mode(&s, W, H, lamina::reference::Mode::Match, 1).unwrap();
        let gpu = common::render_checked(&mut r, &s, W, H);
        let c = lamina::metrics::compare(&matched.rgba8, &gpu.rgba8, W, H).unwrap();
        assert!(c.max_abs_error <= 1, "texel_aa {on}: the GPU against match: {c:?}");
    }
}
