//! A bounding-volume hierarchy over triangles (median split on the longest axis of the
//! centroids), so a ray can be cast through a million triangles in microseconds.
//!
//! It knows triangles only as three corners each ([`Triangles`]): the reference builds it
//! over its world-space triangles with their attributes, the baker over a bare indexed mesh,
//! and each tests its own triangles in the leaves ([`Bvh::walk`]).

use glam::DVec3;

use super::{Hit, Tri};

/// What the hierarchy is built over: a count of triangles and each one's corners.
pub(crate) trait Triangles: Sync {
    /// How many triangles.
    fn count(&self) -> usize;
    /// The corners of triangle `i`.
    fn corners(&self, i: usize) -> [DVec3; 3];
}

impl Triangles for [Tri] {
    fn count(&self) -> usize {
        self.len()
    }
    fn corners(&self, i: usize) -> [DVec3; 3] {
        self[i].p
    }
}

#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: DVec3,
    hi: DVec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb { lo: DVec3::splat(f64::INFINITY), hi: DVec3::splat(f64::NEG_INFINITY) };

    fn grow(self, p: DVec3) -> Aabb {
        Aabb { lo: self.lo.min(p), hi: self.hi.max(p) }
    }

    /// Slab test; returns whether the ray enters the box before `t_max`.
    fn hit(&self, origin: DVec3, inv_dir: DVec3, t_max: f64) -> bool {
        let t0 = (self.lo - origin) * inv_dir;
        let t1 = (self.hi - origin) * inv_dir;
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element();
        near <= far && far >= 0.0 && near <= t_max
    }
}

enum Node {
    Leaf { bounds: Aabb, first: usize, count: usize },
    Inner { bounds: Aabb, left: usize, right: usize },
}

/// The hierarchy: nodes plus a permutation of triangle indices.
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    order: Vec<usize>,
}

const LEAF_SIZE: usize = 4;

impl Bvh {
    pub(crate) fn build<T: Triangles + ?Sized>(tris: &T) -> Bvh {
        let n = tris.count();
        let mut bvh = Bvh { nodes: Vec::with_capacity(n / 2 + 1), order: (0..n).collect() };
        if n > 0 {
            let centroids: Vec<DVec3> = (0..n)
                .map(|i| {
                    let [a, b, c] = tris.corners(i);
                    (a + b + c) / 3.0
                })
                .collect();
            bvh.split(tris, &centroids, 0, n);
        }
        bvh
    }

    fn split<T: Triangles + ?Sized>(&mut self, tris: &T, centroids: &[DVec3], first: usize, count: usize) -> usize {
        let items = &mut self.order[first..first + count];
        let bounds = items.iter().flat_map(|&i| tris.corners(i)).fold(Aabb::EMPTY, Aabb::grow);
        let index = self.nodes.len();
        if count <= LEAF_SIZE {
            self.nodes.push(Node::Leaf { bounds, first, count });
            return index;
        }
        let c = items.iter().fold(Aabb::EMPTY, |b, &i| b.grow(centroids[i]));
        let extent = c.hi - c.lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        // A median split needs only the median in place, not a sorted list: linear time a level.
        let half = count / 2;
        items.select_nth_unstable_by(half, |&a, &b| centroids[a][axis].total_cmp(&centroids[b][axis]));
        self.nodes.push(Node::Leaf { bounds, first, count }); // placeholder, replaced below
        let left = self.split(tris, centroids, first, half);
        let right = self.split(tris, centroids, first + half, count - half);
        self.nodes[index] = Node::Inner { bounds, left, right };
        index
    }

    /// Visits, nearest boxes not first but every box the ray enters before `t_max`, each
    /// triangle of the leaves it reaches: `leaf(i, &mut t_max)` tests triangle `i`, may lower
    /// `t_max` (a closest-hit search prunes with it) and returns `true` to stop the walk (an
    /// any-hit search stops at the first).
    pub(crate) fn walk(
        &self,
        origin: DVec3,
        dir: DVec3,
        mut t_max: f64,
        mut leaf: impl FnMut(usize, &mut f64) -> bool,
    ) {
        // 1/0 = ∞ makes the slab test 0·∞ = NaN for a ray that lies in a box's face (an
        // axis-aligned ray from an axis-aligned vertex): a tiny stand-in keeps it finite.
        let inv = DVec3::from_array(dir.to_array().map(|d| 1.0 / if d == 0.0 { 1e-300 } else { d }));
        let mut stack = [0usize; 64];
        let mut top = usize::from(!self.nodes.is_empty());
        while top > 0 {
            top -= 1;
            match &self.nodes[stack[top]] {
                Node::Leaf { bounds, first, count } => {
                    if bounds.hit(origin, inv, t_max) {
                        for &i in &self.order[*first..first + count] {
                            if leaf(i, &mut t_max) {
                                return;
                            }
                        }
                    }
                }
                Node::Inner { bounds, left, right } => {
                    if bounds.hit(origin, inv, t_max) {
                        stack[top] = *left;
                        stack[top + 1] = *right;
                        top += 2;
                    }
                }
            }
        }
    }

    /// The nearest hit with distance in `[t_min, ∞)`.
    pub(crate) fn intersect(&self, tris: &[Tri], origin: DVec3, dir: DVec3, t_min: f64) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        self.walk(origin, dir, f64::INFINITY, |i, t_max| {
            let t = &tris[i];
            if let Some(h) = intersect_triangle(t.p, i, origin, dir, t_min, t.double_sided) {
                if h.t < *t_max {
                    *t_max = h.t;
                    best = Some(h);
                }
            }
            false
        });
        best
    }

    /// Whether any triangle (from either side) that `accept`s its hit lies along the ray
    /// between `t_min` and `t_max`; stops at the first.
    pub(crate) fn any_hit(
        &self,
        tris: &[Tri],
        origin: DVec3,
        dir: DVec3,
        t_min: f64,
        t_max: f64,
        accept: &mut dyn FnMut(&Hit) -> bool,
    ) -> bool {
        let mut found = false;
        self.walk(origin, dir, t_max, |i, t_max| {
            found =
                intersect_triangle(tris[i].p, i, origin, dir, t_min, true).is_some_and(|h| h.t < *t_max && accept(&h));
            found
        });
        found
    }
}

/// Möller–Trumbore (watertight up to a 10⁻¹⁰ barycentric tolerance); back faces only when `both_sides` (double-sided materials, whose back
/// faces the GPU does not cull, and shadow rays: the shadow pass culls nothing).
pub(crate) fn intersect_triangle(
    p: [DVec3; 3],
    index: usize,
    origin: DVec3,
    dir: DVec3,
    t_min: f64,
    both_sides: bool,
) -> Option<Hit> {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let q = dir.cross(e2);
    let det = e1.dot(q);
    if det <= 1e-14 && !(both_sides && det < -1e-14) {
        return None; // back-facing or parallel
    }
    let s = origin - p[0];
    let b1 = s.dot(q) / det;
    let r = s.cross(e1);
    let b2 = dir.dot(r) / det;
    // A hair of tolerance closes the cracks rounding opens along shared edges: a ray through
    // an edge or a vertex hits at least one of the triangles there.
    const EDGE: f64 = 1e-10;
    if b1 < -EDGE || b2 < -EDGE || b1 + b2 > 1.0 + EDGE {
        return None;
    }
    let t = e2.dot(r) / det;
    (t >= t_min).then_some(Hit { tri: index, b1, b2, t })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Soup(Vec<[DVec3; 3]>);

    impl Triangles for Soup {
        fn count(&self) -> usize {
            self.0.len()
        }
        fn corners(&self, i: usize) -> [DVec3; 3] {
            self.0[i]
        }
    }

    #[test]
    fn an_axis_aligned_ray_in_a_boxs_face_still_finds_its_hit() {
        // Triangles in the plane x = 1 and the ray along -x from (2, 0, 0): its y and z are
        // exactly on the faces of the leaf boxes (0 = 0·∞ would be NaN in the slab test).
        let soup = Soup(
            (0..16)
                .map(|k| {
                    let y = k as f64 - 8.0;
                    [DVec3::new(1.0, y, 0.0), DVec3::new(1.0, y + 1.0, 0.0), DVec3::new(1.0, y, 1.0)]
                })
                .collect(),
        );
        let bvh = Bvh::build(&soup);
        let mut hits = 0;
        bvh.walk(DVec3::new(2.0, 0.0, 0.0), DVec3::NEG_X, f64::INFINITY, |i, _| {
            hits += usize::from(
                intersect_triangle(soup.0[i], i, DVec3::new(2.0, 0.0, 0.0), DVec3::NEG_X, 0.0, true).is_some(),
            );
            false
        });
        assert!(hits >= 1, "the ray through the shared vertex at (1, 0, 0) hit nothing");
    }
}
