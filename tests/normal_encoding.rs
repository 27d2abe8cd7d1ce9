//! Normal-map encodings on the GPU path: the normals the shader decodes from each format lie
//! within the format's analytic error bound of the exact normals, the shader decodes exactly
//! what the f64 decode gives, and the formats rank as their precision says.

mod common;

use lamina::accuracy::normal_encoding_error;
use lamina::scene::NormalFormat;

#[test]
fn every_encoding_decodes_within_its_analytic_bound_on_the_gpu() {
    let Some(mut r) = common::renderer("normal_encoding") else { return };
    let mut means = Vec::new();
    for f in NormalFormat::ALL {
        let e = normal_encoding_error(&mut r, f).unwrap();
        let bound = f.analytic_max_error_deg();
        eprintln!("{}: {e:?} (bound {bound:.3}°)", f.name());
        // f32 shading adds a few millidegrees at most.
        assert!(e.max_deg <= bound + 0.005, "{}: {:.4}° > {bound:.4}°", f.name(), e.max_deg);
        assert!(e.max_deg_vs_f64_decode < 0.005, "{}: shader vs f64 decode {:.5}°", f.name(), e.max_deg_vs_f64_decode);
        means.push((f, e.mean_deg));
    }
    common::assert_clean(&r);
    let mean = |f: NormalFormat| means.iter().find(|m| m.0 == f).map(|m| m.1).unwrap();
    // The order of precision: rebuilt z at 8 bits worst, then octahedral at 8, xyz at 8,
    // octahedral at 12; 16-bit xy beats 8-bit xyz.
    assert!(mean(NormalFormat::Rg8) > mean(NormalFormat::Oct16), "{means:?}");
    assert!(mean(NormalFormat::Oct16) > mean(NormalFormat::Rgb8), "{means:?}");
    assert!(mean(NormalFormat::Rgb8) > mean(NormalFormat::Oct24), "{means:?}");
    assert!(mean(NormalFormat::Rgb8) > mean(NormalFormat::Rg16), "{means:?}");
}

#[test]
fn sixteen_bit_encodings_take_half_the_memory_of_floats_on_the_gpu() {
    use lamina::scene::MapKind;
    use std::sync::Arc;
    let Some(mut r) = common::renderer_sharing_cache("normal_encoding-memory", "normal_encoding") else { return };
    let base = lamina::scene::builtin::build("normal-tangent").unwrap();
    for f in [NormalFormat::Rg16, NormalFormat::Oct24] {
        let mut s = base.clone();
        for m in &mut s.materials {
            m.set_normal_format(f).unwrap();
        }
        // The same texels flagged as plain floats: RGBA32F on the GPU.
        let mut floats = s.clone();
        let mut texels = 0.0;
        for m in &mut floats.materials {
            let Some(mut map) = m.map(MapKind::Normal).cloned() else { continue };
            assert!(map.texture.unorm16, "{f:?}");
            Arc::make_mut(&mut map.texture).unorm16 = false;
            texels += f64::from(map.texture.width * map.texture.height);
            m.set_map(MapKind::Normal, Some(map));
        }
        assert!(texels > 0.0, "no normal map in the scene");
        let mut memory = |scene| common::render_checked(&mut r, scene, 64, 48).stats.texture_mib * 1024.0 * 1024.0;
        let (sixteen, float) = (memory(&s), memory(&floats));
        // Each map and its mip chain (about 4/3 of its level 0) at 8 bytes a texel, where
        // RGBA32F takes 16 (`texture_mib`: the bytes of the images' texels).
        let expected = 8.0 * texels * 4.0 / 3.0;
        let saved = float - sixteen;
        eprintln!("{f:?}: {sixteen} bytes, {float} as floats");
        assert!((saved - expected).abs() < 0.05 * expected, "{f:?}: {saved} bytes saved, expected {expected}");
    }
    common::assert_clean(&r);
}

#[test]
fn without_16_bit_unorm_textures_the_same_normals_take_floats() {
    use lamina::scene::MapKind;
    let restricted = lamina::DeviceRestrictions { unorm16_textures: true, ..Default::default() };
    let Some(mut fallback) = common::renderer_restricted("normal_encoding-f32", "normal_encoding", restricted) else {
        return;
    };
    let Some(mut full) = common::renderer_sharing_cache("normal_encoding-unorm16", "normal_encoding") else { return };
    assert!(!fallback.device_info().unorm16_textures && full.device_info().unorm16_textures);
    let mut s = lamina::scene::builtin::build("normal-tangent").unwrap();
    for m in &mut s.materials {
        m.set_normal_format(NormalFormat::Rg16).unwrap();
    }
    // The colour maps as 8-bit sRGB on both (where it may, `auto` stores them 16-bit linear,
    // which the restriction withholds too).
    s.srgb_storage = lamina::scene::SrgbStorage::Srgb8;
    // Each material's map converted on its own: texels of every one.
    let texels: u32 =
        s.materials.iter().filter_map(|m| m.map(MapKind::Normal)).map(|m| m.texture.width * m.texture.height).sum();
    let (a, b) = (common::render_checked(&mut full, &s, 96, 72), common::render_checked(&mut fallback, &s, 96, 72));
    // RGBA32F: 8 bytes a texel more for the map and its chain.
    let more = (b.stats.texture_mib - a.stats.texture_mib) * 1024.0 * 1024.0;
    let expected = 8.0 * f64::from(texels) * 4.0 / 3.0;
    assert!((more - expected).abs() < 0.05 * expected, "{more} bytes more as floats, expected {expected}");
    // The same values, so the same image but for the filters' arithmetic.
    let c = lamina::metrics::compare(&a.rgba8, &b.rgba8, 96, 72).unwrap();
    assert!(c.psnr_db >= 50.0, "RGBA16 UNORM against RGBA32F: {:.1} dB", c.psnr_db);
    // And the decoded normals are as exact.
    let e = normal_encoding_error(&mut fallback, NormalFormat::Rg16).unwrap();
    assert!(e.max_deg <= NormalFormat::Rg16.analytic_max_error_deg() + 0.005, "{e:?}");
    common::assert_clean(&fallback);
    common::assert_clean(&full);
}
