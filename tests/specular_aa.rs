//! Specular anti-aliasing (Toksvig) on the GPU, measured against the references: `truth`
//! (supersampled level-0 normals, no anti-aliasing at all: what the far highlight really
//! looks like) and `match` (the shader's own algorithm in f64, so the GPU's Toksvig is the
//! formula it claims to be).

mod common;

use lamina::metrics::compare;
use lamina::reference::{Mode, render_mode};
use lamina::scene::{MapKind, SpecularAa, builtin};

#[test]
fn toksvig_brings_the_far_highlight_closer_to_the_supersampled_truth() {
    let Some(mut r) = common::renderer("specular_aa") else { return };
    let (w, h) = (192, 144);
    let mut off = builtin::build("specular-aa").unwrap();
    off.set_specular_aa(SpecularAa::Off);
    let mut on = off.clone();
    on.set_specular_aa(SpecularAa::Toksvig);
    let truth = render_mode(&off, w, h, Mode::Truth, 16).unwrap();
    let gpu_off = common::render_checked(&mut r, &off, w, h);
    let gpu_on = common::render_checked(&mut r, &on, w, h);
    let e_off = compare(&truth.rgba8, &gpu_off.rgba8, w, h).unwrap();
    let e_on = compare(&truth.rgba8, &gpu_on.rgba8, w, h).unwrap();
    // The far highlight is most of the error without it; Toksvig removes a good share.
    assert!(e_on.flip_mean < 0.85 * e_off.flip_mean, "Toksvig {e_on:?} vs off {e_off:?}");
    assert!(e_on.psnr_db > e_off.psnr_db + 1.0, "Toksvig {e_on:?} vs off {e_off:?}");
    // The truth is the same scene either way: level 0 has no spread.
    let truth_on = render_mode(&on, w, h, Mode::Truth, 16).unwrap();
    assert_eq!(truth.rgba8, truth_on.rgba8, "Toksvig changed the level-0 truth");
    // The GPU computes what the match reference computes, within the 8-bit output.
    for (scene, gpu) in [(&off, &gpu_off), (&on, &gpu_on)] {
        let matched = render_mode(scene, w, h, Mode::Match, 1).unwrap();
        let c = compare(&matched.rgba8, &gpu.rgba8, w, h).unwrap();
        assert!(c.psnr_db >= 45.0 && c.flip_mean <= 0.01, "{:?}: {c:?}", scene.materials[0].specular_aa);
    }
}

#[test]
fn up_close_toksvig_changes_nothing() {
    // A normal map seen magnified (level 0) has no spread, so the image is the one without:
    // the anti-aliasing costs nothing in accuracy where there is no aliasing. A 16² map of
    // tiles on a quad that fills a 128×96 image: 8 pixels a texel.
    use glam::{Mat4, Vec2, Vec3};
    use lamina::scene::{Camera, Light, Material, Object, Scene, SpecularModel, TextureMap, procedural, shapes};
    let Some(mut r) = common::renderer_sharing_cache("specular_aa_near", "specular_aa") else { return };
    let height = procedural::tile_height(16, 16);
    let normal = procedural::normal_map_from_height("small tiles", &height, 16, 16, 6.0).unwrap();
    let mut m = Material {
        specular_color: Vec3::ONE,
        shininess: 128.0,
        specular_model: SpecularModel::BlinnPhong,
        ..Material::named("near")
    };
    m.set_map(MapKind::Normal, Some(TextureMap::new(std::sync::Arc::new(normal))));
    let mut off = Scene::new("near", Camera::looking_at(Vec3::new(0.0, 0.0, 2.2), Vec3::ZERO));
    off.materials.push(m);
    off.set_specular_aa(SpecularAa::Off);
    let quad = shapes::quad("quad", 2.6, 2.0, Vec2::ONE).with_tangents().unwrap();
    off.objects.push(Object::new(std::sync::Arc::new(quad), 0, Mat4::IDENTITY));
    off.lights.push(Light::Directional {
        direction: Vec3::new(-0.3, -0.2, -1.0).normalize(),
        diffuse: Vec3::splat(0.6),
        specular: Vec3::ONE,
        shadow: None,
    });
    let mut on = off.clone();
    on.set_specular_aa(SpecularAa::Toksvig);
    let a = common::render_checked(&mut r, &off, 128, 96);
    let b = common::render_checked(&mut r, &on, 128, 96);
    let c = compare(&a.rgba8, &b.rgba8, 128, 96).unwrap();
    assert!(c.psnr_db >= 55.0, "{c:?}");
    // Far away the same map does change: the test sees the anti-aliasing.
    for scene in [&mut off, &mut on] {
        scene.camera = Camera::looking_at(Vec3::new(0.0, 0.0, 60.0), Vec3::ZERO);
    }
    let a = common::render_checked(&mut r, &off, 128, 96);
    let b = common::render_checked(&mut r, &on, 128, 96);
    assert_ne!(a.rgba8, b.rgba8, "Toksvig did nothing far away");
}

#[test]
fn a_normal_map_set_behind_the_materials_back_is_an_error() {
    // The spread lives in the mip chain: a map swapped in by hand without it is refused.
    let mut scene = builtin::build("specular-aa").unwrap();
    let m = scene.materials.iter().position(|m| m.specular_aa == SpecularAa::Toksvig).unwrap();
    let source = builtin::build("normal-tangent").unwrap();
    let mut plain = source.materials[0].map(MapKind::Normal).unwrap().clone();
    let mut texture = (*plain.texture).clone();
    texture.mips = lamina::scene::MipRule::Average;
    plain.texture = std::sync::Arc::new(texture);
    scene.materials[m].maps[MapKind::Normal as usize] = Some(plain);
    let msg = scene.validate().unwrap_err().to_string();
    assert!(msg.contains("set_specular_aa") && msg.contains("normal"), "{msg}");
}
