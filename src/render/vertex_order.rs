//! Vertex numbering for llvmpipe's vertex cache.
//!
//! llvmpipe runs the vertex shader in its draw module, which splits an indexed draw into
//! segments of 1,023 indices (341 triangles) and, within a segment, shades each vertex once
//! through a direct-mapped cache of 256 entries keyed by the index value modulo 256
//! (`draw_pt_vsplit.c`: `SEGMENT_SIZE`, `MAP_SIZE`, `vsplit_add_cache`). Two vertices whose
//! indices are congruent modulo 256 evict each other. A mesh built ring by ring (a UV sphere,
//! a grid) numbers its vertices ring after ring, and where a ring holds 256·k ± 1 vertices
//! the vertex beside a triangle's corner on one ring shares its entry with the corner on the
//! next ring: the benchmark's million-triangle sphere (1,025 vertices a ring) shades 2.0
//! vertices a triangle, twice the 1.0 its segments need.
//!
//! The cure renumbers the vertices, leaving the triangles and their order alone (so the image
//! and the rasteriser's work are unchanged): walking the indices in draw order, a vertex's new
//! number is given at its first use, in the cache entry that nothing resident still needs
//! and that no vertex already numbered claims within the next few indices (`LOOKAHEAD`) of
//! the segment. On the sphere that reaches the bound, 1.01 vertices a triangle. A GPU's
//! post-transform cache is keyed by reuse, not by the index values, so this is done for CPU
//! devices only.

use crate::scene::Mesh;

/// Indices a segment of llvmpipe's draw module holds (a whole number of triangles).
const SEGMENT: usize = 1023;
/// Entries of its direct-mapped vertex cache.
const CACHE: usize = 256;
/// How far ahead (in indices) a new number avoids the entries of vertices already numbered:
/// a strip's vertex is reused within about four triangles.
const LOOKAHEAD: usize = 12;

/// The new numbers of `mesh`'s vertices ([`renumber`]) where it is big enough to matter
/// (three segments or more) and they save a twentieth of the vertices shaded or more; `None`
/// to keep its numbering.
pub(crate) fn better(mesh: &Mesh) -> Option<Vec<u32>> {
    if mesh.indices.len() < 3 * SEGMENT {
        return None;
    }
    let number = renumber(&mesh.indices, mesh.positions.len())?;
    let after = shaded_as(&mesh.indices, |i| number[i as usize]);
    (20 * after <= 19 * shaded(&mesh.indices)).then_some(number)
}

/// `src`, vertices of `elem` bytes each, written into `dst` at their new numbers (in order
/// without `number`).
pub(crate) fn scatter(dst: &mut [u8], src: &[u8], elem: usize, number: Option<&[u32]>) {
    match number {
        None => dst.copy_from_slice(src),
        Some(number) => {
            for (v, texel) in src.chunks_exact(elem).enumerate() {
                let at = number[v] as usize * elem;
                dst[at..at + elem].copy_from_slice(texel);
            }
        }
    }
}

/// `src`'s vertices converted by `write` into `elem` bytes each, in `dst` at their new
/// numbers (in order without `number`): a stream whose GPU format is not its source's,
/// written with no converted copy of the mesh.
pub(crate) fn scatter_with<T>(
    dst: &mut [u8],
    src: &[T],
    elem: usize,
    number: Option<&[u32]>,
    write: impl Fn(&T, &mut [u8]),
) {
    for (v, x) in src.iter().enumerate() {
        let at = number.map_or(v, |n| n[v] as usize) * elem;
        write(x, &mut dst[at..at + elem]);
    }
}

/// How many vertices llvmpipe's draw module shades for `indices` (the cache model above).
pub(crate) fn shaded(indices: &[u32]) -> usize {
    shaded_as(indices, |i| i)
}

/// [`shaded`] for `indices` renumbered by `number`.
fn shaded_as(indices: &[u32], number: impl Fn(u32) -> u32) -> usize {
    let mut count = 0;
    for segment in indices.chunks(SEGMENT) {
        let mut cache = [u32::MAX; CACHE];
        for &i in segment {
            let i = number(i);
            let slot = &mut cache[i as usize % CACHE];
            if *slot != i {
                *slot = i;
                count += 1;
            }
        }
    }
    count
}

/// The new number of each of `vertex_count` vertices for `indices`, a permutation; vertices
/// no index names keep the numbers left over. `None` where an index is `vertex_count` or more
/// (a mesh that failed `Mesh::validate`).
pub(crate) fn renumber(indices: &[u32], vertex_count: usize) -> Option<Vec<u32>> {
    if indices.iter().any(|&i| i as usize >= vertex_count) {
        return None;
    }
    // The next use of each index position within its segment (MAX: none).
    let mut next = vec![usize::MAX; indices.len()];
    let mut later = vec![usize::MAX; vertex_count];
    for p in (0..indices.len()).rev() {
        let v = indices[p] as usize;
        let segment_end = (p / SEGMENT + 1) * SEGMENT;
        next[p] = if later[v] < segment_end { later[v] } else { usize::MAX };
        later[v] = p;
    }
    const NONE: u32 = u32::MAX;
    let mut number = vec![NONE; vertex_count];
    // Numbers are handed out entry by entry: entry e's k-th number is e + 256·k.
    let mut taken = [0usize; CACHE];
    let mut resident_next = [usize::MAX; CACHE];
    let mut claimed = [0u32; CACHE];
    let mut from = 0;
    let entry_of = |n: u32| n as usize % CACHE;
    for p in 0..indices.len() {
        let segment_end = ((p / SEGMENT + 1) * SEGMENT).min(indices.len());
        let window = |p: usize| p + 1..(p + LOOKAHEAD + 1).min(segment_end);
        if p % SEGMENT == 0 {
            resident_next = [usize::MAX; CACHE];
            claimed = [0; CACHE];
            for q in window(p) {
                let n = number[indices[q] as usize];
                if n != NONE {
                    claimed[entry_of(n)] += 1;
                }
            }
        } else {
            let n = number[indices[p] as usize];
            if n != NONE {
                claimed[entry_of(n)] -= 1;
            }
            let q = p + LOOKAHEAD;
            if q < segment_end {
                let n = number[indices[q] as usize];
                if n != NONE {
                    claimed[entry_of(n)] += 1;
                }
            }
        }
        let v = indices[p] as usize;
        if number[v] == NONE {
            let mut best: Option<(usize, (u32, usize))> = None;
            for k in 0..CACHE {
                let e = (from + k) % CACHE;
                if e + taken[e] * CACHE >= vertex_count {
                    continue;
                }
                let free = resident_next[e] == usize::MAX || resident_next[e] < p;
                if free && claimed[e] == 0 {
                    best = Some((e, (0, 0)));
                    break;
                }
                // Fewest claims first, then the resident needed last.
                let score = (u32::MAX - claimed[e], if free { usize::MAX } else { resident_next[e] });
                if best.is_none_or(|(_, s)| score > s) {
                    best = Some((e, score));
                }
            }
            // Some entry has a number left: fewer vertices are numbered than there are numbers.
            let (e, _) = best?;
            number[v] = (e + taken[e] * CACHE) as u32;
            taken[e] += 1;
            from = (e + 1) % CACHE;
            claimed[e] += window(p).filter(|&q| indices[q] as usize == v).count() as u32;
        }
        resident_next[entry_of(number[v])] = next[p];
    }
    // Vertices no triangle uses take the numbers left, in order.
    let mut spare: Vec<u32> = (0..CACHE)
        .flat_map(|e| (taken[e]..).map(move |k| e + k * CACHE).take_while(move |&n| n < vertex_count))
        .map(|n| n as u32)
        .collect();
    spare.sort_unstable();
    let mut spare = spare.into_iter();
    for n in number.iter_mut().filter(|n| **n == NONE) {
        *n = spare.next()?;
    }
    Some(number)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of `rings` rows of `per_ring` vertices, two triangles a quad, row by row.
    fn rings(per_ring: u32, rows: u32) -> Vec<u32> {
        let mut idx = Vec::new();
        for r in 0..rows - 1 {
            for k in 0..per_ring - 1 {
                let (a, b) = (r * per_ring + k, (r + 1) * per_ring + k);
                idx.extend([a, b, a + 1, a + 1, b, b + 1]);
            }
        }
        idx
    }

    fn is_permutation(n: &[u32]) -> bool {
        let mut seen = vec![false; n.len()];
        n.iter().all(|&v| (v as usize) < n.len() && !std::mem::replace(&mut seen[v as usize], true))
    }

    #[test]
    fn rings_of_257_thrash_the_cache_and_renumbered_do_not() {
        let idx = rings(257, 40);
        let count = 257 * 40;
        let before = shaded(&idx);
        let number = renumber(&idx, count).unwrap();
        assert!(is_permutation(&number));
        let after = shaded_as(&idx, |i| number[i as usize]);
        let triangles = idx.len() / 3;
        // Each segment must shade its own vertices once: about one a triangle on a strip.
        assert!(before as f64 > 1.8 * triangles as f64, "{before} for {triangles} triangles");
        assert!((after as f64) < 1.05 * triangles as f64, "{after} for {triangles} triangles");
    }

    /// lamina's own UV sphere walks each meridian ring by ring: with 256 segments (257
    /// vertices a ring) every step lands in the entry of the vertex before it.
    #[test]
    fn a_uv_sphere_of_256_segments_is_renumbered() {
        let m = crate::scene::shapes::uv_sphere("sphere", 1.0, 256, 24);
        let before = shaded(&m.indices);
        let number = better(&m).expect("renumbered");
        assert!(is_permutation(&number));
        let after = shaded_as(&m.indices, |i| number[i as usize]);
        // Measured: 23,843 vertices shaded before, 7,256 after, for 11,776 triangles.
        assert!(3 * after < before, "{before} -> {after}");
        // A 64-segment sphere (65 a ring) does not collide: left as it is.
        assert!(better(&crate::scene::shapes::uv_sphere("sphere", 1.0, 64, 32)).is_none());
    }

    #[test]
    fn unused_vertices_get_the_numbers_left() {
        let number = renumber(&[5, 3, 9], 12).unwrap();
        assert!(renumber(&[5, 3, 12], 12).is_none(), "an index out of range");
        assert!(is_permutation(&number));
        assert_eq!(shaded_as(&[5, 3, 9], |i| number[i as usize]), 3);
    }
}
