//! Variants, layouts, samplers and pipelines: created once, on first use, and kept.
//!
//! A pipeline exists per variant key (which includes its render state: blending, culling).
//! Only the variants the drawn objects use are compiled; SPIR-V comes from the shader cache
//! and pipelines go through the on-disk `VkPipelineCache`.

use ash::vk;

use super::Renderer;
use super::draws::DrawList;
use super::gpu_scene::{self, GpuScene};
use super::target::{self, Outputs};
use super::variant::{Shading, VariantKey};
use crate::error::{Error, Result};
use crate::scene::{Light, MapKind, Material, Scene, UvTransform};
use crate::vk::descriptor::SamplerDesc;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, RasterState, VertexStream};
use crate::vk::shader::ShaderDesc;

/// Why the lecture's shader cannot draw `m` in `scene`, if it cannot: it knows diffuse and
/// tangent-space normal maps on uv set 0 with identity transforms, Phong, opaque surfaces
/// and directional lights only.
fn lecture_unsupported(m: &Material, scene: &Scene) -> Option<String> {
    if scene.lights.iter().any(|l| !matches!(l, Light::Directional { .. })) {
        return Some("the lecture shader supports directional lights only".into());
    }
    for k in MapKind::ALL {
        let Some(map) = m.map(k) else { continue };
        if !matches!(k, MapKind::Diffuse | MapKind::Normal) {
            return Some(format!("the lecture shader has no {} map", k.name()));
        }
        if map.uv_set != 0 || map.transform != UvTransform::default() {
            return Some("the lecture shader reads uv set 0 without transforms".into());
        }
    }
    let extras = m.environment.is_some()
        || m.double_sided
        || m.specular_model != crate::scene::SpecularModel::Phong
        || m.alpha_mode != crate::scene::AlphaMode::Opaque
        || m.emission_color != glam::Vec3::ZERO
        || m.normal_green_down
        || m.normal_two_channel;
    extras.then(|| {
        "the lecture shader is Phong-only, opaque, single-sided, without emission or normal-map options".into()
    })
}

impl Renderer {
    /// A sampler for `desc`, created once.
    pub(crate) fn sampler(&mut self, desc: SamplerDesc) -> Result<()> {
        if !self.samplers.contains_key(&desc) {
            let name = format!(
                "sampler {:?} linear={} mips={} aniso={}",
                desc.address, desc.linear, desc.mipmaps, desc.anisotropy
            );
            let s = self.ctx.create_sampler(&name, &desc)?;
            self.samplers.insert(desc, s);
        }
        Ok(())
    }

    /// Step 1: the variant key of every material, its set-1 layout and its maps' samplers.
    pub(crate) fn prepare_variants(&mut self, scene: &Scene, shading: Shading) -> Result<Vec<VariantKey>> {
        let mut keys = Vec::with_capacity(scene.materials.len());
        let drawn = scene.drawn_materials();
        for (i, m) in scene.materials.iter().enumerate() {
            // Only what is drawn can be refused: a material no object uses keeps the
            // general path's key, and is never bound.
            let shading = match shading {
                Shading::Lecture if !drawn[i] => Shading::Specialized,
                s => s,
            };
            if shading == Shading::Lecture {
                if let Some(why) = lecture_unsupported(m, scene) {
                    return Err(Error::invalid("shading", format!("material `{}`: {why}", m.name)));
                }
            }
            let key = VariantKey::for_material(m, scene, shading);
            if !self.material_layouts.contains_key(&key.maps) {
                let layout =
                    self.ctx.create_set_layout(&format!("set 1 layout ({})", key.name()), &key.material_bindings())?;
                self.material_layouts.insert(key.maps, layout);
            }
            for map in m.maps.iter().flatten() {
                self.sampler(gpu_scene::sampler_desc(map, scene.anisotropy))?;
            }
            keys.push(key);
        }
        Ok(keys)
    }

    /// Step 3: pipelines for the variants drawn, for each set of frame `outputs`, and the sky
    /// pipeline if the sky pass runs.
    pub(crate) fn prepare_pipelines(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        outputs: &[Outputs],
    ) -> Result<()> {
        let mut used: Vec<VariantKey> =
            list.opaque.iter().chain(&list.blended).map(|b| gpu.materials[b.material].key).collect();
        used.sort();
        used.dedup();
        for &out in outputs {
            for &key in &used {
                if !self.pipelines.contains_key(&(key, out)) {
                    let p = self.create_pipeline(&key, out)?;
                    self.pipelines.insert((key, out), p);
                }
            }
            if Renderer::sky_pass(scene) && !self.sky.contains_key(&out) {
                let p = self.create_sky_pipeline(out)?;
                self.sky.insert(out, p);
            }
        }
        Ok(())
    }

    fn create_pipeline(&mut self, key: &VariantKey, outputs: Outputs) -> Result<Pipeline> {
        let defines = key.defines();
        let (vs_file, fs_file) = key.stages();
        let vs = self.shaders.compile(&ShaderDesc { file: vs_file, defines: &defines })?;
        // Only the fragment stage knows about the outputs: one vertex module serves both.
        let fs_defines: Vec<_> = defines.iter().cloned().chain(outputs.defines()).collect();
        let fs = self.shaders.compile(&ShaderDesc { file: fs_file, defines: &fs_defines })?;
        let layout = self.ctx.create_pipeline_layout(
            &format!("layout {}", key.name()),
            &[&self.frame_layout, &self.material_layouts[&key.maps]],
        )?;
        let cull = if key.double_sided { vk::CullModeFlags::NONE } else { vk::CullModeFlags::BACK };
        let blend = key.blends();
        let raster = RasterState { cull, depth_write: !blend, depth_compare: vk::CompareOp::GREATER, blend };
        self.build(&key.name(), &vs, &fs, &layout, &key.streams(), raster, outputs)
    }

    fn create_sky_pipeline(&mut self, outputs: Outputs) -> Result<Pipeline> {
        // The sky shader includes bindings.glsl: every switch off except the environment.
        let mut defines = super::variant::map_defines(0);
        defines.extend(
            [("HAS_TANGENTS", "0"), ("HAS_UV1", "0"), ("HAS_ENVIRONMENT", "1")].map(|(k, v)| (k.into(), v.into())),
        );
        let vs = self.shaders.compile(&ShaderDesc { file: "sky.vert", defines: &defines })?;
        defines.extend(outputs.defines());
        let fs = self.shaders.compile(&ShaderDesc { file: "sky.frag", defines: &defines })?;
        let layout = self.ctx.create_pipeline_layout("layout sky", &[&self.frame_layout])?;
        // Depth 0 is the far plane with reversed Z: GREATER_OR_EQUAL against the cleared 0
        // fills exactly the pixels no object wrote.
        let raster = RasterState {
            cull: vk::CullModeFlags::NONE,
            depth_write: false,
            depth_compare: vk::CompareOp::GREATER_OR_EQUAL,
            blend: false,
        };
        self.build("sky", &vs, &fs, &layout, &[], raster, outputs)
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        &mut self,
        name: &str,
        vs: &[u32],
        fs: &[u32],
        layout: &PipelineLayout,
        streams: &[VertexStream],
        raster: RasterState,
        outputs: Outputs,
    ) -> Result<Pipeline> {
        let pipeline = self.ctx.create_graphics_pipeline(
            &self.pipeline_cache,
            &GraphicsPipelineDesc {
                name,
                vertex: vs,
                fragment: fs,
                streams,
                color_formats: outputs.formats(),
                depth_format: target::DEPTH_FORMAT,
                raster,
                layout,
            },
        )?;
        self.pipelines_created += 1;
        Ok(pipeline)
    }
}
