//! Dense test meshes made in code: a sphere displaced by octaves of gradient noise and a
//! ridged "rock", at any resolution (a grid of `n`×`n` cells on each face of a cube, pushed
//! onto the sphere: 12·n² triangles, so `n` = 289 gives 1,002,252).
//!
//! They stand in for the lecture's scanned 4-million-triangle model: detail far finer than
//! any 1,000-triangle mesh can carry, on a closed surface with no uv layout of its own, so the
//! baker has to simplify, lay out an atlas and ray-cast, as it would for a scan.

use std::collections::HashMap;

use glam::{DVec3, Vec2, Vec3};

use crate::scene::Mesh;

/// Which dense surface to make.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DenseShape {
    /// The unit sphere, radius `1 + amplitude · fbm(direction)`: six octaves of gradient
    /// noise, lacunarity 2, gain 0.5, base frequency 3.
    NoisySphere {
        /// The displacement's amplitude (radius units); fbm stays within about ±1.
        amplitude: f64,
    },
    /// An ellipsoid (1 × 0.75 × 0.85) with ridged noise: sharp creases, for a harder bake.
    Rock {
        /// The ridges' amplitude (radius units).
        amplitude: f64,
    },
}

impl DenseShape {
    /// The displacement amplitude, radius units.
    pub fn amplitude(self) -> f64 {
        match self {
            DenseShape::NoisySphere { amplitude } | DenseShape::Rock { amplitude } => amplitude,
        }
    }

    fn radius_vector(self, dir: DVec3) -> DVec3 {
        match self {
            DenseShape::NoisySphere { amplitude } => dir * (1.0 + amplitude * fbm(dir * 3.0, 6, 1)),
            DenseShape::Rock { amplitude } => {
                let ridged = (0..5).fold((0.0, 1.0, 2.0), |(sum, gain, f), o| {
                    let r = 1.0 - gradient_noise(dir * f, 7 + o).abs();
                    (sum + gain * r * r, gain * 0.5, f * 2.0)
                });
                let lump = 0.15 * fbm(dir * 1.2, 3, 3);
                dir * DVec3::new(1.0, 0.75, 0.85) * (1.0 + lump + amplitude * (ridged.0 - 0.6))
            }
        }
    }
}

/// A closed dense mesh of 12·`n`² triangles: positions, area-weighted smooth normals, uvs all
/// zero (it has no layout: the baker makes one for the simplified mesh).
pub fn dense_mesh(name: &str, shape: DenseShape, n: u32) -> Mesh {
    let n = n.max(1);
    let mut index: HashMap<[u32; 3], u32> = HashMap::with_capacity(6 * (n as usize + 1).pow(2));
    let mut positions = Vec::new();
    let mut indices = Vec::with_capacity(36 * (n as usize).pow(2));
    let mut vertex = |lattice: [u32; 3]| -> u32 {
        *index.entry(lattice).or_insert_with(|| {
            // Equal-angle cube map: tan spreads the cells evenly over the sphere.
            let c = DVec3::from_array(
                lattice.map(|l| (std::f64::consts::FRAC_PI_4 * (2.0 * l as f64 / n as f64 - 1.0)).tan()),
            );
            positions.push(shape.radius_vector(c.normalize()).as_vec3());
            positions.len() as u32 - 1
        })
    };
    for axis in 0..3 {
        for side in [0, n] {
            let at = |i: u32, j: u32| {
                let mut l = [0; 3];
                l[axis] = side;
                l[(axis + 1) % 3] = i;
                l[(axis + 2) % 3] = j;
                l
            };
            for i in 0..n {
                for j in 0..n {
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)].map(&mut vertex);
                    indices.extend([q[0], q[1], q[2], q[0], q[2], q[3]]);
                }
            }
        }
    }
    // Outward winding: the face on the low side of each axis came out inward.
    for t in indices.chunks_exact_mut(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            t.swap(1, 2);
        }
    }
    let normals = area_weighted_normals(&positions, &indices);
    Mesh { name: name.into(), uvs: vec![Vec2::ZERO; positions.len()], positions, normals, indices, ..Mesh::default() }
}

/// Per vertex, the normalised sum of the (area-weighted) normals of its triangles.
pub(crate) fn area_weighted_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut sum = vec![DVec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize].as_dvec3());
        let area_normal = (b - a).cross(c - a);
        for &i in t {
            sum[i as usize] += area_normal;
        }
    }
    sum.into_iter().map(|s| s.try_normalize().unwrap_or(DVec3::Z).as_vec3()).collect()
}

/// Fractal sum of `octaves` of gradient noise (gain 0.5, lacunarity 2), divided by the sum
/// of the gains: within about ±1.
fn fbm(p: DVec3, octaves: u32, seed: u32) -> f64 {
    let gains: f64 = (0..octaves).map(|o| 0.5f64.powi(o as i32)).sum();
    (0..octaves).map(|o| 0.5f64.powi(o as i32) * gradient_noise(p * 2f64.powi(o as i32), seed + o)).sum::<f64>() / gains
}

/// Perlin's improved gradient noise: at each lattice corner a hashed gradient (one of the
/// 12 cube-edge directions), blended with the quintic fade. Zero at lattice points, within
/// about ±1.
fn gradient_noise(p: DVec3, seed: u32) -> f64 {
    let cell = p.floor();
    let f = p - cell;
    let fade = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    let base = cell.as_ivec3();
    let corner = |dx: i32, dy: i32, dz: i32| {
        let h = hash(base.x + dx, base.y + dy, base.z + dz, seed) % 12;
        const G: [[f64; 3]; 12] = [
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [1.0, -1.0, 0.0],
            [-1.0, -1.0, 0.0],
            [1.0, 0.0, 1.0],
            [-1.0, 0.0, 1.0],
            [1.0, 0.0, -1.0],
            [-1.0, 0.0, -1.0],
            [0.0, 1.0, 1.0],
            [0.0, -1.0, 1.0],
            [0.0, 1.0, -1.0],
            [0.0, -1.0, -1.0],
        ];
        DVec3::from_array(G[h as usize]).dot(f - DVec3::new(dx as f64, dy as f64, dz as f64))
    };
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), fade.x);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), fade.x);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), fade.x);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), fade.x);
    lerp(lerp(x00, x10, fade.y), lerp(x01, x11, fade.y), fade.z)
}

/// A 32-bit integer hash of a lattice point (xorshift-multiply finaliser).
fn hash(x: i32, y: i32, z: i32, seed: u32) -> u32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ (z as u32).wrapping_mul(0xcb1a_b31f)
        ^ seed.wrapping_mul(0x9e37_79b9);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_is_closed_outward_and_of_the_stated_size() {
        let m = dense_mesh("s", DenseShape::NoisySphere { amplitude: 0.0 }, 8);
        assert_eq!(m.triangle_count(), 12 * 64);
        assert_eq!(m.positions.len(), 6 * 64 + 2, "the cube's edges are shared, not duplicated");
        m.validate().unwrap();
        // Closed: every edge is used by exactly two triangles, once in each direction.
        let mut edges = HashMap::new();
        for t in m.indices.chunks_exact(3) {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert!(edges.iter().all(|(&(a, b), &c)| c == 1 && edges.get(&(b, a)) == Some(&1)));
        // Outward: the normals point away from the centre; on the sphere, radial.
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((p.length() - 1.0).abs() < 1e-6);
            assert!(p.normalize().dot(*n) > 0.99);
        }
    }

    #[test]
    fn noise_displaces_within_the_amplitude() {
        let m = dense_mesh("s", DenseShape::NoisySphere { amplitude: 0.05 }, 24);
        let r: Vec<f32> = m.positions.iter().map(|p| p.length()).collect();
        let (lo, hi) = r.iter().fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo >= 0.945 && hi <= 1.055, "{lo}..{hi}");
        assert!(hi - lo > 0.03, "the noise must actually displace ({lo}..{hi})");
        let rock = dense_mesh("r", DenseShape::Rock { amplitude: 0.1 }, 16);
        rock.validate().unwrap();
    }
}
