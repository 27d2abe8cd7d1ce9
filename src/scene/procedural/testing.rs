//! Assertions shared by the generators' unit tests.

use crate::scene::Texture;

/// Across the wrap, neighbouring texels differ no more than neighbours inside do.
pub(super) fn assert_tiles(data: &[f32], w: usize, h: usize) {
    let at = |x: usize, y: usize| data[(y % h) * w + x % w];
    let across = |x: usize, y: usize| (at(x, y) - at(x + 1, y)).abs();
    let down = |x: usize, y: usize| (at(x, y) - at(x, y + 1)).abs();
    let max = |it: &mut dyn Iterator<Item = f32>| it.fold(0.0f32, f32::max);
    let all = |y| (0..w).map(move |x| (x, y));
    let inner_x = max(&mut (0..h).flat_map(|y| (0..w - 1).map(move |x| across(x, y))));
    let inner_y = max(&mut (0..h - 1).flat_map(all).map(|(x, y)| down(x, y)));
    let wrap_x = max(&mut (0..h).map(|y| across(w - 1, y)));
    let wrap_y = max(&mut (0..w).map(|x| down(x, h - 1)));
    assert!(wrap_x <= inner_x + 1e-6, "across the wrap {wrap_x} > inside {inner_x}");
    assert!(wrap_y <= inner_y + 1e-6, "down the wrap {wrap_y} > inside {inner_y}");
}

/// Channel `c` (0 red … 3 alpha) of every texel, in row order.
pub(super) fn channel(tex: &Texture, c: usize) -> Vec<u8> {
    tex.rgba8.chunks(4).map(|t| t[c]).collect()
}
