//! Normal-map encodings: how a unit vector is stored in a texel, and the loaders'
//! conversion between them.
//!
//! A tangent-space normal map stores one unit vector per texel. What it costs (bits a texel)
//! and what it loses (the angle between the stored and the intended normal) depends on the
//! encoding:
//!
//! | format | stores | bits | largest error |
//! | --- | --- | --- | --- |
//! | `rgb8` | x, y, z at 8 bits | 24 | 0.39° |
//! | `rg8` | x, y at 8 bits; `z = √(1 − x² − y²)` | 16 | 6.05° (at the horizon) |
//! | `rg16` | x, y at 16 bits; z rebuilt | 32 | 0.38° (at the horizon) |
//! | `oct16` | octahedral, 8 bits an axis | 16 | 0.95° |
//! | `oct24` | octahedral, 12 bits an axis | 24 | 0.059° |
//!
//! With the quantisation step `2δ` (δ = 1/(2ᵇ − 1) in [−1, 1]): xyz is off by at most half a
//! cell's diagonal, `√3 δ` radians. Rebuilding z loses most at the horizon, where
//! `x² + y² = 1` rounded outwards by `2δ(|x| + |y|) ≤ 2√2 δ` leaves `z = 0` instead of
//! `√(2√2 δ)`: `asin √(2√2 δ)`. The octahedral figures are the largest found over a dense
//! sampling of the hemisphere (their cells vary a little over the sphere). The octahedral map (Cigolle et al. 2014, "A Survey of Efficient Representations
//! for Independent Unit Vectors") projects the sphere onto the octahedron `|x|+|y|+|z| = 1`
//! and unfolds it onto the square, so its cells are nearly uniform over the sphere.
//!
//! The shader decodes three layouts ([`NormalEncoding`]): xyz, xy with z rebuilt, and
//! octahedral; the precision is the texture's. 8-bit formats are UNORM RGBA8 textures;
//! `rg16` and `oct24` are float textures whose values are exactly the 16-bit (12-bit)
//! quantised ones, `k / (2ᵇ − 1)`: their error is the encoding's, not the storage's. (A
//! 12 + 12-bit octahedral texel packed into 24 bits cannot go through the sampler's filter,
//! which would blend the packed bits, so lamina keeps the two values apart.)

use glam::{DVec2, DVec3};

use super::{ColorSpace, Texture};

/// How the shader turns a normal-map texel `c` (in [0, 1]) into a tangent-space normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum NormalEncoding {
    /// `n = 2c − 1` over r, g, b.
    #[default]
    Xyz,
    /// `(x, y) = 2c.rg − 1`, `z = √(max(0, 1 − x² − y²))` (BC5-style two-channel maps).
    Xy,
    /// Octahedral: `p = 2c.rg − 1` unfolded from the square onto the octahedron, normalised.
    Octahedral,
}

/// A stored format of normal map: an encoding at a precision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NormalFormat {
    /// x, y, z at 8 bits.
    Rgb8,
    /// x, y at 8 bits; z rebuilt.
    Rg8,
    /// x, y at 16 bits; z rebuilt.
    Rg16,
    /// Octahedral at 8 bits an axis.
    Oct16,
    /// Octahedral at 12 bits an axis.
    Oct24,
}

impl NormalFormat {
    /// Every format, cheapest first.
    pub const ALL: [NormalFormat; 5] =
        [NormalFormat::Rg8, NormalFormat::Oct16, NormalFormat::Rgb8, NormalFormat::Oct24, NormalFormat::Rg16];

    /// The name scene files and sweeps use.
    pub fn name(self) -> &'static str {
        match self {
            NormalFormat::Rgb8 => "rgb8",
            NormalFormat::Rg8 => "rg8",
            NormalFormat::Rg16 => "rg16",
            NormalFormat::Oct16 => "oct16",
            NormalFormat::Oct24 => "oct24",
        }
    }

    /// Parses a [`name`](Self::name).
    pub fn parse(s: &str) -> crate::Result<Self> {
        Self::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| {
            crate::Error::invalid("normal encoding", format!("`{s}`; known: rgb8, rg8, rg16, oct16, oct24"))
        })
    }

    /// The layout the shader decodes.
    pub fn encoding(self) -> NormalEncoding {
        match self {
            NormalFormat::Rgb8 => NormalEncoding::Xyz,
            NormalFormat::Rg8 | NormalFormat::Rg16 => NormalEncoding::Xy,
            NormalFormat::Oct16 | NormalFormat::Oct24 => NormalEncoding::Octahedral,
        }
    }

    /// Bits of each stored value.
    pub fn bits(self) -> u32 {
        match self {
            NormalFormat::Rgb8 | NormalFormat::Rg8 | NormalFormat::Oct16 => 8,
            NormalFormat::Oct24 => 12,
            NormalFormat::Rg16 => 16,
        }
    }

    /// Bits a texel of information (what an engine would store).
    pub fn texel_bits(self) -> u32 {
        match self {
            NormalFormat::Rgb8 => 24,
            _ => 2 * self.bits(),
        }
    }

    /// How lamina stores it: 8-bit formats as RGBA8 UNORM, the others as float textures of
    /// 16-bit UNORM values ([`Texture::unorm16`]), RGBA16 UNORM on the GPU.
    pub fn color_space(self) -> ColorSpace {
        if self.bits() == 8 { ColorSpace::Linear } else { ColorSpace::Float }
    }

    /// Bits a texel takes on the GPU as lamina stores it ([`color_space`](Self::color_space)):
    /// 32 for the 8-bit formats, 64 for `rg16` and `oct24` (RGBA16 UNORM; 128 on a device
    /// that cannot filter it, where they fall back to RGBA32F). What an engine pays in memory
    /// and bandwidth here, where [`texel_bits`](Self::texel_bits) is what a packed format
    /// could hold.
    pub fn gpu_bits(self) -> u32 {
        if self.bits() == 8 { 32 } else { 64 }
    }

    /// The largest angle, in degrees, between a unit normal and its decoded encoding, over
    /// the hemisphere z ≥ 0, from the quantisation step alone (see the module table).
    pub fn analytic_max_error_deg(self) -> f64 {
        let delta = 1.0 / f64::from((1u32 << self.bits()) - 1);
        match self.encoding() {
            NormalEncoding::Xyz => (3f64.sqrt() * delta).to_degrees(),
            NormalEncoding::Xy => (2.0 * 2f64.sqrt() * delta).sqrt().asin().to_degrees(),
            NormalEncoding::Octahedral if self.bits() == 8 => 0.95,
            NormalEncoding::Octahedral => 0.059,
        }
    }

    /// The texel values (r, g, b in [0, 1], before quantisation) encoding unit vector `n`.
    fn unquantised(self, n: DVec3) -> [f64; 3] {
        match self.encoding() {
            NormalEncoding::Xyz => (n * 0.5 + 0.5).to_array(),
            NormalEncoding::Xy => [n.x * 0.5 + 0.5, n.y * 0.5 + 0.5, 0.0],
            NormalEncoding::Octahedral => {
                let p = octahedral_encode(n) * 0.5 + 0.5;
                [p.x, p.y, 0.0]
            }
        }
    }

    /// Encodes unit normals (`width × height`, row 0 first) into a texture in this format.
    /// Non-finite or zero vectors are an error naming the texel.
    pub fn encode(self, name: &str, width: u32, height: u32, normals: &[DVec3]) -> crate::Result<Texture> {
        if normals.len() != width as usize * height as usize {
            let msg = format!("`{name}`: {} normals for {width}x{height}", normals.len());
            return Err(crate::Error::invalid("normal map", msg));
        }
        if let Some(i) = normals.iter().position(|n| !n.is_finite() || n.length_squared() < 1e-24) {
            let (x, y) = (i % width as usize, i / width as usize);
            let msg = format!("`{name}`: texel ({x}, {y}) is {:?}, not a direction", normals[i]);
            return Err(crate::Error::invalid("normal map", msg));
        }
        let levels = f64::from((1u32 << self.bits()) - 1);
        let quantised = normals.iter().map(|n| self.unquantised(n.normalize()).map(|v| (v * levels).round() / levels));
        let name = format!("{name} ({})", self.name());
        if self.color_space() == ColorSpace::Linear {
            let bytes = quantised.flat_map(|[r, g, b]| [r, g, b, 1.0].map(|v| (v * 255.0).round() as u8)).collect();
            Texture::new(name, width, height, bytes, ColorSpace::Linear)
        } else {
            // k / (2ᵇ − 1) with b ≤ 16 is exact in f32's 24-bit significand to within half an
            // ulp, far under a quantisation step. Held as 16-bit UNORM: `rg16` exactly,
            // `oct24`'s 12-bit values within half a 16-bit step (1/16 of one of theirs).
            let floats = quantised.flat_map(|[r, g, b]| [r, g, b, 1.0].map(|v| v as f32)).collect();
            Texture::new_float(name, width, height, floats)?.quantized_to_unorm16()
        }
    }

    /// Converts a tangent-space normal map stored with `from` into this format: each texel
    /// decoded to its unit normal (texels without a direction become +z) and encoded again.
    pub fn convert(self, tex: &Texture, from: NormalEncoding) -> crate::Result<Texture> {
        if tex.is_cube() {
            let msg = format!("`{}` is a cube map, not a normal map", tex.name);
            return Err(crate::Error::invalid("normal map", msg));
        }
        let normals: Vec<DVec3> = (0..tex.height as i64)
            .flat_map(|y| (0..tex.width as i64).map(move |x| (x, y)))
            .map(|(x, y)| {
                let [r, g, b, _] = tex.texel_linear(x, y);
                decode(from, DVec3::new(r, g, b)).try_normalize().unwrap_or(DVec3::Z)
            })
            .collect();
        let base = tex.name.split(" (").next().unwrap_or(&tex.name);
        self.encode(base, tex.width, tex.height, &normals)
    }
}

/// The square `[−1, 1]²` point of unit vector `n` on the unfolded octahedron.
pub fn octahedral_encode(n: DVec3) -> DVec2 {
    let p = DVec2::new(n.x, n.y) / (n.x.abs() + n.y.abs() + n.z.abs());
    if n.z >= 0.0 {
        p
    } else {
        // The lower half folds out over the square's corners.
        let sign = DVec2::new(if p.x >= 0.0 { 1.0 } else { -1.0 }, if p.y >= 0.0 { 1.0 } else { -1.0 });
        (DVec2::ONE - DVec2::new(p.y.abs(), p.x.abs())) * sign
    }
}

/// The (unnormalised) vector of square point `p` on the octahedron.
pub fn octahedral_decode(p: DVec2) -> DVec3 {
    let mut v = DVec3::new(p.x, p.y, 1.0 - p.x.abs() - p.y.abs());
    let t = (-v.z).max(0.0);
    v.x += if v.x >= 0.0 { -t } else { t };
    v.y += if v.y >= 0.0 { -t } else { t };
    v
}

/// The f64 twin of the shader's `decode_normal_map` (without the green-down flip): the
/// tangent-space normal a texel `c` (r, g, b in [0, 1]) stands for, not normalised.
pub fn decode(encoding: NormalEncoding, c: DVec3) -> DVec3 {
    let v = 2.0 * c - DVec3::ONE;
    match encoding {
        NormalEncoding::Xyz => v,
        NormalEncoding::Xy => DVec3::new(v.x, v.y, (1.0 - v.x * v.x - v.y * v.y).max(0.0).sqrt()),
        NormalEncoding::Octahedral => octahedral_decode(DVec2::new(v.x, v.y)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gpu_bits_are_those_of_the_texture_each_format_encodes_to() {
        // The memory the sweeps' front counts: 8-bit formats in RGBA8, the finer ones in
        // RGBA16 UNORM, whatever information bits they hold.
        for f in NormalFormat::ALL {
            let tex = f.encode("probe", 1, 1, &[DVec3::Z]).unwrap();
            assert_eq!(tex.color_space, f.color_space(), "{f:?}");
            assert_eq!(tex.unorm16, f.bits() > 8, "{f:?}");
            assert_eq!(f.gpu_bits(), 8 * tex.gpu_bytes_per_texel(crate::scene::SrgbStorage::Srgb8));
            assert!(f.gpu_bits() >= f.texel_bits(), "{f:?}");
        }
        assert_eq!((NormalFormat::Rgb8.gpu_bits(), NormalFormat::Oct24.gpu_bits()), (32, 64));
    }

    /// Unit vectors over the hemisphere z ≥ 0, denser towards the horizon (where z is rebuilt
    /// worst), from a fixed low-discrepancy sequence.
    fn hemisphere(n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|i| {
                let u = (i as f64 + 0.5) / n as f64;
                let phi = i as f64 * 2.399_963_229_728_653; // golden angle
                let z = u * u; // many near z = 0
                let r = (1.0 - z * z).sqrt();
                DVec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect()
    }

    fn angle_deg(a: DVec3, b: DVec3) -> f64 {
        let (a, b) = (a.normalize(), b.normalize());
        a.cross(b).length().atan2(a.dot(b)).to_degrees()
    }

    #[test]
    fn octahedral_round_trips_the_whole_sphere() {
        for n in hemisphere(2000).into_iter().flat_map(|n| [n, DVec3::new(n.x, n.y, -n.z)]) {
            let back = octahedral_decode(octahedral_encode(n)).normalize();
            assert!(angle_deg(n, back) < 1e-9, "{n} → {back}");
        }
    }

    #[test]
    fn each_format_stays_within_its_analytic_maximum_and_near_it() {
        let normals = hemisphere(40_000);
        let (w, h) = (200, 200);
        for f in NormalFormat::ALL {
            let tex = f.encode("test", w, h, &normals).unwrap();
            let mut max: f64 = 0.0;
            for (i, n) in normals.iter().enumerate() {
                let [r, g, b, _] = tex.texel_linear((i % w as usize) as i64, (i / w as usize) as i64);
                max = max.max(angle_deg(*n, decode(f.encoding(), DVec3::new(r, g, b))));
            }
            let bound = f.analytic_max_error_deg();
            // Within the bound, and the bound is not loose: the sample reaches most of it.
            assert!(max <= bound * 1.001, "{}: {max:.4}° > {bound}°", f.name());
            assert!(max >= bound * 0.5, "{}: {max:.4}° is far under {bound}°", f.name());
        }
    }

    #[test]
    fn converting_keeps_the_directions_of_an_rgb8_map() {
        let normals = hemisphere(64 * 64);
        let rgb8 = NormalFormat::Rgb8.encode("n", 64, 64, &normals).unwrap();
        let oct24 = NormalFormat::Oct24.convert(&rgb8, NormalEncoding::Xyz).unwrap();
        assert_eq!(oct24.color_space, ColorSpace::Float);
        for y in 0..64 {
            for x in 0..64 {
                let [r, g, b, _] = rgb8.texel_linear(x, y);
                let [p, q, _, _] = oct24.texel_linear(x, y);
                let a = decode(NormalEncoding::Xyz, DVec3::new(r, g, b));
                let o = decode(NormalEncoding::Octahedral, DVec3::new(p, q, 0.0));
                assert!(angle_deg(a, o) < 0.06, "({x}, {y})");
            }
        }
    }

    #[test]
    fn bad_normals_are_errors_naming_the_texel() {
        let mut normals = vec![DVec3::Z; 4];
        normals[3] = DVec3::new(f64::NAN, 0.0, 1.0);
        let e = NormalFormat::Oct16.encode("bad", 2, 2, &normals).unwrap_err().to_string();
        assert!(e.contains("bad") && e.contains("(1, 1)"), "{e}");
        assert!(NormalFormat::parse("rgb9").unwrap_err().to_string().contains("rg16"));
    }
}
