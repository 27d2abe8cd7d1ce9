//! A bounding-volume hierarchy over world-space triangles (median split on the longest
//! axis), so the reference can cast a ray per pixel through thousands of triangles.

use glam::DVec3;

use super::{Hit, Tri};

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
    pub(crate) fn build(tris: &[Tri]) -> Bvh {
        let mut bvh = Bvh { nodes: Vec::new(), order: (0..tris.len()).collect() };
        if !tris.is_empty() {
            let centroids: Vec<DVec3> = tris.iter().map(|t| (t.p[0] + t.p[1] + t.p[2]) / 3.0).collect();
            bvh.split(tris, &centroids, 0, tris.len());
        }
        bvh
    }

    fn split(&mut self, tris: &[Tri], centroids: &[DVec3], first: usize, count: usize) -> usize {
        let items = &mut self.order[first..first + count];
        let bounds = items.iter().flat_map(|&i| tris[i].p).fold(Aabb::EMPTY, Aabb::grow);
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
        items.sort_by(|&a, &b| centroids[a][axis].total_cmp(&centroids[b][axis]));
        self.nodes.push(Node::Leaf { bounds, first, count }); // placeholder, replaced below
        let half = count / 2;
        let left = self.split(tris, centroids, first, half);
        let right = self.split(tris, centroids, first + half, count - half);
        self.nodes[index] = Node::Inner { bounds, left, right };
        index
    }

    /// The nearest hit with distance in `[t_min, ∞)`.
    pub(crate) fn intersect(&self, tris: &[Tri], origin: DVec3, dir: DVec3, t_min: f64) -> Option<Hit> {
        let inv = dir.recip();
        let mut best: Option<Hit> = None;
        let mut stack = Vec::with_capacity(64);
        if !self.nodes.is_empty() {
            stack.push(0);
        }
        while let Some(n) = stack.pop() {
            let t_max = best.map_or(f64::INFINITY, |h| h.t);
            match &self.nodes[n] {
                Node::Leaf { bounds, first, count } => {
                    if !bounds.hit(origin, inv, t_max) {
                        continue;
                    }
                    for &i in &self.order[*first..first + count] {
                        if let Some(h) = intersect_tri(&tris[i], i, origin, dir, t_min, false) {
                            if best.is_none_or(|b| h.t < b.t) {
                                best = Some(h);
                            }
                        }
                    }
                }
                Node::Inner { bounds, left, right } => {
                    if bounds.hit(origin, inv, t_max) {
                        stack.push(*left);
                        stack.push(*right);
                    }
                }
            }
        }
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
        let inv = dir.recip();
        let mut stack = Vec::with_capacity(64);
        if !self.nodes.is_empty() {
            stack.push(0);
        }
        while let Some(n) = stack.pop() {
            match &self.nodes[n] {
                Node::Leaf { bounds, first, count } => {
                    if !bounds.hit(origin, inv, t_max) {
                        continue;
                    }
                    for &i in &self.order[*first..first + count] {
                        if let Some(h) = intersect_tri(&tris[i], i, origin, dir, t_min, true) {
                            if h.t < t_max && accept(&h) {
                                return true;
                            }
                        }
                    }
                }
                Node::Inner { bounds, left, right } => {
                    if bounds.hit(origin, inv, t_max) {
                        stack.push(*left);
                        stack.push(*right);
                    }
                }
            }
        }
        false
    }
}

/// Möller–Trumbore; back faces only for double-sided materials (the GPU culls the rest) or
/// when `both_sides` (shadow rays: the shadow pass culls nothing).
fn intersect_tri(tri: &Tri, index: usize, origin: DVec3, dir: DVec3, t_min: f64, both_sides: bool) -> Option<Hit> {
    let e1 = tri.p[1] - tri.p[0];
    let e2 = tri.p[2] - tri.p[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det <= 1e-14 && !((tri.double_sided || both_sides) && det < -1e-14) {
        return None; // back-facing or parallel
    }
    let s = origin - tri.p[0];
    let b1 = s.dot(p) / det;
    let q = s.cross(e1);
    let b2 = dir.dot(q) / det;
    if b1 < 0.0 || b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = e2.dot(q) / det;
    (t >= t_min).then_some(Hit { tri: index, b1, b2, t })
}
