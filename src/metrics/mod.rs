//! Image error and timing statistics.
//!
//! FLIP (NVIDIA's perceptual difference, via the `nv-flip` crate) is the golden-image
//! metric, as in wgpu's test harness; PSNR and the maximum absolute error are reported
//! beside it because they are easy to reason about for closed-form tests.

use std::path::Path;

use crate::error::{Error, Result};

/// How two same-sized RGBA8 images differ (alpha is ignored).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Comparison {
    /// Mean FLIP error in [0, 1].
    pub flip_mean: f32,
    /// 99th percentile of the FLIP error map.
    pub flip_p99: f32,
    /// Peak signal-to-noise ratio in dB over RGB (infinite for identical images).
    pub psnr_db: f64,
    /// Largest absolute difference of any RGB channel, in 0..=255.
    pub max_abs_error: u8,
    /// Pixels where any RGB channel differs.
    pub pixels_differing: u64,
}

fn rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

fn check_sizes(a: &[u8], b: &[u8], w: u32, h: u32) -> Result<()> {
    let n = w as usize * h as usize * 4;
    if w == 0 || h == 0 || a.len() != n || b.len() != n {
        return Err(Error::invalid(
            "images",
            format!("sizes differ or do not match {w}x{h}: {} vs {} bytes", a.len(), b.len()),
        ));
    }
    Ok(())
}

/// FLIP error map of `test` against `reference` (values in [0, 1], one per pixel).
pub fn flip_map(reference: &[u8], test: &[u8], w: u32, h: u32) -> Result<Vec<f32>> {
    check_sizes(reference, test, w, h)?;
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    Ok(nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec())
}

/// Compares `test` with `reference`.
pub fn compare(reference: &[u8], test: &[u8], w: u32, h: u32) -> Result<Comparison> {
    let map = flip_map(reference, test, w, h)?;
    let image = nv_flip::FlipImageFloat::with_data(w, h, &map);
    let mut pool = nv_flip::FlipPool::from_image(&image);
    let (mut sq, mut max, mut differing) = (0f64, 0u8, 0u64);
    for (pa, pb) in reference.chunks_exact(4).zip(test.chunks_exact(4)) {
        let mut any = false;
        for c in 0..3 {
            let d = pa[c].abs_diff(pb[c]);
            max = max.max(d);
            any |= d > 0;
            sq += (d as f64).powi(2);
        }
        differing += any as u64;
    }
    let mse = sq / (w as f64 * h as f64 * 3.0);
    let psnr_db = if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0f64.powi(2) / mse).log10() };
    Ok(Comparison {
        flip_mean: pool.mean(),
        flip_p99: pool.get_percentile(0.99, false),
        psnr_db,
        max_abs_error: max,
        pixels_differing: differing,
    })
}

/// The FLIP map as a viewable RGBA8 image (magma colour map, black = equal).
pub fn flip_visual(map: &[f32], w: u32, h: u32) -> Vec<u8> {
    let image = nv_flip::FlipImageFloat::with_data(w, h, map);
    let rgb = image.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
}

/// Loads a PNG as RGBA8, with an error naming the file.
pub fn load_png(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let img = image::open(path).map_err(|e| Error::input(path, format!("cannot read image: {e}")))?;
    let rgba = img.to_rgba8();
    Ok((rgba.width(), rgba.height(), rgba.into_raw()))
}

/// Writes RGBA8 pixels as a PNG, creating the parent folder.
pub fn save_png(path: &Path, w: u32, h: u32, rgba8: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    // Fast deflate with adaptive filtering: a fraction of the default's time for files a few
    // per cent larger — renders are written far more often than they are archived.
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let encoder =
        PngEncoder::new_with_quality(std::io::BufWriter::new(file), CompressionType::Fast, FilterType::Adaptive);
    encoder
        .write_image(rgba8, w, h, image::ExtendedColorType::Rgba8)
        .map_err(|e| Error::input(path, format!("cannot write PNG: {e}")))
}

/// sRGB transfer function (linear → encoded), the IEC 61966-2-1 piecewise curve.
pub fn linear_to_srgb(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 }
}

/// Inverse sRGB transfer function (encoded → linear).
pub fn srgb_to_linear(x: f64) -> f64 {
    if x <= 0.040_45 { x / 12.92 } else { ((x + 0.055) / 1.055).powf(2.4) }
}

/// Encodes a linear value to an sRGB byte, rounding to nearest.
pub fn encode_srgb8(x: f64) -> u8 {
    (linear_to_srgb(x) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_compare_perfectly() {
        let a: Vec<u8> = (0..16 * 16 * 4).map(|i| (i * 7 % 256) as u8).collect();
        let c = compare(&a, &a, 16, 16).unwrap();
        assert_eq!(c.flip_mean, 0.0);
        assert!(c.psnr_db.is_infinite());
        assert_eq!(c.max_abs_error, 0);
    }

    #[test]
    fn black_vs_white_is_maximal() {
        let a = vec![0u8; 8 * 8 * 4];
        let b = vec![255u8; 8 * 8 * 4];
        let c = compare(&a, &b, 8, 8).unwrap();
        assert!(c.flip_mean > 0.9, "{c:?}");
        assert_eq!(c.max_abs_error, 255);
        assert!(c.psnr_db.abs() < 1e-9);
    }

    #[test]
    fn srgb_round_trips() {
        for i in 0..=255u8 {
            assert_eq!(encode_srgb8(srgb_to_linear(i as f64 / 255.0)), i);
        }
    }

    #[test]
    fn size_mismatch_is_an_error() {
        assert!(compare(&[0; 16], &[0; 12], 2, 2).is_err());
    }
}

/// Median of the finite values of `v` (mean of the middle two for even lengths); 0 when there
/// are none. Timings are reported as medians: robust to the odd slow frame on a shared machine.
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return 0.0;
    }
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 { s[m] } else { (s[m - 1] + s[m]) / 2.0 }
}

#[cfg(test)]
mod median_tests {
    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(super::median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(super::median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(super::median(&[]), 0.0);
        assert_eq!(super::median(&[f64::NAN, 1.0]), 1.0);
    }
}

/// CPU time the calling thread has used, ms (0 where the clock is unavailable).
///
/// lamina measures command recording in it rather than in wall time: on a CPU driver the
/// GPU's threads share the cores with the recording thread, and time spent preempted by them
/// is not the cost of recording.
pub fn thread_cpu_ms() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: a valid clock id and a valid, writable timespec.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    if ok { t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 / 1e6 } else { 0.0 }
}
