//! Variants, layouts, samplers and pipelines: created once, on first use, and kept.
//!
//! A pipeline exists per variant key (which includes its render state: blending, culling).
//! Only the variants the drawn objects use are compiled; SPIR-V comes from the shader cache
//! and pipelines go through the on-disk `VkPipelineCache`.

use ash::vk;

use super::Renderer;
use super::draws::DrawList;
use super::gpu_scene::{self, GpuScene};
use super::shadow;
use super::target::{self, Outputs};
use super::variant::{FLAT_LIGHTS_LOCATION, Shading, VariantKey};
use crate::error::{Error, Result};
use crate::scene::{Light, MapKind, Material, Scene, UvTransform};
use crate::vk::descriptor::{SamplerDesc, SetLayout};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, RasterState, VertexStream};
use crate::vk::shader::ShaderDesc;

/// Why the lecture's shader cannot draw `m` in `scene`, if it cannot: it knows diffuse and
/// tangent-space normal maps on uv set 0 with identity transforms, Phong, opaque surfaces
/// and directional lights only.
fn lecture_unsupported(m: &Material, scene: &Scene) -> Option<String> {
    if scene.lights.iter().any(|l| !matches!(l, Light::Directional { .. })) {
        return Some("the lecture shader supports directional lights only".into());
    }
    if shadow::any(scene) {
        return Some("the lecture shader has no shadow maps".into());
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
        || m.normal_encoding != crate::scene::NormalEncoding::Xyz;
    extras.then(|| {
        "the lecture shader is Phong-only, opaque, single-sided, without emission or normal-map options".into()
    })
}

impl Renderer {
    /// A sampler for `desc`, created once.
    pub(crate) fn sampler(&mut self, desc: SamplerDesc) -> Result<()> {
        if !self.samplers.contains_key(&desc) {
            let name = format!(
                "sampler {:?} linear={} mips={} mip-linear={} aniso={} lod-bias={}",
                desc.address,
                desc.linear,
                desc.mipmaps,
                desc.mip_linear,
                desc.anisotropy,
                f32::from(desc.lod_bias_256) / 256.0
            );
            let s = self.ctx.create_sampler(&name, &desc)?;
            self.samplers.insert(desc, s);
        }
        Ok(())
    }

    /// Step 1: the variant key of every material, its set-1 layout and its maps' samplers.
    /// `packing[i]`: which of material i's maps ride in another's alpha (decided once, when
    /// the scene is made resident: [`super::packing`]).
    pub(crate) fn prepare_variants(
        &mut self,
        scene: &Scene,
        shading: Shading,
        packing: &[super::packing::Packing],
    ) -> Result<Vec<VariantKey>> {
        let mut keys = Vec::with_capacity(scene.materials.len());
        let drawn = scene.drawn_materials();
        let mut triangles = vec![0usize; scene.materials.len()];
        for o in &scene.objects {
            if let Some(t) = triangles.get_mut(o.material) {
                *t += o.mesh.triangle_count();
            }
        }
        // The flat light slots a variant may take: on a CPU device, the locations after the
        // first 9 (`VariantKey::flat_lights`); none on a GPU.
        let info = self.ctx.info();
        let flat_slots =
            if info.is_cpu() { (info.max_varying_locations as usize).saturating_sub(FLAT_LIGHTS_LOCATION) } else { 0 };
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
            let key = key.with_packing(packing[i]).with_flat_lights(flat_slots, triangles[i]);
            if !self.material_layouts.contains_key(&key.maps) {
                let layout = self.ctx.create_set_layout(
                    &format!("set 1 layout ({})", key.name()),
                    &key.material_bindings(self.ctx.info().tessellation),
                )?;
                self.material_layouts.insert(key.maps, layout);
            }
            let smooth = super::variant::smooth_texels(m, scene, shading);
            for kind in MapKind::ALL {
                if let Some(map) = m.map(kind) {
                    let smooth = smooth >> kind as u16 & 1 != 0;
                    self.sampler(gpu_scene::sampler_desc(map, smooth, scene.anisotropy, scene.lod_bias))?;
                }
            }
            keys.push(key);
        }
        Ok(keys)
    }

    /// Step 3: pipelines for the variants drawn, for each set of frame `outputs`, the sky
    /// pipeline if the sky pass runs, and the shadow passes' pipelines for the casters of
    /// `plan`. Their SPIR-V and layouts come first, one by one (the compiler and its caches
    /// are this renderer's); then the pipelines are created on every core at once, since the
    /// driver's compilation of each is independent of the others.
    pub(crate) fn prepare_pipelines(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        outputs: &[Outputs],
        plan: &shadow::ShadowPlan,
    ) -> Result<()> {
        let mut used: Vec<VariantKey> =
            list.opaque.iter().chain(&list.blended).map(|b| gpu.materials[b.material].key).collect();
        used.sort();
        used.dedup();
        let mut jobs: Vec<(Slot, PipelineJob)> = Vec::new();
        for &out in outputs {
            for &key in &used {
                if !self.pipelines.contains_key(&(key, out)) && !jobs.iter().any(|(s, _)| *s == Slot::Main(key, out)) {
                    jobs.push((Slot::Main(key, out), self.main_job(&key, out)?));
                }
            }
            if Renderer::sky_pass(scene)
                && !self.sky.contains_key(&out)
                && !jobs.iter().any(|(s, _)| *s == Slot::Sky(out))
            {
                jobs.push((Slot::Sky(out), self.sky_job(out)?));
            }
        }
        let mut casters: Vec<Option<VariantKey>> =
            plan.batches.iter().flatten().flatten().map(|b| b.masked.map(|m| gpu.materials[m].key)).collect();
        casters.sort();
        casters.dedup();
        for key in casters {
            if !self.shadow_pipelines.contains_key(&key) {
                jobs.push((Slot::Shadow(key), self.shadow_job(key)?));
            }
        }
        let (slots, jobs): (Vec<Slot>, Vec<PipelineJob>) = jobs.into_iter().unzip();
        let built = self.build_all(&jobs)?;
        for (slot, p) in slots.into_iter().zip(built) {
            match slot {
                Slot::Main(key, out) => self.pipelines.insert((key, out), p),
                Slot::Sky(out) => self.sky.insert(out, p),
                Slot::Shadow(key) => self.shadow_pipelines.insert(key, p),
            };
        }
        Ok(())
    }

    fn main_job(&mut self, key: &VariantKey, outputs: Outputs) -> Result<PipelineJob> {
        let defines = key.defines();
        let (vs_file, fs_file) = key.stages();
        let vs = self.shaders.compile(&ShaderDesc { file: vs_file, defines: &defines })?;
        let blend = key.blends();
        // Only the fragment stage knows about the outputs: one vertex module serves both. The
        // NaN test hook writes NaN from unblended pipelines only, so a blended fragment drawn
        // over a NaN stays finite and a test sees whether the NaN survives the blend.
        let fs_outputs = Outputs { inject_nan: outputs.inject_nan && !blend, ..outputs };
        let fs_defines: Vec<_> = defines.iter().cloned().chain(fs_outputs.defines()).collect();
        let fs = self.shaders.compile(&ShaderDesc { file: fs_file, defines: &fs_defines })?;
        let tess = self.tessellation(key, &defines, false)?;
        let shadow_layout = if key.has_shadows() { Some(self.shadow_layout(key.shadow_mask())?) } else { None };
        let mut sets = vec![&self.frame_layout, &self.material_layouts[&key.maps]];
        sets.extend(shadow_layout.as_ref());
        let layout = self.ctx.create_pipeline_layout(&format!("layout {}", key.name()), &sets)?;
        let cull = if key.double_sided { vk::CullModeFlags::NONE } else { vk::CullModeFlags::BACK };
        // Alpha-to-coverage on every unblended pipeline of a multisampled target: masked
        // fragments turn their alpha test into coverage, opaque ones write alpha 1 (all samples).
        let raster = RasterState {
            cull,
            depth_write: !blend,
            depth_compare: vk::CompareOp::GREATER,
            blend,
            max_blend_last: outputs.aux == target::Aux::Flag,
            depth_clamp: false,
            samples: outputs.samples,
            alpha_to_coverage: !blend && !outputs.per_sample(),
            sample_shading: outputs.sample_shading,
        };
        Ok(PipelineJob {
            name: key.name(),
            vs,
            tess,
            fs: Some(fs),
            layout,
            streams: key.streams(),
            raster,
            targets: (outputs.formats(self.ctx.info()), target::DEPTH_FORMAT),
        })
    }

    /// The tessellation stages of a displaced variant (none for the others), for the main
    /// pass or the shadow pass.
    fn tessellation(
        &mut self,
        key: &VariantKey,
        defines: &[(String, String)],
        shadow_pass: bool,
    ) -> Result<Option<(Spirv, Spirv)>> {
        let Some((tcs, tes)) = key.tessellation_stages() else { return Ok(None) };
        let mut d = defines.to_vec();
        d.retain(|(k, _)| k != "SHADOW_MASKED");
        d.push(("SHADOW_PASS".into(), (shadow_pass as u8).to_string()));
        let masked = shadow_pass && key.alpha == super::constants::mode::ALPHA_MASK;
        d.push(("SHADOW_MASKED".into(), (masked as u8).to_string()));
        let c = self.shaders.compile(&ShaderDesc { file: tcs, defines: &d })?;
        let e = self.shaders.compile(&ShaderDesc { file: tes, defines: &d })?;
        Ok(Some((c, e)))
    }

    /// The set-2 layout binding the shadow maps of the light slots in `mask`, created once.
    pub(crate) fn shadow_layout(&mut self, mask: u8) -> Result<SetLayout> {
        if let Some(l) = self.shadow_layouts.get(&mask) {
            return Ok(l.clone());
        }
        let l =
            self.ctx.create_set_layout(&format!("set 2 layout (shadow maps {mask:#010b})"), &shadow::bindings(mask))?;
        self.shadow_layouts.insert(mask, l.clone());
        Ok(l)
    }

    /// The shadow pipeline of opaque casters (`None`) or of the casters of a variant whose
    /// material matters to the pass: alpha-tested (the fragment shader discards) or displaced
    /// (the tessellation stages move the surface as in the main pass).
    fn shadow_job(&mut self, masked: Option<VariantKey>) -> Result<PipelineJob> {
        if let Some(key) = masked.filter(|k| k.displacement) {
            return self.displaced_shadow_job(key);
        }
        let mut defines = match masked {
            Some(key) => key.defines(),
            None => {
                let mut d = super::variant::map_defines(0);
                d.extend(
                    [("HAS_TANGENTS", "0"), ("HAS_UV1", "0"), ("HAS_ENVIRONMENT", "0")]
                        .map(|(k, v)| (k.into(), v.into())),
                );
                d
            }
        };
        defines.push(("SHADOW_MASKED".into(), (masked.is_some() as u8).to_string()));
        let vs = self.shaders.compile(&ShaderDesc { file: "shadow.vert", defines: &defines })?;
        let fs = match masked {
            Some(_) => Some(self.shaders.compile(&ShaderDesc { file: "shadow.frag", defines: &defines })?),
            None => None,
        };
        let mut sets = vec![&self.frame_layout];
        if let Some(key) = &masked {
            sets.push(&self.material_layouts[&key.maps]);
        }
        let name = match &masked {
            Some(k) => format!("shadow {}", k.name()),
            None => "shadow (opaque casters)".into(),
        };
        let push = Some((vk::ShaderStageFlags::VERTEX, 64));
        let layout = self.ctx.create_pipeline_layout_with_push(&format!("layout {name}"), &sets, push)?;
        let streams = shadow::caster_streams(masked.as_ref());
        Ok(PipelineJob {
            name,
            vs,
            tess: None,
            fs,
            layout,
            streams,
            raster: SHADOW_RASTER,
            targets: (Vec::new(), shadow::SHADOW_FORMAT),
        })
    }

    /// The shadow pipeline of a displaced variant: the main vertex shader and the same
    /// tessellation (levels from the camera, so the casting surface is the one seen), the
    /// evaluation stage projecting into the layer (push constant); alpha-tested casters also
    /// discard.
    fn displaced_shadow_job(&mut self, key: VariantKey) -> Result<PipelineJob> {
        let masked = key.alpha == super::constants::mode::ALPHA_MASK;
        let mut defines = key.defines();
        let vs = self.shaders.compile(&ShaderDesc { file: "main.vert", defines: &defines })?;
        let tess = self.tessellation(&key, &defines, true)?;
        defines.push(("SHADOW_MASKED".into(), (masked as u8).to_string()));
        let fs = if masked {
            Some(self.shaders.compile(&ShaderDesc { file: "shadow.frag", defines: &defines })?)
        } else {
            None
        };
        let sets = [&self.frame_layout, &self.material_layouts[&key.maps]];
        let name = format!("shadow {}", key.name());
        let push = Some((vk::ShaderStageFlags::TESSELLATION_EVALUATION, 64));
        let layout = self.ctx.create_pipeline_layout_with_push(&format!("layout {name}"), &sets, push)?;
        Ok(PipelineJob {
            name,
            vs,
            tess,
            fs,
            layout,
            streams: key.streams(),
            raster: SHADOW_RASTER,
            targets: (Vec::new(), shadow::SHADOW_FORMAT),
        })
    }

    fn sky_job(&mut self, outputs: Outputs) -> Result<PipelineJob> {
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
            max_blend_last: false,
            depth_clamp: false,
            samples: outputs.samples,
            alpha_to_coverage: false,
            sample_shading: outputs.sample_shading,
        };
        Ok(PipelineJob {
            name: "sky".into(),
            vs,
            tess: None,
            fs: Some(fs),
            layout,
            streams: Vec::new(),
            raster,
            targets: (outputs.formats(self.ctx.info()), target::DEPTH_FORMAT),
        })
    }

    /// The pipelines of `jobs`, in order: created in parallel where there are several
    /// (pipeline creation and the pipeline cache are thread-safe in Vulkan).
    fn build_all(&mut self, jobs: &[PipelineJob]) -> Result<Vec<Pipeline>> {
        let build = |job: &PipelineJob| {
            let tess = job.tess.as_ref().map(|(c, e)| (c.as_slice(), e.as_slice()));
            self.ctx.create_graphics_pipeline(
                &self.pipeline_cache,
                &GraphicsPipelineDesc {
                    name: &job.name,
                    vertex: &job.vs,
                    fragment: job.fs.as_ref().map(|f| f.as_slice()),
                    tessellation: tess,
                    streams: &job.streams,
                    color_formats: &job.targets.0,
                    depth_format: job.targets.1,
                    raster: job.raster,
                    layout: &job.layout,
                },
            )
        };
        let built: Result<Vec<Pipeline>> = if jobs.len() > 1 {
            use rayon::prelude::*;
            jobs.par_iter().map(build).collect()
        } else {
            jobs.iter().map(build).collect()
        };
        let built = built?;
        self.pipelines_created += built.len() as u32;
        Ok(built)
    }
}

/// Every shadow pass's state: no culling (open meshes cast from both sides), standard depth
/// (cleared to 1), and depth clamping (a caster between the light and the map's near plane
/// still writes 0).
const SHADOW_RASTER: RasterState = RasterState {
    cull: vk::CullModeFlags::NONE,
    depth_write: true,
    depth_compare: vk::CompareOp::LESS,
    blend: false,
    max_blend_last: false,
    depth_clamp: true,
    samples: 1,
    alpha_to_coverage: false,
    sample_shading: false,
};

/// Compiled SPIR-V words, shared with the compiler's cache.
type Spirv = std::sync::Arc<Vec<u32>>;

/// Where a created pipeline goes: a material variant's for a set of outputs, the sky's, or
/// a shadow pass's for opaque casters (`None`) or one variant's casters.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Slot {
    Main(VariantKey, Outputs),
    Sky(Outputs),
    Shadow(Option<VariantKey>),
}

/// Everything a pipeline is created from, assembled before the (parallel) creation.
struct PipelineJob {
    name: String,
    vs: Spirv,
    tess: Option<(Spirv, Spirv)>,
    fs: Option<Spirv>,
    layout: PipelineLayout,
    streams: Vec<VertexStream>,
    raster: RasterState,
    targets: (Vec<vk::Format>, vk::Format),
}
