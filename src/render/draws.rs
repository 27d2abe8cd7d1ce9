//! The draw list of a frame: frustum culling, sorting and instancing.
//!
//! On a CPU driver the cost per draw call is mostly the driver's, so the lever is fewer,
//! larger draws: objects are culled against the view frustum, opaque draws are sorted by
//! (pipeline, material, mesh) so binds change least and runs of the same mesh and material
//! collapse into one instanced draw; blended draws are sorted back to front (and only merged
//! when adjacent in that order) so "over" compositing stays correct.

use glam::{Mat4, Vec3, Vec4};

use super::gpu_scene::GpuScene;
use super::shadow::Sphere;
use crate::scene::Scene;

/// One draw call: `count` instances of a mesh with a material, reading transforms
/// `first..first + count` of the frame's object buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Batch {
    /// Material index.
    pub material: usize,
    /// Mesh index (into `GpuScene::meshes`).
    pub mesh: usize,
    /// First transform slot (firstInstance).
    pub first: u32,
    /// Instance count.
    pub count: u32,
    /// The transforms mirror (negative determinant): the winding flips, so the front face is
    /// clockwise for this batch.
    pub mirrored: bool,
}

/// How to build the list (the many-objects benchmark turns these off to measure them).
#[derive(Clone, Copy, Debug)]
pub struct DrawOptions {
    /// Sort opaque draws by state and blended draws back to front.
    pub sort: bool,
    /// Merge runs of equal (material, mesh) into instanced draws.
    pub instancing: bool,
    /// Skip objects outside the view frustum.
    pub cull: bool,
    /// Skip a shadow map's passes when it already holds what the frame needs (off: every
    /// frame renders every map, as a scene whose casters move every frame would).
    pub reuse_shadow_maps: bool,
}

impl Default for DrawOptions {
    fn default() -> Self {
        Self { sort: true, instancing: true, cull: true, reuse_shadow_maps: true }
    }
}

/// A frame's draws: opaque (and masked) batches first, then blended ones.
#[derive(Debug, Default)]
pub struct DrawList {
    /// Opaque and alpha-masked batches.
    pub opaque: Vec<Batch>,
    /// Blended batches, back to front when sorting.
    pub blended: Vec<Batch>,
    /// Object indices in transform-slot order: the drawn objects, then (when a light casts
    /// shadows) the casters the camera does not see, which only shadow passes draw.
    pub order: Vec<usize>,
    /// Objects skipped by frustum culling.
    pub culled: u32,
    /// Every object's world bounding sphere.
    pub spheres: Vec<Sphere>,
    /// Which objects the camera sees.
    pub visible: Vec<bool>,
}

impl DrawList {
    /// Total draw calls.
    pub fn calls(&self) -> usize {
        self.opaque.len() + self.blended.len()
    }
}

/// The planes of a reversed-Z, infinite-far frustum (Gribb–Hartmann from `view_proj`): left,
/// right, bottom, top, near. A point is inside when `plane · (p, 1) >= 0` for all five.
pub fn frustum_planes(view_proj: &Mat4) -> [Vec4; 5] {
    let r = |i: usize| view_proj.row(i);
    let normalize = |p: Vec4| p / p.truncate().length().max(f32::MIN_POSITIVE);
    [r(3) + r(0), r(3) - r(0), r(3) + r(1), r(3) - r(1), r(3) - r(2)].map(normalize)
}

pub(crate) fn visible(planes: &[Vec4; 5], center: Vec3, radius: f32) -> bool {
    planes.iter().all(|p| p.truncate().dot(center) + p.w >= -radius)
}

/// Every object's world bounding sphere (its mesh's, through its transform).
pub(crate) fn object_spheres(scene: &Scene, gpu: &GpuScene) -> Vec<Sphere> {
    let sphere = |(i, o): (usize, &crate::scene::Object)| {
        let mesh = &gpu.meshes[gpu.object_mesh[i]];
        let m = o.transform;
        let scale = m.x_axis.truncate().length().max(m.y_axis.truncate().length()).max(m.z_axis.truncate().length());
        Sphere { center: m.transform_point3(mesh.center.as_dvec3()), radius: f64::from(mesh.radius) * scale }
    };
    scene.objects.iter().enumerate().map(sphere).collect()
}

/// Builds the frame's draw list for `scene` seen through `view_proj`, which maps eye-relative
/// positions (world minus the eye, in f64 before the cast) to clip space: culling keeps its
/// precision far from the origin.
pub fn build(scene: &Scene, gpu: &GpuScene, view_proj: &Mat4, opts: DrawOptions) -> DrawList {
    let planes = frustum_planes(view_proj);
    let eye = scene.camera.eye;
    let spheres = object_spheres(scene, gpu);
    let mut seen = vec![false; scene.objects.len()];
    let mut opaque = Vec::new();
    let mut blended = Vec::new();
    let mut culled = 0;
    for (i, o) in scene.objects.iter().enumerate() {
        let (center, radius) = ((spheres[i].center - eye).as_vec3(), spheres[i].radius as f32);
        if opts.cull && !visible(&planes, center, radius) {
            culled += 1;
            continue;
        }
        seen[i] = true;
        let entry = (i, center.length_squared());
        if gpu.materials[o.material].key.blends() {
            blended.push(entry);
        } else {
            opaque.push(entry);
        }
    }
    let is_mirrored = |i: usize| scene.objects[i].transform.determinant() < 0.0;
    if opts.sort {
        let key = |i: usize| {
            let o = &scene.objects[i];
            (gpu.materials[o.material].key, o.material, gpu.object_mesh[i], is_mirrored(i))
        };
        opaque.sort_by_key(|&(i, _)| key(i));
        blended.sort_by(|a, b| b.1.total_cmp(&a.1));
    }
    let mut list = DrawList { culled, ..Default::default() };
    let shadows = super::shadow::any(scene);
    for (entries, out) in [(&opaque, 0), (&blended, 1)] {
        for &(i, _) in entries {
            let (material, mesh, mirrored) = (scene.objects[i].material, gpu.object_mesh[i], is_mirrored(i));
            let slot = list.order.len() as u32;
            list.order.push(i);
            let batches = if out == 0 { &mut list.opaque } else { &mut list.blended };
            match batches.last_mut() {
                Some(b) if opts.instancing && (b.material, b.mesh, b.mirrored) == (material, mesh, mirrored) => {
                    b.count += 1
                }
                _ => batches.push(Batch { material, mesh, first: slot, count: 1, mirrored }),
            }
        }
    }
    if shadows {
        // Casters out of the camera's sight still shadow what it sees: they get transform
        // slots after the drawn objects, for the shadow passes alone.
        list.order.extend((0..scene.objects.len()).filter(|&i| !seen[i] && scene.objects[i].casts_shadows));
    }
    list.spheres = spheres;
    list.visible = seen;
    list
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frustum_keeps_what_is_in_front_and_drops_what_is_behind() {
        let cam = crate::scene::Camera {
            fov_y: 0.8,
            ..crate::scene::Camera::looking_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO)
        };
        let vp = cam.projection(1.0) * cam.view();
        let planes = frustum_planes(&vp);
        assert!(visible(&planes, Vec3::ZERO, 0.5));
        assert!(!visible(&planes, Vec3::new(0.0, 0.0, 10.0), 0.5), "behind the camera");
        assert!(!visible(&planes, Vec3::new(50.0, 0.0, 0.0), 0.5), "far to the right");
        assert!(visible(&planes, Vec3::new(2.5, 0.0, 0.0), 0.5), "near the right edge, overlapping it");
        assert!(visible(&planes, Vec3::new(0.0, 0.0, -1e5), 1.0), "no far plane with infinite reversed Z");
    }
}
