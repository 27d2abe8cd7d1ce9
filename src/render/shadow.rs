//! Shadow maps: each shadow-casting light's map fitted to the frame, the maps themselves
//! (resident with the prepared scene), and the depth-only passes that fill them.
//!
//! # Fitting
//!
//! * **Directional** lights get an orthographic map per cascade. The camera's view range,
//!   from its near plane to the farthest visible receiver, is split by the practical scheme
//!   (a 0.75 blend of logarithmic and uniform splits). Each cascade's box is the bounding
//!   sphere of its slice of the view frustum, so its size does not change as the camera
//!   turns. With one cascade the receivers' own bounding sphere is used when it is smaller.
//!   The radius is rounded up to one of 8 steps per octave and the centre snapped to whole
//!   texels in the light's frame, so a moving camera moves the map by whole texels: no
//!   shimmer. The box reaches back toward the light to every caster above it, and the pass
//!   clamps depth, so a caster outside the box still shadows.
//! * **Spot** lights get one perspective map covering the cone.
//! * **Point** lights get a cube: six faces (90° plus a guard band) built from the cube-map conventions of
//!   [`super::constants::cube`], so a lookup direction lands on the texel the face rendered.
//!
//! Spot and point maps span from the nearest to the farthest object around the light.
//!
//! # Skipping
//!
//! A map is rendered again only when what it holds would change. Its content key hashes its
//! projections and, for every caster drawn into it, the object, its transform and its mesh.
//! Objects outside a view's volume are not drawn into it.
//!
//! A flat, single-sided caster (a wall, a floor: every vertex on one plane) with the light on
//! one side of it and every receiver the camera sees wholly on that side cannot shadow
//! anything: a ray from a receiver to the light never reaches the plane, and the caster does
//! not shadow itself. Such casters are left out of the light's passes ([`idle_casters`]); the
//! `match` reference leaves them out of its maps too. In `showcase` that is the brick wall,
//! which filled the sun's 2048² map (the pass, re-rendered each frame at 1024×768: 11.8 ms
//! with it, 9.0 without); the sphere in front of it still casts its shadow on it.

use std::hash::{Hash, Hasher};

use ash::vk;
use glam::{DMat4, DVec3, DVec4, Mat4, Vec4};

use super::constants::{cube, set2};
use super::draws::DrawList;
use super::gpu_scene::GpuScene;
use super::uniforms::packed_lights;
use crate::error::Result;
use crate::scene::{Light, MAX_LIGHTS, Mesh, Scene, Shadow};
use crate::vk::Context;
use crate::vk::descriptor::{Binding, BindingKind, DescriptorSet, Resource, Sampler, SamplerDesc, SetDesc, SetLayout};
use crate::vk::memory::{Image, ImageDesc};

/// The depth format of every shadow map.
pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The sampler every shadow map is read through: linear depth compare (2×2 PCF per
/// lookup), no mips, 1 (lit) outside the map.
pub(crate) const SHADOW_SAMPLER: SamplerDesc = SamplerDesc {
    address: vk::SamplerAddressMode::CLAMP_TO_BORDER,
    linear: true,
    mipmaps: false,
    mip_linear: false,
    anisotropy: 1,
    lod_bias_256: 0,
    compare: true,
};

/// Bytes of one `ShadowSlot` in the frame uniforms (std140): 6 mat4 + 3 vec4.
pub const SLOT_UNIFORM_SIZE: usize = 6 * 64 + 3 * 16;

/// The split weight of the practical scheme: 1 is logarithmic, 0 uniform.
const SPLIT_LAMBDA: f64 = 0.75;

/// Names of the cube faces, for pass labels.
const FACE_NAMES: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];

/// One layer of a light's map: what its pass renders through.
#[derive(Clone, Debug)]
pub(crate) struct ShadowView {
    /// The layer (cascade, cube face; 0 for a spot light).
    pub layer: u32,
    /// Eye space → the layer's clip space (what the shaders use).
    pub view_proj: Mat4,
    /// World → the layer's clip space: what the map's contents depend on (a camera move
    /// changes `view_proj`, not the depths).
    pub world: Mat4,
    /// World-space culling planes of the layer's volume (`plane · (p, 1) ≥ 0` inside).
    pub planes: [Vec4; 6],
    /// The pass's label for timings, e.g. `shadow L0 cascade 1`.
    pub label: String,
}

/// What the shaders read about one light's map (`ShadowSlot` in `bindings.glsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SlotUniform {
    /// Per layer: eye space → clip.
    pub view_proj: [Mat4; 6],
    /// Directional: the view depth where each cascade ends; spot: effectively infinite; point:
    /// the faces' depth constants `a`, `b` (`depth = a + b / z`) and `tan(fov / 2)`.
    pub splits: [f32; 4],
    /// Per layer (the first 4): world size of one texel per unit of clip w.
    pub texel: [f32; 4],
    /// Bias (texels), normal offset (texels), size, layers.
    pub params: [f32; 4],
}

impl SlotUniform {
    /// Appends the std140 words.
    pub fn write(&self, out: &mut Vec<u8>) {
        for m in &self.view_proj {
            out.extend(m.to_cols_array().iter().flat_map(|f| f.to_le_bytes()));
        }
        for v in [self.splits, self.texel, self.params] {
            out.extend(v.iter().flat_map(|f| f.to_le_bytes()));
        }
    }
}

/// One shadow-casting light, fitted to a frame.
#[derive(Clone, Debug)]
pub(crate) struct SlotFit {
    /// Its packed light slot.
    pub slot: usize,
    /// The light.
    pub light: Light,
    /// A cube map (point light).
    pub cube: bool,
    /// Its settings.
    pub shadow: Shadow,
    /// Its layers, each rendered by one pass.
    pub views: Vec<ShadowView>,
    /// What the shaders read.
    pub uniform: SlotUniform,
}

impl SlotFit {
    /// Layers of its map.
    pub fn layers(&self) -> u32 {
        if self.cube { 6 } else { self.views.len().max(1) as u32 }
    }
}

/// The packed slots of the lights that cast shadows, with their light and settings.
pub(crate) fn casting_slots(scene: &Scene) -> Vec<(usize, Light, Shadow)> {
    packed_lights(scene).into_iter().enumerate().filter_map(|(i, l)| l.shadow().map(|s| (i, l, *s))).collect()
}

/// Whether any light casts shadows.
pub fn any(scene: &Scene) -> bool {
    scene.lights.iter().any(|l| l.shadow().is_some())
}

/// A world-space bounding sphere.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sphere {
    pub center: DVec3,
    pub radius: f64,
}

/// The bounding sphere of the slice `[d0, d1]` of a view frustum (distances along the view
/// axis), its centre on the axis: the smallest such sphere through the slice's corners.
pub(crate) fn slice_sphere(eye: DVec3, forward: DVec3, tan_diag: f64, d0: f64, d1: f64) -> Sphere {
    // A corner at distance d lies d·tan_diag off the axis. The centre x where the near and far
    // corners are equally far: (x − d0)² + (d0 t)² = (d1 − x)² + (d1 t)².
    let t2 = tan_diag * tan_diag;
    let x = ((d0 + d1) * (1.0 + t2) / 2.0).min(d1);
    let r = ((x - d0).powi(2) + d0 * d0 * t2).max((d1 - x).powi(2) + d1 * d1 * t2).sqrt();
    Sphere { center: eye + forward * x, radius: r }
}

/// The far ends of `n` cascades over `[near, far]` (practical split scheme).
pub(crate) fn cascade_splits(near: f64, far: f64, n: u32) -> Vec<f64> {
    (1..=n)
        .map(|i| {
            let f = f64::from(i) / f64::from(n);
            SPLIT_LAMBDA * near * (far / near).powf(f) + (1.0 - SPLIT_LAMBDA) * (near + (far - near) * f)
        })
        .collect()
}

/// `r` rounded up to one of 8 steps per octave, so small changes of the view range leave
/// the map's size (and so its texel grid) unchanged.
pub(crate) fn quantize_radius(r: f64) -> f64 {
    ((8.0 * r.max(1e-9).log2()).ceil() / 8.0).exp2()
}

/// The rotation into a directional light's frame (looking along `dir`).
fn light_rotation(dir: DVec3) -> DMat4 {
    let up = if dir.normalize().y.abs() > 0.99 { DVec3::X } else { DVec3::Y };
    DMat4::look_to_rh(DVec3::ZERO, dir.normalize(), up)
}

/// The planes (`plane · (p, 1) ≥ 0` inside) of a clip space with depth in [0, 1].
fn planes(m: &Mat4) -> [Vec4; 6] {
    let r = |i: usize| m.row(i);
    let n = |p: Vec4| p / p.truncate().length().max(f32::MIN_POSITIVE);
    [r(3) + r(0), r(3) - r(0), r(3) + r(1), r(3) - r(1), r(2), r(3) - r(2)].map(n)
}

/// Whether a sphere touches the volume of `planes`.
pub(crate) fn touches(planes: &[Vec4; 6], s: &Sphere) -> bool {
    let c = s.center.as_vec3();
    planes.iter().all(|p| p.truncate().dot(c) + p.w >= -(s.radius as f32))
}

/// A matrix from its rows.
fn from_rows(r: [DVec4; 4]) -> DMat4 {
    DMat4::from_cols_array_2d(&[
        [r[0].x, r[1].x, r[2].x, r[3].x],
        [r[0].y, r[1].y, r[2].y, r[3].y],
        [r[0].z, r[1].z, r[2].z, r[3].z],
        [r[0].w, r[1].w, r[2].w, r[3].w],
    ])
}

/// Face `f` of a point light's cube at `pos`: world → clip with `s = (x/w + 1)/2` along
/// `cube::S[f]`, `t = (1 − y/w)/2` along `cube::T[f]` (the pass's flipped viewport writes row
/// `t`), depth 0 at `near` and 1 at `far` along the face's axis. `half` is the tangent of half
/// the field of view: 1 is the exact 90° face; more adds a guard band around it.
pub(crate) fn cube_face(pos: DVec3, f: usize, near: f64, far: f64, half: f64) -> DMat4 {
    let (m, s, t) = (cube::AXIS[f].as_dvec3(), cube::S[f].as_dvec3(), cube::T[f].as_dvec3());
    let a = far / (far - near);
    let b = -far * near / (far - near);
    let rows = [(s / half).extend(0.0), (-t / half).extend(0.0), (m * a).extend(b), m.extend(0.0)];
    from_rows(rows) * DMat4::from_translation(-pos)
}

/// Texels of guard band around each cube face for `shadow`: the kernel's reach (pcf7's 3
/// texels, the Poisson disk's 2.5), the bilinear footprint, the normal offset and one texel of
/// margin, so no tap of a point on the face reads past the face's rendered area.
fn cube_guard_texels(shadow: &crate::scene::Shadow) -> f64 {
    use crate::scene::ShadowFilter;
    let kernel = match shadow.filter {
        ShadowFilter::Hardware => 0.0,
        ShadowFilter::Pcf3 => 1.0,
        ShadowFilter::Pcf5 => 2.0,
        ShadowFilter::Pcf7 => 3.0,
        ShadowFilter::Poisson => 2.5,
    };
    kernel + 1.0 + f64::from(shadow.normal_offset_texels) + 1.0
}

/// The tangent of half a cube face's field of view for a map of `size` texels with `guard`
/// texels of guard band: the 90° face plus the band (at most a quarter of the map).
pub(crate) fn cube_half_extent(size: f64, guard: f64) -> f64 {
    let guard = guard.min(size / 4.0);
    1.0 / (1.0 - 2.0 * guard / size)
}

/// The nearest and farthest distance from `pos` of the spheres (`near` at least a
/// thousandth of `far`, for depth precision).
fn depth_range(pos: DVec3, spheres: &[Sphere]) -> (f64, f64) {
    let far = spheres.iter().map(|s| s.center.distance(pos) + s.radius).fold(1e-3, f64::max) * 1.01;
    let near = spheres.iter().map(|s| s.center.distance(pos) - s.radius).fold(far, f64::min);
    (near.max(far * 1e-3), far)
}

/// What [`fit`] works from: the frame's camera and the objects' bounds.
pub(crate) struct FitInputs<'a> {
    pub scene: &'a Scene,
    pub aspect: f32,
    /// Every object's world bounding sphere.
    pub spheres: &'a [Sphere],
    /// Objects the camera sees (drawn in the main pass).
    pub visible: &'a [bool],
}

/// Fits the map of every shadow-casting light to the frame.
pub(crate) fn fit(i: &FitInputs<'_>) -> Vec<SlotFit> {
    let scene = i.scene;
    let eye = scene.camera.eye;
    let to_eye = DMat4::from_translation(eye);
    let receivers: Vec<Sphere> = (0..scene.objects.len())
        .filter(|&k| i.visible[k] && scene.objects[k].receives_shadows)
        .map(|k| i.spheres[k])
        .collect();
    let casters: Vec<Sphere> =
        (0..scene.objects.len()).filter(|&k| scene.objects[k].casts_shadows).map(|k| i.spheres[k]).collect();
    let all: Vec<Sphere> = receivers.iter().chain(&casters).copied().collect();
    let mut fits = Vec::new();
    for (slot, light, shadow) in casting_slots(scene) {
        let size = f64::from(shadow.size);
        let mut u = SlotUniform {
            splits: [f32::MAX; 4],
            params: [shadow.bias_texels, shadow.normal_offset_texels, shadow.size as f32, 1.0],
            ..Default::default()
        };
        let mut views = Vec::new();
        let mut push = |layer: u32, world: DMat4, label: String, u: &mut SlotUniform| {
            let eye_rel = (world * to_eye).as_mat4();
            u.view_proj[layer as usize] = eye_rel;
            views.push(ShadowView {
                layer,
                view_proj: eye_rel,
                world: world.as_mat4(),
                planes: planes(&world.as_mat4()),
                label,
            });
        };
        let cube = matches!(light, Light::Point { .. });
        match light {
            Light::Directional { direction, .. } => {
                let rot = light_rotation(direction.as_dvec3());
                let cam = &scene.camera;
                let forward = (cam.target - cam.eye).normalize();
                let tan_half = (f64::from(cam.fov_y) / 2.0).tan();
                let tan_diag = tan_half * (1.0 + f64::from(i.aspect).powi(2)).sqrt();
                let near = f64::from(cam.near);
                let far = receivers.iter().map(|s| (s.center - eye).dot(forward) + s.radius).fold(near * 2.0, f64::max);
                let n = shadow.cascades;
                let splits = cascade_splits(near, far, n);
                let union = bounding_sphere(&receivers);
                for (c, &d1) in splits.iter().enumerate() {
                    // Cascade c also covers the last tenth of cascade c - 1, where the shader
                    // blends the two (shadow.glsl's band).
                    let d0 = match c {
                        0 => near,
                        1 => 0.9 * splits[0],
                        _ => splits[c - 1] - 0.1 * (splits[c - 1] - splits[c - 2]),
                    };
                    let mut s = slice_sphere(eye, forward, tan_diag, d0, d1);
                    // One cascade: the receivers' own bounding sphere, when it is the smaller.
                    if let Some(u) = union.filter(|u| n == 1 && u.radius < s.radius) {
                        s = u;
                    }
                    let r = quantize_radius(s.radius);
                    let texel = 2.0 * r / size;
                    let lc = rot.transform_point3(s.center);
                    let (cx, cy) = ((lc.x / texel).round() * texel, (lc.y / texel).round() * texel);
                    // Depth is the distance along the light: −z in its frame.
                    let mut z_near = -lc.z - r;
                    let z_far = -lc.z + r;
                    for k in &casters {
                        let kc = rot.transform_point3(k.center);
                        if (kc.x - cx).abs() <= r + k.radius && (kc.y - cy).abs() <= r + k.radius {
                            z_near = z_near.min(-kc.z - k.radius);
                        }
                    }
                    let proj = DMat4::orthographic_rh(cx - r, cx + r, cy - r, cy + r, z_near, z_far);
                    push(c as u32, proj * rot, format!("shadow L{slot} cascade {c}"), &mut u);
                    u.splits[c] = d1 as f32;
                    u.texel[c] = texel as f32;
                }
                u.params[3] = n as f32;
            }
            Light::Spot { position, direction, outer, .. } => {
                let pos = position;
                let fov = (2.0 * f64::from(outer) + 2f64.to_radians()).min(170f64.to_radians());
                let (near, far) = depth_range(pos, &all);
                let dir = direction.as_dvec3().normalize();
                let up = if dir.y.abs() > 0.99 { DVec3::X } else { DVec3::Y };
                let view = DMat4::look_to_rh(pos, dir, up);
                let proj = DMat4::perspective_rh(fov, 1.0, near, far);
                push(0, proj * view, format!("shadow L{slot}"), &mut u);
                u.texel[0] = (2.0 * (fov / 2.0).tan() / size) as f32;
            }
            Light::Point { position, .. } => {
                let pos = position;
                let (near, far) = depth_range(pos, &all);
                let half = cube_half_extent(size, cube_guard_texels(&shadow));
                for (f, face) in FACE_NAMES.iter().enumerate() {
                    let m = cube_face(pos, f, near, far, half);
                    push(f as u32, m, format!("shadow L{slot} face {face}"), &mut u);
                }
                u.texel = [(2.0 * half / size) as f32; 4];
                u.params[3] = 6.0;
                // What the shader rebuilds a face's projection from (see `cube_face`).
                u.splits = [(far / (far - near)) as f32, (-far * near / (far - near)) as f32, half as f32, 0.0];
            }
        }
        fits.push(SlotFit { slot, light, cube, shadow, views, uniform: u });
    }
    fits
}

/// The plane `(n, d)` (object space, unit `n`: `n·p + d = 0`) that every vertex of `mesh`
/// lies on, within a hundred-thousandth of its size, if there is one: a quad, a floor, a
/// wall. The normal comes from the first triangle that is not a sliver, so a mesh that is
/// not flat is told by its first vertex off that plane.
pub(crate) fn mesh_plane(mesh: &Mesh) -> Option<DVec4> {
    let (lo, hi) = mesh.bounds();
    let size = f64::from((hi - lo).length());
    if !(size > 0.0 && size.is_finite()) {
        return None;
    }
    let p = |i: u32| mesh.positions[i as usize].as_dvec3();
    let n = mesh.indices.chunks_exact(3).find_map(|t| {
        let c = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        (c.length() > 1e-6 * size * size).then(|| c.normalize())
    })?;
    let d = -n.dot(((lo + hi) * 0.5).as_dvec3());
    let tolerance = 1e-5 * size;
    mesh.positions.iter().all(|q| (n.dot(q.as_dvec3()) + d).abs() <= tolerance).then(|| n.extend(d))
}

/// Per object: whether it casts shadows from `light` but cannot shadow any receiver the
/// camera sees (`visible`, with bounds `spheres`), so the light's passes leave it out. That
/// is a flat, single-sided caster (`plane_of` an object's mesh plane, object space; not
/// displaced) with the light strictly on one side of its plane and every other visible
/// receiver wholly on that side. A ray from such a receiver toward the light moves
/// away from the plane, and the caster's own points lie on it.
pub(crate) fn idle_casters(
    scene: &Scene,
    light: &Light,
    spheres: &[Sphere],
    visible: &[bool],
    plane_of: impl Fn(usize) -> Option<DVec4>,
) -> Vec<bool> {
    let idle = |i: usize| -> Option<()> {
        let o = &scene.objects[i];
        // Displacement moves the surface off its plane; a double-sided caster's back face is
        // seen, and the map is what keeps a normal-mapped back face from catching the light.
        let m = &scene.materials[o.material];
        if !o.casts_shadows || m.displacement().is_some() || m.double_sided {
            return None;
        }
        // A plane is a covector: it maps to world space through the inverse transpose.
        let local = plane_of(i)?;
        let w = o.transform.inverse().transpose() * local;
        let len = w.truncate().length();
        (len > 0.0 && len.is_finite()).then_some(())?;
        let w = w / len;
        let (n, d) = (w.truncate(), w.w);
        // How far the light is on the plane's positive side: for a directional light the
        // cosine of its direction with the normal, else the distance of its position.
        let side = match *light {
            Light::Directional { direction, .. } => -n.dot(direction.as_dvec3().normalize()),
            Light::Point { position, .. } | Light::Spot { position, .. } => {
                let s = n.dot(position) + d;
                s / (position.length() + spheres[i].radius).max(1e-30)
            }
        };
        (side.abs() > 1e-3).then_some(())?;
        let (n, d) = if side > 0.0 { (n, d) } else { (-n, -d) };
        let clear = |k: usize| {
            let s = &spheres[k];
            k == i
                || !visible[k]
                || !scene.objects[k].receives_shadows
                || n.dot(s.center) + d >= s.radius * (1.0 - 1e-9)
        };
        (0..scene.objects.len()).all(clear).then_some(())
    };
    (0..scene.objects.len()).map(|i| idle(i).is_some()).collect()
}

/// A sphere around `spheres` (centre of their bounding box), if there are any.
fn bounding_sphere(spheres: &[Sphere]) -> Option<Sphere> {
    let first = spheres.first()?;
    let (mut lo, mut hi) = (first.center - first.radius, first.center + first.radius);
    for s in spheres {
        lo = lo.min(s.center - s.radius);
        hi = hi.max(s.center + s.radius);
    }
    let c = (lo + hi) / 2.0;
    let r = spheres.iter().map(|s| s.center.distance(c) + s.radius).fold(0.0, f64::max);
    Some(Sphere { center: c, radius: r })
}

/// The frame's shadow uniforms by packed slot (zero where a light casts none).
pub(crate) fn slot_uniforms(fits: &[SlotFit]) -> [SlotUniform; MAX_LIGHTS] {
    let mut out = [SlotUniform::default(); MAX_LIGHTS];
    for f in fits {
        out[f.slot] = f.uniform;
    }
    out
}

/// A caster draw of a shadow pass: `count` objects from slot `first` of the object buffer,
/// one mesh, opaque or alpha-tested with `masked`'s material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ShadowBatch {
    /// The material the pass reads (alpha-masked casters: opacity; displaced ones: the height
    /// map), or none.
    pub masked: Option<usize>,
    /// Mesh index.
    pub mesh: usize,
    /// First object slot (firstInstance).
    pub first: u32,
    /// Instances.
    pub count: u32,
}

/// The caster draws of one view: the casters whose spheres touch its volume and that are not
/// `idle` ([`idle_casters`]), in object-slot order, consecutive slots of one mesh and
/// material merged into instanced draws.
pub(crate) fn view_batches(
    scene: &Scene,
    gpu: &GpuScene,
    list: &DrawList,
    view: &ShadowView,
    idle: &[bool],
) -> Vec<ShadowBatch> {
    let mut out: Vec<ShadowBatch> = Vec::new();
    for (slot, &i) in list.order.iter().enumerate() {
        let o = &scene.objects[i];
        if !o.casts_shadows || idle[i] || !touches(&view.planes, &list.spheres[i]) {
            continue;
        }
        let m = &scene.materials[o.material];
        let masked = (matches!(m.alpha_mode, crate::scene::AlphaMode::Mask { .. }) || m.displacement().is_some())
            .then_some(o.material);
        let mesh = gpu.object_mesh[i];
        let slot = slot as u32;
        match out.last_mut() {
            Some(b) if b.masked == masked && b.mesh == mesh && b.first + b.count == slot => b.count += 1,
            _ => out.push(ShadowBatch { masked, mesh, first: slot, count: 1 }),
        }
    }
    out
}

/// What a map holds: its projections and, per view, the casters drawn (object, transform,
/// mesh). Equal keys mean re-rendering would write the same depths.
///
/// A displaced caster's surface depends on the camera too (its tessellation levels come from
/// the camera's view of it), so with one among the casters the camera and the target size
/// are part of the key.
pub(crate) fn content_key(
    scene: &Scene,
    list: &DrawList,
    fit: &SlotFit,
    batches: &[Vec<ShadowBatch>],
    extent: [u32; 2],
) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    fit.shadow.size.hash(&mut h);
    let displaced =
        batches.iter().flatten().any(|b| b.masked.is_some_and(|m| scene.materials[m].displacement().is_some()));
    if displaced {
        let c = &scene.camera;
        c.eye.to_array().map(f64::to_bits).hash(&mut h);
        c.target.to_array().map(f64::to_bits).hash(&mut h);
        (c.up.to_array().map(f32::to_bits), c.fov_y.to_bits(), c.near.to_bits(), extent).hash(&mut h);
    }
    for v in &fit.views {
        v.world.to_cols_array().map(f32::to_bits).hash(&mut h);
    }
    for b in batches.iter().flatten() {
        (b.masked, b.mesh, b.count).hash(&mut h);
        for &i in &list.order[b.first as usize..(b.first + b.count) as usize] {
            let o = &scene.objects[i];
            i.hash(&mut h);
            o.transform.to_cols_array().map(f64::to_bits).hash(&mut h);
            (std::sync::Arc::as_ptr(&o.mesh) as usize).hash(&mut h);
        }
    }
    h.finish()
}

/// A frame's shadow work: every light's fit, each view's caster draws, and each map's content
/// key.
pub(crate) struct ShadowPlan {
    /// One per shadow-casting light, in slot order.
    pub fits: Vec<SlotFit>,
    /// Per fit, per view: the caster draws.
    pub batches: Vec<Vec<Vec<ShadowBatch>>>,
    /// Per fit: what its map will hold.
    pub keys: Vec<u64>,
}

impl ShadowPlan {
    /// Fits every shadow-casting light of `scene` to the camera (at `aspect`) and lists the
    /// casters of each view.
    pub fn new(scene: &Scene, gpu: &GpuScene, list: &DrawList, extent: [u32; 2]) -> Self {
        let aspect = extent[0] as f32 / extent[1] as f32;
        let fits = fit(&FitInputs { scene, aspect, spheres: &list.spheres, visible: &list.visible });
        let batches: Vec<Vec<Vec<ShadowBatch>>> = fits
            .iter()
            .map(|f| {
                let plane_of = |k: usize| gpu.meshes[gpu.object_mesh[k]].plane;
                let idle = idle_casters(scene, &f.light, &list.spheres, &list.visible, plane_of);
                f.views.iter().map(|v| view_batches(scene, gpu, list, v, &idle)).collect()
            })
            .collect();
        let keys = fits.iter().zip(&batches).map(|(f, b)| content_key(scene, list, f, b, extent)).collect();
        Self { fits, batches, keys }
    }
}

/// The vertex streams of a shadow pipeline: positions and the object stream, and the uvs an
/// alpha-tested caster's opacity reads.
pub(crate) fn caster_streams(masked: Option<&super::variant::VariantKey>) -> Vec<crate::vk::pipeline::VertexStream> {
    use super::variant::stream;
    let all = match masked {
        Some(k) => k.streams(),
        None => super::variant::VariantKey::uber(false).streams(),
    };
    let keep = |l: u32| {
        l == stream::POSITION || l == stream::MODEL || (masked.is_some() && (l == stream::UV || l == stream::UV1))
    };
    all.into_iter().filter(|s| keep(s.location)).collect()
}

/// The scene's shadow maps: one depth image per shadow-casting light, the set that binds
/// them (set 2), and what each holds. Kept with the prepared scene across frames.
pub(crate) struct ShadowMaps {
    /// `(slot, cube, size, layers)` of each map: what the images were made for.
    signature: Vec<(usize, bool, u32, u32)>,
    /// The images, in `signature` order.
    pub images: Vec<Image>,
    /// Set 2.
    pub set: DescriptorSet,
    /// The content key of what each map holds (none before its first pass).
    pub contents: Vec<Option<u64>>,
}

/// Bit `slot` set for every light slot with a shadow map: the set-2 layout.
pub(crate) fn slot_mask(fits: &[SlotFit]) -> u8 {
    fits.iter().fold(0u8, |m, f| m | 1 << f.slot)
}

/// The set-2 bindings of `mask`.
pub(crate) fn bindings(mask: u8) -> Vec<Binding> {
    (0..MAX_LIGHTS)
        .filter(|s| mask & (1 << s) != 0)
        .map(|s| Binding {
            binding: set2::shadow_map(s),
            kind: BindingKind::Texture,
            stages: vk::ShaderStageFlags::FRAGMENT,
        })
        .collect()
}

fn signature(fits: &[SlotFit]) -> Vec<(usize, bool, u32, u32)> {
    fits.iter().map(|f| (f.slot, f.cube, f.shadow.size, f.layers())).collect()
}

impl ShadowMaps {
    /// Whether these maps fit `fits` (same lights, kinds, sizes, layers).
    pub fn matches(&self, fits: &[SlotFit]) -> bool {
        self.signature == signature(fits)
    }

    /// Creates the maps and set 2 for `fits`.
    pub fn new(ctx: &Context, fits: &[SlotFit], layout: &SetLayout, sampler: &Sampler) -> Result<Self> {
        let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        let mut images = Vec::with_capacity(fits.len());
        for f in fits {
            // Cube faces too are layers of a 2D array (see `cube_half_extent`).
            let desc = ImageDesc::new_2d_array(SHADOW_FORMAT, [f.shadow.size; 2], f.layers(), usage);
            images.push(ctx.create_image(&format!("shadow map L{}", f.slot), &desc)?);
        }
        let writes =
            fits.iter().zip(&images).map(|(f, img)| (set2::shadow_map(f.slot), Resource::Texture(img, sampler)));
        let desc = SetDesc { name: "set 2 (shadow maps)".into(), layout, writes: writes.collect() };
        let set = ctx
            .create_sets("shadow maps", std::slice::from_ref(&desc))?
            .pop()
            .ok_or_else(|| crate::Error::invalid("shadow maps", "no descriptor set was created"))?;
        Ok(Self { signature: signature(fits), images, set, contents: vec![None; fits.len()] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A quad, however it is placed, has a plane through its vertices; a cube and a sphere,
    /// and a quad with one vertex lifted by a thousandth of its size, have none.
    #[test]
    fn flat_meshes_have_a_plane_and_others_none() {
        use crate::scene::shapes;
        let quad = shapes::quad("q", 6.0, 4.0, glam::Vec2::ONE);
        let plane = mesh_plane(&quad).expect("a quad is flat");
        assert!((plane.truncate().length() - 1.0).abs() < 1e-12 && plane.truncate().z.abs() > 0.999999);
        for p in &quad.positions {
            assert!((plane.truncate().dot(p.as_dvec3()) + plane.w).abs() < 1e-9);
        }
        let mut moved = quad.clone();
        let m = Mat4::from_rotation_x(0.7) * Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
        moved.positions.iter_mut().for_each(|p| *p = m.transform_point3(*p));
        let plane = mesh_plane(&moved).expect("still flat");
        assert!(moved.positions.iter().all(|p| (plane.truncate().dot(p.as_dvec3()) + plane.w).abs() < 1e-5));
        assert!(mesh_plane(&shapes::cube("c", 1.0)).is_none());
        assert!(mesh_plane(&shapes::uv_sphere("s", 1.0, 16, 8)).is_none());
        let mut bent = quad.clone();
        bent.positions[2].z += 0.0072;
        assert!(mesh_plane(&bent).is_none());
    }

    /// `showcase`: the wall is idle for its sun and the sphere is not; the wall is not idle
    /// when the light is behind it, grazes it, or a receiver is behind it, nor for a point
    /// light behind it; a receiver the camera does not see does not count.
    #[test]
    fn a_flat_caster_is_idle_only_where_no_receiver_lies_beyond_it() {
        let scene = crate::scene::builtin::build("showcase").unwrap();
        let planes: Vec<Option<DVec4>> = scene.objects.iter().map(|o| mesh_plane(&o.mesh)).collect();
        let sphere = |s: &Scene| crate::reference::shadow_maps::object_spheres(s);
        let idle =
            |s: &Scene, light: &Light, visible: &[bool]| idle_casters(s, light, &sphere(s), visible, |k| planes[k]);
        let sun = scene.lights[0];
        assert_eq!(idle(&scene, &sun, &[true, true]), [true, false]);
        let toward = |d: Vec3| Light::Directional {
            direction: d.normalize(),
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            shadow: None,
        };
        assert_eq!(idle(&scene, &toward(Vec3::new(0.3, -0.5, 1.0)), &[true, true]), [false, false], "sun behind");
        assert_eq!(idle(&scene, &toward(Vec3::new(1.0, -0.5, 0.0)), &[true, true]), [false, false], "grazing");
        let mut hidden = scene.clone();
        hidden.objects[1].transform = DMat4::from_translation(DVec3::new(0.9, -0.5, -1.5));
        assert_eq!(idle(&hidden, &sun, &[true, true]), [false, false], "a receiver behind");
        assert_eq!(idle(&hidden, &sun, &[true, false]), [true, false], "...that the camera does not see");
        let point = |z: f64| Light::Point {
            position: DVec3::new(0.0, 1.0, z),
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            attenuation: Vec3::X,
            shadow: None,
        };
        assert_eq!(idle(&scene, &point(4.0), &[true, true]), [true, false]);
        assert_eq!(idle(&scene, &point(-4.0), &[true, true]), [false, false], "a point light behind");
        let mut no_cast = scene.clone();
        no_cast.objects[0].casts_shadows = false;
        assert_eq!(idle(&no_cast, &sun, &[true, true]), [false, false], "not a caster at all");
        let mut two_sided = scene.clone();
        two_sided.materials[two_sided.objects[0].material].double_sided = true;
        assert_eq!(idle(&two_sided, &sun, &[true, true]), [false, false], "its back face is seen");
    }

    #[test]
    fn slice_sphere_contains_the_slice_corners() {
        let (eye, fwd) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.0, 0.0, -1.0));
        let (tan_half, aspect) = (0.4f64, 1.5f64);
        let tan_diag = tan_half * (1.0 + aspect * aspect).sqrt();
        for (d0, d1) in [(0.1, 1.0), (1.0, 10.0), (10.0, 11.0), (0.1, 500.0)] {
            let s = slice_sphere(eye, fwd, tan_diag, d0, d1);
            for d in [d0, d1] {
                for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                    let corner = eye + fwd * d + DVec3::new(sx * d * tan_half * aspect, sy * d * tan_half, 0.0);
                    assert!(corner.distance(s.center) <= s.radius * (1.0 + 1e-12), "{d0}..{d1}: corner outside");
                }
            }
        }
    }

    #[test]
    fn practical_splits_are_increasing_and_end_at_far() {
        let s = cascade_splits(0.1, 100.0, 3);
        assert_eq!(s.len(), 3);
        assert!(s[0] > 0.1 && s[0] < s[1] && s[1] < s[2]);
        assert!((s[2] - 100.0).abs() < 1e-9);
        // Between the uniform and the logarithmic split.
        let (log, uni) = (0.1 * 1000f64.powf(1.0 / 3.0), 0.1 + 99.9 / 3.0);
        assert!(s[0] > log.min(uni) && s[0] < log.max(uni));
    }

    #[test]
    fn quantized_radius_covers_and_is_stable() {
        assert!(quantize_radius(1.0) >= 1.0, "a radius on a step is covered");
        // Away from the steps (2^(k/8)) a tiny change keeps the radius.
        for r in [0.01, 0.7, 1.05, 3.3, 1234.5] {
            let q = quantize_radius(r);
            assert!(q >= r && q < r * 2f64.powf(1.0 / 8.0) * (1.0 + 1e-12), "{r} -> {q}");
            assert_eq!(quantize_radius(r * 1.0001), quantize_radius(r), "a tiny change keeps the step ({r})");
        }
    }

    #[test]
    fn cube_faces_follow_the_cube_map_conventions() {
        // A direction must land, through face f's matrix, where the cube-map rules put it.
        let pos = DVec3::new(0.5, -1.0, 2.0);
        for f in 0..6 {
            let m = cube_face(pos, f, 0.1, 10.0, 1.0);
            let (axis, s_dir, t_dir) = (cube::AXIS[f].as_dvec3(), cube::S[f].as_dvec3(), cube::T[f].as_dvec3());
            let d = axis * 3.0 + s_dir * 0.6 - t_dir * 1.2;
            let c = m * (pos + d).extend(1.0);
            let (s, t) = ((c.x / c.w + 1.0) / 2.0, (1.0 - c.y / c.w) / 2.0);
            let ma = d.dot(axis);
            assert!((s - (d.dot(s_dir) / ma + 1.0) / 2.0).abs() < 1e-12, "face {f} s");
            assert!((t - (d.dot(t_dir) / ma + 1.0) / 2.0).abs() < 1e-12, "face {f} t");
            let depth = c.z / c.w;
            let want = 10.0 / 9.9 * (1.0 - 0.1 / ma);
            assert!((depth - want).abs() < 1e-12, "face {f} depth");
        }
    }

    #[test]
    fn snapped_cascades_move_by_whole_texels_when_the_camera_moves() {
        use crate::scene::{Camera, Material, Object, Scene};
        let floor = std::sync::Arc::new(crate::scene::shapes::quad("floor", 20.0, 20.0, glam::Vec2::ONE));
        let mut scene = Scene {
            name: "snap".into(),
            camera: Camera { fov_y: 0.8, ..Camera::looking_at(Vec3::new(0.0, 3.0, 8.0), Vec3::ZERO) },
            lights: vec![
                Light::Directional {
                    direction: Vec3::new(0.3, -1.0, -0.4),
                    diffuse: Vec3::ONE,
                    specular: Vec3::ONE,
                    shadow: None,
                }
                .with_shadow(Some(Shadow { cascades: 3, size: 512, ..Default::default() })),
            ],
            ambient_light: Vec3::ZERO,
            background: Vec3::ZERO,
            materials: vec![Material::default()],
            objects: vec![Object::new(floor, 0, Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2))],
            environment: None,
            sky: false,
            anisotropy: 1,
            lod_bias: crate::scene::DEFAULT_LOD_BIAS,
            pack_maps: true,
            srgb_storage: Default::default(),
            texel_aa: true,
            warnings: Vec::new(),
        };
        let spheres = [Sphere { center: DVec3::ZERO, radius: 14.2 }];
        let texel_phase = |scene: &Scene| {
            let fits = fit(&FitInputs { scene, aspect: 1.5, spheres: &spheres, visible: &[true] });
            let f = &fits[0];
            // Where a fixed world point lands, in texels: its fraction must not change.
            let p = DVec3::new(1.234, 0.0, -2.345) - scene.camera.eye;
            f.views
                .iter()
                .map(|v| {
                    let c = v.view_proj.as_dmat4() * p.extend(1.0);
                    let texels = (c.x / c.w + 1.0) / 2.0 * 512.0;
                    (texels - texels.floor(), f.uniform.texel[v.layer as usize])
                })
                .collect::<Vec<_>>()
        };
        let before = texel_phase(&scene);
        for step in [0.013f64, 0.027, 0.05] {
            scene.camera.eye.x += step;
            scene.camera.target.x += step;
            let after = texel_phase(&scene);
            for ((a, ta), (b, tb)) in before.iter().zip(&after) {
                assert_eq!(ta, tb, "the texel size stays");
                assert!((a - b).abs() < 1e-3 || (1.0 - (a - b).abs()) < 1e-3, "phase {a} -> {b}");
            }
        }
    }
}
