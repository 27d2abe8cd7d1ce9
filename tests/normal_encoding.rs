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
