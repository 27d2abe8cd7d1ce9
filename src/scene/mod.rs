//! What to draw: meshes, materials (maps + factors), textures, lights, a camera.
//!
//! A [`Scene`] is plain CPU data. It knows nothing about Vulkan; the `render` layer decides
//! what of it needs uploading (for example, tangents only for meshes whose material has a
//! normal map) and the `reference` layer evaluates the same data on the CPU in f64.

pub mod builtin;
pub mod procedural;
pub mod shapes;
pub mod tangent;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};

/// How the texel bytes of a [`Texture`] are to be interpreted.
///
/// Colour maps (diffuse, specular colour, emission, ambient) are authored in sRGB and must be
/// decoded to linear before shading; data maps (normal, height, gloss) are linear and must
/// *never* be sRGB-decoded — decoding a normal map bends every normal towards the origin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Sampled through an `_SRGB` format: the hardware decodes to linear.
    Srgb,
    /// Sampled through a `_UNORM` format: bytes / 255.
    Linear,
}

/// An RGBA8 image with its colour space.
#[derive(Clone, Debug)]
pub struct Texture {
    /// For debug names and error messages.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Row-major RGBA8, `width * height * 4` bytes, first row at v = 0.
    pub rgba8: Vec<u8>,
    /// How to decode the bytes.
    pub color_space: ColorSpace,
}

impl Texture {
    /// A texture from raw RGBA8 bytes; the length must match the size.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba8: Vec<u8>,
        color_space: ColorSpace,
    ) -> crate::Result<Self> {
        let name = name.into();
        if width == 0 || height == 0 || rgba8.len() != width as usize * height as usize * 4 {
            return Err(crate::Error::invalid(
                "texture",
                format!(
                    "`{name}` is {width}x{height} but holds {} bytes (expected {})",
                    rgba8.len(),
                    width as usize * height as usize * 4
                ),
            ));
        }
        Ok(Self { name, width, height, rgba8, color_space })
    }

    /// A 1×1 texture of one texel; the closed-form tests use these.
    pub fn solid(name: impl Into<String>, texel: [u8; 4], color_space: ColorSpace) -> Self {
        Self { name: name.into(), width: 1, height: 1, rgba8: texel.to_vec(), color_space }
    }

    /// The texel at integer coordinates, wrapped (repeat).
    pub fn texel(&self, x: i64, y: i64) -> [u8; 4] {
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.rem_euclid(self.height as i64) as usize;
        let i = (y * self.width as usize + x) * 4;
        [self.rgba8[i], self.rgba8[i + 1], self.rgba8[i + 2], self.rgba8[i + 3]]
    }
}

/// Triangle mesh in object space. Attributes are per vertex, `indices` three per triangle.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// For debug names and error messages.
    pub name: String,
    /// Object-space positions.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position (v = 0 is the first texture row).
    pub uvs: Vec<Vec2>,
    /// MikkTSpace tangents, `xyz` unit tangent and `w` = ±1 handedness, so that the
    /// bitangent is `w · cross(n, t)`. Empty until [`Mesh::with_tangents`] is called.
    pub tangents: Vec<Vec4>,
    /// Triangle list.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks the invariants the GPU and the reference rely on: matching attribute counts,
    /// in-range indices, finite values. Returns an error naming the mesh and the fault.
    pub fn validate(&self) -> crate::Result<()> {
        let n = self.positions.len();
        let fail = |m: String| Err(crate::Error::invalid("mesh", format!("`{}`: {m}", self.name)));
        if n == 0 || self.indices.is_empty() {
            return fail("has no triangles".into());
        }
        if self.normals.len() != n || self.uvs.len() != n {
            return fail(format!("{n} positions but {} normals and {} uvs", self.normals.len(), self.uvs.len()));
        }
        if !self.tangents.is_empty() && self.tangents.len() != n {
            return fail(format!("{n} positions but {} tangents", self.tangents.len()));
        }
        if self.indices.len() % 3 != 0 {
            return fail(format!("{} indices is not a multiple of 3", self.indices.len()));
        }
        if let Some(i) = self.indices.iter().find(|&&i| i as usize >= n) {
            return fail(format!("index {i} out of range (0..{n})"));
        }
        let finite = self.positions.iter().all(|p| p.is_finite())
            && self.normals.iter().all(|v| v.is_finite())
            && self.uvs.iter().all(|v| v.is_finite());
        if !finite {
            return fail("has a non-finite position, normal or uv".into());
        }
        Ok(())
    }

    /// Object-space axis-aligned bounds `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }
}

/// A surface's factors and maps, following the shading equation in `DESIGN.md`.
#[derive(Clone, Debug)]
pub struct Material {
    /// For debug names.
    pub name: String,
    /// `k_d` factor (linear RGB), multiplied with the diffuse map.
    pub diffuse_color: Vec3,
    /// `k_s` (linear RGB).
    pub specular_color: Vec3,
    /// `k_a` factor (linear RGB); times the diffuse map's texel, times the scene's `L_a`.
    pub ambient_color: Vec3,
    /// Phong exponent `α`.
    pub shininess: f32,
    /// Diffuse (albedo) map, sRGB.
    pub diffuse_map: Option<Arc<Texture>>,
    /// Tangent-space normal map, linear: `n = 2·texel − 1`.
    pub normal_map: Option<Arc<Texture>>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            diffuse_color: Vec3::splat(0.8),
            specular_color: Vec3::splat(0.0),
            ambient_color: Vec3::splat(0.8),
            shininess: 32.0,
            diffuse_map: None,
            normal_map: None,
        }
    }
}

impl Material {
    /// Whether shading this material needs per-vertex tangents.
    pub fn needs_tangents(&self) -> bool {
        self.normal_map.is_some()
    }
}

/// A light source. Colours are linear RGB radiance already multiplied by intensity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Parallel light travelling along `direction` (world space, need not be unit).
    Directional {
        /// Direction the light travels (from the light towards the scene).
        direction: Vec3,
        /// `L_d`, the diffuse radiance.
        diffuse: Vec3,
        /// `L_s`, the specular radiance.
        specular: Vec3,
    },
}

/// A perspective camera looking from `eye` at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World-space position.
    pub eye: Vec3,
    /// World-space point looked at.
    pub target: Vec3,
    /// World-space up hint.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near plane distance (reversed-Z with an infinite far plane).
    pub near: f32,
}

impl Camera {
    /// World → view matrix (right-handed, camera looks down −Z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// View → clip for Vulkan: depth in [0, 1] with reversed Z (near → 1, infinity → 0),
    /// which spreads float precision evenly over distance. Y is flipped by the viewport.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_infinite_reverse_rh(self.fov_y, aspect, self.near)
    }
}

/// One mesh placed in the world with one material.
#[derive(Clone, Debug)]
pub struct Object {
    /// Shared geometry.
    pub mesh: Arc<Mesh>,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Object → world.
    pub transform: Mat4,
}

/// Everything needed to render one image.
#[derive(Clone, Debug)]
pub struct Scene {
    /// For stats and error messages.
    pub name: String,
    /// The view.
    pub camera: Camera,
    /// Light sources (at most [`MAX_LIGHTS`]).
    pub lights: Vec<Light>,
    /// `L_a`, the ambient light (linear RGB).
    pub ambient_light: Vec3,
    /// Clear colour (linear RGB).
    pub background: Vec3,
    /// Materials referenced by index from objects.
    pub materials: Vec<Material>,
    /// What to draw.
    pub objects: Vec<Object>,
}

/// Lights beyond this count are rejected; the frame uniform holds a fixed-size array.
pub const MAX_LIGHTS: usize = 8;

impl Scene {
    /// Checks references and counts before anything reaches the GPU.
    pub fn validate(&self) -> crate::Result<()> {
        if self.lights.len() > MAX_LIGHTS {
            return Err(crate::Error::invalid(
                "scene",
                format!("`{}` has {} lights; at most {MAX_LIGHTS} are supported", self.name, self.lights.len()),
            ));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.material >= self.materials.len() {
                return Err(crate::Error::invalid(
                    "scene",
                    format!("object {i} uses material {} but there are {}", o.material, self.materials.len()),
                ));
            }
            if !o.transform.is_finite() {
                return Err(crate::Error::invalid("scene", format!("object {i} has a non-finite transform")));
            }
            o.mesh.validate()?;
            if self.materials[o.material].needs_tangents() && o.mesh.tangents.is_empty() {
                return Err(crate::Error::invalid(
                    "scene",
                    format!(
                        "object {i}: material `{}` has a normal map but mesh `{}` has no tangents (call Mesh::with_tangents)",
                        self.materials[o.material].name, o.mesh.name
                    ),
                ));
            }
        }
        Ok(())
    }
}
