//! Lettering: a built-in 5 × 7 pixel font, a block of centred lines fitted to a rectangle,
//! and the generators that print with it — plain labels, glowing emission lettering, and
//! raised lettering as a height field for bump maps.

use glam::{Vec2, Vec3, Vec4};

use super::common::{blur_wrap, supersample, to_bytes};
use crate::scene::{ColorSpace, Texture};

/// A 5 × 7 pixel font: rows top first, bit 4 the leftmost column.
const FONT: [(u8, [u8; 7]); 41] = [
    (b'A', [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    (b'B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110]),
    (b'C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110]),
    (b'D', [0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110]),
    (b'E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111]),
    (b'F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000]),
    (b'G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111]),
    (b'H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    (b'I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    (b'J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    (b'K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001]),
    (b'L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111]),
    (b'M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001]),
    (b'N', [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001]),
    (b'O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    (b'P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000]),
    (b'Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101]),
    (b'R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001]),
    (b'S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110]),
    (b'T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100]),
    (b'U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    (b'V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100]),
    (b'W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010]),
    (b'X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001]),
    (b'Y', [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100]),
    (b'Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111]),
    (b'0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110]),
    (b'1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    (b'2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111]),
    (b'3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110]),
    (b'4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010]),
    (b'5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110]),
    (b'6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110]),
    (b'7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000]),
    (b'8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110]),
    (b'9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100]),
    (b'-', [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000]),
    (b'+', [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000]),
    (b'.', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100]),
    (b'=', [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000]),
    (b'/', [0b00001, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b10000]),
];

/// A character's glyph (case-insensitive); a space is blank, anything unknown a box.
pub(super) fn glyph(c: u8) -> [u8; 7] {
    if c == b' ' {
        return [0; 7];
    }
    let c = c.to_ascii_uppercase();
    FONT.iter().find(|(k, _)| *k == c).map_or([0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111], |g| g.1)
}

/// Lines of text placed in texel space: glyphs 5 × 7 pixels on a 6 × 9 pitch, each glyph
/// pixel a `scale × scale` square, every line centred horizontally, the block centred in
/// the rectangle it was fitted to.
pub(super) struct TextBlock<'a> {
    lines: &'a [&'a str],
    origin: Vec2,
    scale: f32,
    columns: f32,
}

impl<'a> TextBlock<'a> {
    /// The largest block of `lines` that fits `rect` (`[x0, y0, x1, y1]`, texels).
    pub(super) fn fit(lines: &'a [&'a str], rect: [f32; 4]) -> Self {
        let columns = (lines.iter().map(|l| l.len()).max().unwrap_or(0) as f32 * 6.0 - 1.0).max(1.0);
        let rows = (lines.len() as f32 * 9.0 - 2.0).max(1.0);
        let (w, h) = ((rect[2] - rect[0]).max(0.0), (rect[3] - rect[1]).max(0.0));
        let scale = (w / columns).min(h / rows).max(1e-3);
        let origin = Vec2::new(rect[0] + 0.5 * (w - columns * scale), rect[1] + 0.5 * (h - rows * scale));
        Self { lines, origin, scale, columns }
    }

    /// Whether texel-space point (x, y) is on a glyph's ink.
    pub(super) fn ink(&self, x: f32, y: f32) -> bool {
        let gy = (y - self.origin.y) / self.scale;
        if gy < 0.0 {
            return false;
        }
        let line = (gy / 9.0) as usize;
        let row = gy - 9.0 * line as f32;
        let Some(text) = self.lines.get(line) else { return false };
        let len = text.len() as f32 * 6.0 - 1.0;
        let gx = (x - self.origin.x) / self.scale - 0.5 * (self.columns - len);
        if row >= 7.0 || gx < 0.0 || gx >= len {
            return false;
        }
        let (index, column) = ((gx / 6.0) as usize, gx as usize % 6);
        column < 5 && (glyph(text.as_bytes()[index])[row as usize] >> (4 - column)) & 1 == 1
    }
}

/// Text on a plain background (sRGB), for labels: `lines` centred with a 10 % margin, `ink`
/// on `paper` (both sRGB-encoded, 0..1).
pub fn text_label(
    name: &str,
    width: u32,
    height: u32,
    lines: &[&str],
    ink: Vec3,
    paper: Vec3,
) -> crate::Result<Texture> {
    let (w, h) = (width as f32, height as f32);
    let block = TextBlock::fit(lines, [0.1 * w, 0.1 * h, 0.9 * w, 0.9 * h]);
    let texels = supersample(width, height, 3, |x, y| (if block.ink(x, y) { ink } else { paper }).extend(1.0));
    Texture::new(name, width, height, to_bytes(&texels), ColorSpace::Srgb)
}

/// Glowing lettering for an emission map (sRGB, black elsewhere): `lines` centred in
/// `rect` (`[x0, y0, x1, y1]` as fractions of the image), optionally inside a glowing frame
/// along the rect's edge, in `colour` (sRGB-encoded, 0..1) with a white-hot core and a
/// soft halo.
pub fn emission_text(
    name: &str,
    width: u32,
    height: u32,
    lines: &[&str],
    colour: Vec3,
    rect: [f32; 4],
    frame: bool,
) -> crate::Result<Texture> {
    let (w, h) = (width as f32, height as f32);
    let outer = [rect[0] * w, rect[1] * h, rect[2] * w, rect[3] * h];
    let thick = (w.min(h) / 96.0).max(1.0);
    let inset = |r: [f32; 4], d: f32| [r[0] + d, r[1] + d, r[2] - d, r[3] - d];
    let inner = inset(outer, thick);
    let block = TextBlock::fit(lines, if frame { inset(outer, 5.0 * thick) } else { outer });
    let inside = |r: [f32; 4], x: f32, y: f32| x >= r[0] && x < r[2] && y >= r[1] && y < r[3];
    let ink: Vec<f32> = supersample(width, height, 3, |x, y| {
        let on = block.ink(x, y) || (frame && inside(outer, x, y) && !inside(inner, x, y));
        Vec4::splat(f32::from(on))
    })
    .iter()
    .map(|v| v.x)
    .collect();
    let glow = blur_wrap(&ink, width, height, (w.min(h) / 64.0).max(1.0) as u32);
    let texels: Vec<Vec4> = ink
        .iter()
        .zip(&glow)
        .map(|(&core, &halo)| {
            let c = colour.lerp(Vec3::ONE, 0.45 * core) * (core + 1.2 * halo).min(1.0);
            c.extend(1.0)
        })
        .collect();
    Texture::new(name, width, height, to_bytes(&texels), ColorSpace::Srgb)
}

/// Raised lettering as a height field, for bump maps: `lines` centred inside a raised frame,
/// at 0.85 over a 0.15 base, with soft shoulders (a wrap-around blur, so it tiles). Values
/// in [0, 1], row-major from the top.
pub fn emboss_height(width: u32, height: u32, lines: &[&str]) -> Vec<f32> {
    let (w, h) = (width as f32, height as f32);
    let m = 0.06 * w.min(h);
    let thick = 0.03 * w.min(h);
    let block = TextBlock::fit(lines, [m + 3.0 * thick, m + 3.0 * thick, w - m - 3.0 * thick, h - m - 3.0 * thick]);
    let ink: Vec<f32> = supersample(width, height, 2, |x, y| {
        let edge = (x - m).min(w - m - x).min((y - m).min(h - m - y));
        Vec4::splat(f32::from(block.ink(x, y) || (0.0..thick).contains(&edge)))
    })
    .iter()
    .map(|v| v.x)
    .collect();
    let soft = blur_wrap(&ink, width, height, (w.min(h) / 160.0).max(1.0) as u32);
    soft.iter().map(|v| (0.15 + 0.7 * v).clamp(0.0, 1.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::planet_diffuse;
    use crate::scene::procedural::testing::{assert_tiles, channel};

    #[test]
    fn emission_is_glowing_text_on_black() {
        let tex = emission_text("e", 128, 64, &["AB"], Vec3::new(1.0, 0.5, 0.1), [0.1, 0.1, 0.9, 0.9], true).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Srgb);
        let red = channel(&tex, 0);
        let black = red.iter().filter(|&&v| v < 8).count();
        let bright = red.iter().filter(|&&v| v > 200).count();
        assert!(black > red.len() / 3, "mostly dark: {black}");
        assert!(bright > 50, "glyphs glow: {bright}");
        assert!(tex.texel(0, 0)[0] < 8, "outside the frame is black");
        let label = text_label("l", 64, 16, &["F"], Vec3::ZERO, Vec3::ONE).unwrap();
        assert!(channel(&label, 0).iter().any(|&v| v < 50) && label.texel(0, 0)[0] == 255);
    }

    #[test]
    fn text_is_drawn_upright_and_unmirrored() {
        // "F": its top bar reaches the right, its foot does not.
        let lines = ["F"];
        let block = TextBlock::fit(&lines, [0.0, 0.0, 50.0, 70.0]);
        assert!(block.ink(45.0, 5.0), "top bar reaches the right");
        assert!(!block.ink(45.0, 65.0), "bottom right is empty");
        assert!(block.ink(5.0, 65.0), "the stem reaches the bottom left");
        assert!(!block.ink(25.0, 45.0), "between the arms and below the middle bar is empty");
        assert_eq!(glyph(b'f'), glyph(b'F'));
        assert_eq!(glyph(b' '), [0; 7]);
    }

    #[test]
    fn heights_from_text_and_planet_are_in_range() {
        let h = emboss_height(64, 64, &["AB"]);
        assert_eq!(h.len(), 64 * 64);
        assert!(h.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(h.iter().any(|&v| v > 0.7) && h.iter().any(|&v| v < 0.2));
        assert_tiles(&h, 64, 64);
        let planet = planet_diffuse(64, 32).unwrap();
        assert!(planet.texel(10, 0)[2] > 200, "ice at the pole");
    }
}
