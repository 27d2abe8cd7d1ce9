//! How sRGB colour maps are stored on the GPU.
//!
//! A colour map is authored as 8-bit sRGB, and the natural image format is `R8G8B8A8_SRGB`:
//! the sampler decodes each texel to linear before filtering. On a GPU that decode is a
//! table in the texture unit and costs nothing. On a CPU device it is shader code: llvmpipe
//! decodes every texel a filtered fetch reads (four per bilinear tap, eight trilinear)
//! through a fitted cubic per channel, and on the benchmark's textured sphere that decode is
//! about a tenth of the frame. Stored already decoded, as `R16G16B16A16_UNORM`, the fetch
//! only scales integers. Sixteen bits keep the decoded value within 1/131070 of the exact
//! curve — far below the 8-bit sRGB step at the darkest codes (1/3295), so nothing that the
//! 8-bit source held is lost — at twice the memory, which is why a GPU keeps the 8-bit
//! format.
//!
//! [`SrgbStorage::Auto`] (the default) takes 16-bit linear on a CPU device and 8-bit sRGB
//! elsewhere. The `match` reference models the GPU's storage as this decides it for
//! llvmpipe, the device it models.

use std::sync::LazyLock;

use crate::{Error, Result};

/// Where sRGB colour maps are decoded: by the sampler on every fetch, or once at upload.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SrgbStorage {
    /// [`SrgbStorage::Linear16`] on a CPU device (lavapipe), [`SrgbStorage::Srgb8`] on a GPU.
    #[default]
    Auto,
    /// `R8G8B8A8_SRGB`: the texels as authored, decoded by the sampler.
    Srgb8,
    /// `R16G16B16A16_UNORM` holding the exactly decoded linear values, rounded to 16 bits
    /// (alpha, linear already, exactly: `a · 257`); twice the memory of 8-bit sRGB.
    Linear16,
}

impl SrgbStorage {
    /// `auto`, `srgb8` or `linear16`.
    pub fn parse(s: &str) -> Result<SrgbStorage> {
        match s {
            "auto" => Ok(SrgbStorage::Auto),
            "srgb8" => Ok(SrgbStorage::Srgb8),
            "linear16" => Ok(SrgbStorage::Linear16),
            _ => Err(Error::invalid("sRGB storage", format!("`{s}`: expected auto, srgb8 or linear16"))),
        }
    }

    /// The name [`SrgbStorage::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            SrgbStorage::Auto => "auto",
            SrgbStorage::Srgb8 => "srgb8",
            SrgbStorage::Linear16 => "linear16",
        }
    }

    /// What the setting means on a device that is (`cpu_device`) or is not a CPU device.
    pub fn resolve(self, cpu_device: bool) -> SrgbStorage {
        match self {
            SrgbStorage::Auto if cpu_device => SrgbStorage::Linear16,
            SrgbStorage::Auto => SrgbStorage::Srgb8,
            chosen => chosen,
        }
    }
}

/// An sRGB byte decoded exactly and rounded to 16 bits.
static DECODE16: LazyLock<[u16; 256]> = LazyLock::new(|| {
    std::array::from_fn(|b| (crate::metrics::srgb_to_linear(b as f64 / 255.0) * 65535.0).round() as u16)
});

/// The 16-bit linear value [`SrgbStorage::Linear16`] stores for the sRGB byte `b`.
pub fn linear16(b: u8) -> u16 {
    DECODE16[usize::from(b)]
}

/// RGBA8 sRGB texels (alpha linear) written into `out` (twice their length) as the RGBA16
/// UNORM texels [`SrgbStorage::Linear16`] stores, in the GPU's (little-endian) byte order:
/// straight into a staging buffer, with no converted copy on the host.
pub fn srgb8_to_linear16(rgba8: &[u8], out: &mut [u8]) {
    let colour = &*DECODE16;
    for (dst, texel) in out.chunks_exact_mut(8).zip(rgba8.chunks_exact(4)) {
        let words = [colour[usize::from(texel[0])], colour[usize::from(texel[1])], colour[usize::from(texel[2])]];
        for (c, w) in words.into_iter().chain([u16::from(texel[3]) * 257]).enumerate() {
            dst[2 * c..2 * c + 2].copy_from_slice(&w.to_le_bytes());
        }
    }
}

/// Converts little-endian f32 texels holding 16-bit UNORM values (a [`Texture::unorm16`]
/// texture's, k/65535) into the 16-bit words `R16G16B16A16_UNORM` holds: `out` is half as
/// long as `floats`.
///
/// [`Texture::unorm16`]: super::Texture::unorm16
pub fn f32_to_unorm16(floats: &[u8], out: &mut [u8]) {
    for (dst, f) in out.chunks_exact_mut(2).zip(floats.chunks_exact(4)) {
        let v = f32::from_le_bytes([f[0], f[1], f[2], f[3]]);
        let word = (f64::from(v.clamp(0.0, 1.0)) * 65535.0).round() as u16;
        dst.copy_from_slice(&word.to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_is_within_half_a_16_bit_step_of_the_exact_decode() {
        for b in 0..=255u8 {
            let exact = crate::metrics::srgb_to_linear(f64::from(b) / 255.0);
            let stored = f64::from(linear16(b)) / 65535.0;
            assert!((stored - exact).abs() <= 0.5 / 65535.0 + 1e-12, "code {b}: {stored} vs {exact}");
        }
        // Distinct codes stay distinct (the darkest step, 1/3295, is 20 16-bit steps).
        assert!((1..=255u8).all(|b| linear16(b) > linear16(b - 1)));
        assert_eq!((linear16(0), linear16(255)), (0, 65535));
    }

    #[test]
    fn texels_expand_channel_by_channel_with_alpha_exact() {
        let mut out = [0u8; 16];
        srgb8_to_linear16(&[0, 128, 255, 77, 10, 20, 30, 0], &mut out);
        let words: Vec<u16> = out.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
        assert_eq!(words, [0, linear16(128), 65535, 77 * 257, linear16(10), linear16(20), linear16(30), 0]);
        // 77 · 257 / 65535 is 77/255 exactly.
        assert_eq!(f64::from(77u16 * 257) / 65535.0, 77.0 / 255.0);
    }

    #[test]
    fn auto_is_16_bit_linear_on_a_cpu_device_only() {
        assert_eq!(SrgbStorage::Auto.resolve(true), SrgbStorage::Linear16);
        assert_eq!(SrgbStorage::Auto.resolve(false), SrgbStorage::Srgb8);
        for s in [SrgbStorage::Srgb8, SrgbStorage::Linear16] {
            assert_eq!((s.resolve(true), s.resolve(false)), (s, s));
            assert_eq!(SrgbStorage::parse(s.name()).unwrap(), s);
        }
        let e = SrgbStorage::parse("srgb").unwrap_err().to_string();
        assert!(e.contains("srgb") && e.contains("linear16"), "{e}");
    }
}
