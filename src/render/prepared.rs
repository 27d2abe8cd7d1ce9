//! A retained scene: uploaded once, rendered every frame, updated in place.
//!
//! An engine does not re-upload its world each frame. [`Renderer::prepare`] turns a
//! [`Scene`] into a [`PreparedScene`] — meshes, textures, material sets resident on the GPU,
//! and the per-frame resources of the frames in flight — and [`Renderer::render_prepared`]
//! renders it as often as asked. Between renders the camera, the lights and object transforms
//! can change, and objects can be added or removed; only what changed is uploaded (a new mesh,
//! a larger transform buffer), everything else stays resident.
//!
//! [`Renderer::render_offscreen`] is `prepare` followed by one `render_prepared`.

use std::time::Instant;

use glam::{DMat4, Mat4};

use super::frame::FrameRing;
use super::gpu_scene::GpuScene;
use super::shadow::ShadowMaps;
use super::target::{OffscreenTarget, Outputs, Readback};
use super::variant::{Shading, VariantKey};
use super::{Renderer, ms_since};
use crate::error::{Error, Result};
use crate::scene::{Camera, Light, Object, Scene};

/// A scene resident on the GPU; see the module docs. Made by [`Renderer::prepare`], used with
/// the renderer that made it.
pub struct PreparedScene {
    pub(crate) scene: Scene,
    pub(crate) shading: Shading,
    pub(crate) keys: Vec<VariantKey>,
    pub(crate) gpu: GpuScene,
    pub(crate) ring: FrameRing,
    /// The offscreen target of the last size rendered.
    pub(crate) target: Option<OffscreenTarget>,
    /// Host copies of the target, made by the first render that reads back at this size
    /// (presented frames need none).
    pub(crate) readback: Option<Readback>,
    /// The shadow maps of the lights that cast shadows, kept (with what each holds) so an
    /// unchanged map is not rendered again.
    pub(crate) shadows: Option<ShadowMaps>,
    /// What the last frame's pipelines were built to write (`Renderer::reload_shaders`
    /// rebuilds those: a window's sample shading, say, is not the target's to know).
    pub(crate) outputs: Vec<Outputs>,
    /// Time `prepare` spent validating and uploading, ms.
    pub(crate) upload_ms: f64,
    /// Which renderer made it (a prepared scene cannot move between devices).
    pub(crate) renderer_id: usize,
}

impl PreparedScene {
    /// The scene as it stands now.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The shader variants its materials use, by name (as the stats' `variants` list them).
    pub fn variants(&self) -> Vec<String> {
        let mut names: Vec<String> = self.keys.iter().map(VariantKey::name).collect();
        names.sort();
        names.dedup();
        names
    }

    /// The shader family it was prepared for.
    pub fn shading(&self) -> Shading {
        self.shading
    }

    /// Moves the camera (the next render uses it).
    pub fn set_camera(&mut self, camera: Camera) -> Result<()> {
        if let Some(fault) = camera.fault() {
            return Err(Error::invalid("camera", fault.to_string()));
        }
        self.scene.camera = camera;
        Ok(())
    }

    /// Replaces the lights. A different number of lights of some type changes the materials'
    /// variants: the next render creates (or finds cached) the pipelines it needs; nothing is
    /// uploaded again.
    pub fn set_lights(&mut self, lights: Vec<Light>) -> Result<()> {
        let old = std::mem::replace(&mut self.scene.lights, lights);
        if let Err(e) = self.scene.validate() {
            self.scene.lights = old;
            return Err(e);
        }
        Ok(())
    }

    /// Moves object `index` (f32: see [`PreparedScene::set_transform_f64`] far from the
    /// origin).
    pub fn set_transform(&mut self, index: usize, transform: Mat4) -> Result<()> {
        self.set_transform_f64(index, transform.as_dmat4())
    }

    /// Moves object `index`, with an f64 transform.
    pub fn set_transform_f64(&mut self, index: usize, transform: DMat4) -> Result<()> {
        let n = self.scene.objects.len();
        let o = self.scene.objects.get_mut(index).ok_or_else(|| Error::invalid("object", format!("{index} of {n}")))?;
        if let Some(fault) = crate::scene::transform_fault(&transform) {
            return Err(Error::invalid("object", format!("object {index}: {fault}")));
        }
        o.transform = transform;
        Ok(())
    }

    /// Removes object `index` (the objects after it move down by one). Its mesh stays
    /// resident for other objects, or for one added later.
    pub fn remove_object(&mut self, index: usize) -> Result<Object> {
        let n = self.scene.objects.len();
        if index >= n {
            return Err(Error::invalid("object", format!("{index} of {n}")));
        }
        self.gpu.object_mesh.remove(index);
        Ok(self.scene.objects.remove(index))
    }
}

impl Renderer {
    /// Validates `scene` and makes it resident: the variant of every material, its meshes and
    /// textures uploaded in one submission, and the frames-in-flight resources.
    pub fn prepare(&mut self, scene: Scene, shading: Shading) -> Result<PreparedScene> {
        scene.validate()?;
        let t0 = Instant::now();
        let packing = super::packing::plan(&scene, shading);
        let keys = self.prepare_variants(&scene, shading, &packing)?;
        let gpu = self.load_scene(&scene, &keys, shading)?;
        let ring = FrameRing::new(self, scene.objects.len(), &gpu)?;
        Ok(PreparedScene {
            scene,
            shading,
            keys,
            gpu,
            ring,
            target: None,
            readback: None,
            shadows: None,
            outputs: Vec::new(),
            upload_ms: ms_since(t0),
            renderer_id: self.id(),
        })
    }

    /// Adds `object` to `prepared`, uploading its mesh if the scene does not have it resident
    /// yet (or lacks a stream its material reads), and growing the transform buffers when
    /// needed. Returns the new object's index.
    pub fn add_object(&mut self, prepared: &mut PreparedScene, object: Object) -> Result<usize> {
        self.check_owner(prepared)?;
        let (material, object_mesh) = (object.material, object.mesh.clone());
        prepared.scene.objects.push(object);
        if let Err(e) = prepared.scene.validate() {
            prepared.scene.objects.pop();
            return Err(e);
        }
        let mesh = prepared.gpu.mesh_for(&self.ctx, &object_mesh, prepared.keys[material]);
        let mesh = match mesh {
            Ok(m) => m,
            Err(e) => {
                prepared.scene.objects.pop();
                return Err(e);
            }
        };
        prepared.gpu.object_mesh.push(mesh);
        if prepared.scene.objects.len() > prepared.ring.capacity() {
            // The old buffers are retired behind the frames that still use them.
            let capacity = (prepared.scene.objects.len() * 2).max(16);
            prepared.ring = FrameRing::new(self, capacity, &prepared.gpu)?;
        }
        Ok(prepared.scene.objects.len() - 1)
    }

    /// Errors unless `prepared` was made by this renderer.
    pub(crate) fn check_owner(&self, prepared: &PreparedScene) -> Result<()> {
        if prepared.renderer_id != self.id() {
            return Err(Error::invalid("prepared scene", "it was prepared by another renderer"));
        }
        Ok(())
    }

    /// A number telling renderers apart (the address of its device).
    pub(crate) fn id(&self) -> usize {
        self.ctx.id()
    }

    /// Recomputes the variant keys of `prepared` (after its lights changed).
    pub(crate) fn refresh_variants(&mut self, prepared: &mut PreparedScene) -> Result<()> {
        // The textures did not change, so neither did the packing.
        let packing: Vec<_> = prepared.keys.iter().map(|k| k.packing).collect();
        let keys = self.prepare_variants(&prepared.scene, prepared.shading, &packing)?;
        for ((m, key), old) in prepared.gpu.materials.iter_mut().zip(&keys).zip(&prepared.keys) {
            debug_assert_eq!(key.maps, old.maps, "a material's maps do not change");
            m.key = *key;
        }
        prepared.keys = keys;
        Ok(())
    }
}
