//! A scene's GPU resources: vertex streams, index buffers, textures, uniform buffers and
//! descriptor sets, uploaded in one batch and destroyed together.
//!
//! Meshes and textures shared through `Arc` are uploaded once. A mesh's tangent stream is
//! uploaded only when some object draws it with a material that reads tangents.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use super::uniforms;
use super::variant::{VariantKey, binding};
use crate::error::Result;
use crate::scene::{ColorSpace, Mesh, Scene, Texture};
use crate::vk::Context;
use crate::vk::command::Uploader;
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc};

/// One mesh's streams.
pub struct GpuMesh {
    /// Stream buffers by location: position, normal, uv, tangent (if uploaded).
    pub streams: Vec<Option<Buffer>>,
    /// 32-bit indices.
    pub indices: Buffer,
    /// Number of indices.
    pub index_count: u32,
}

/// One material's set-1 resources.
pub struct GpuMaterial {
    /// Its shader variant.
    pub key: VariantKey,
    /// Material factors.
    pub ubo: Buffer,
    /// Set 1 (allocated once the variant's layout exists).
    pub set: vk::DescriptorSet,
}

/// One draw: a mesh with a material and a transform.
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    /// Index into `GpuScene::meshes`.
    pub mesh: usize,
    /// Index into `GpuScene::materials`.
    pub material: usize,
    /// Object → world.
    pub transform: glam::Mat4,
}

/// Everything a scene put on the GPU.
pub struct GpuScene {
    /// Unique meshes.
    pub meshes: Vec<GpuMesh>,
    /// Materials, in scene order.
    pub materials: Vec<GpuMaterial>,
    /// Unique textures.
    pub textures: Vec<Image>,
    /// Per-frame uniforms (set 0, binding 0).
    pub frame_ubo: Buffer,
    /// Set 0.
    pub frame_set: vk::DescriptorSet,
    /// Pool for all sets of this scene.
    pub pool: vk::DescriptorPool,
    /// Draws sorted by (variant, material, mesh) so state changes are minimal.
    pub draws: Vec<Draw>,
    /// Bytes of vertex and index data uploaded.
    pub geometry_bytes: u64,
}

fn f32_bytes<T: Copy, const N: usize>(items: &[T], to: impl Fn(&T) -> [f32; N]) -> Vec<u8> {
    items.iter().flat_map(|v| to(v).into_iter().flat_map(f32::to_le_bytes)).collect()
}

/// Full mip chain length for a `w`×`h` image.
pub fn mip_count(w: u32, h: u32) -> u32 {
    32 - w.max(h).max(1).leading_zeros()
}

impl GpuScene {
    /// Uploads `scene`. `frame_layout` is set 0's layout; `material_layouts` holds set 1's
    /// layout for every variant the scene's materials need; `sampler` samples every map.
    pub fn upload(
        ctx: &Context,
        scene: &Scene,
        frame_layout: vk::DescriptorSetLayout,
        material_layouts: &HashMap<VariantKey, vk::DescriptorSetLayout>,
        sampler: vk::Sampler,
    ) -> Result<Self> {
        scene.validate()?;
        let mut up = Uploader::new(ctx)?;
        let mut partial = PartialScene::default();
        let uploaded = match partial.fill(ctx, &mut up, scene) {
            Ok(()) => up.finish(),
            Err(e) => {
                up.abandon();
                Err(e)
            }
        };
        match uploaded.and_then(|_| partial.describe(ctx, scene, frame_layout, material_layouts, sampler)) {
            Ok(s) => Ok(s),
            Err(e) => {
                partial.destroy(ctx);
                Err(e)
            }
        }
    }

    /// Destroys every resource (the GPU must be idle with respect to them).
    pub fn destroy(self, ctx: &Context) {
        let partial = PartialScene {
            meshes: self.meshes,
            textures: self.textures,
            ubos: self.materials.into_iter().map(|m| m.ubo).chain([self.frame_ubo]).collect(),
            pool: Some(self.pool),
            ..Default::default()
        };
        partial.destroy(ctx);
    }
}

/// Resources created so far, so a failure half-way frees exactly what exists.
#[derive(Default)]
struct PartialScene {
    meshes: Vec<GpuMesh>,
    mesh_index: HashMap<*const Mesh, usize>,
    textures: Vec<Image>,
    texture_index: HashMap<*const Texture, usize>,
    ubos: Vec<Buffer>,
    pool: Option<vk::DescriptorPool>,
    geometry_bytes: u64,
}

impl PartialScene {
    fn fill(&mut self, ctx: &Context, up: &mut Uploader<'_>, scene: &Scene) -> Result<()> {
        let mut needs_tangents: HashMap<*const Mesh, bool> = HashMap::new();
        for o in &scene.objects {
            let t = scene.materials[o.material].needs_tangents();
            *needs_tangents.entry(Arc::as_ptr(&o.mesh)).or_default() |= t;
        }
        for o in &scene.objects {
            let key = Arc::as_ptr(&o.mesh);
            if !self.mesh_index.contains_key(&key) {
                let mesh = upload_mesh(up, &o.mesh, needs_tangents[&key])?;
                self.geometry_bytes += mesh.streams.iter().flatten().map(|b| b.size).sum::<u64>() + mesh.indices.size;
                self.mesh_index.insert(key, self.meshes.len());
                self.meshes.push(mesh);
            }
        }
        for m in &scene.materials {
            for tex in [&m.diffuse_map, &m.normal_map].into_iter().flatten() {
                let key = Arc::as_ptr(tex);
                if !self.texture_index.contains_key(&key) {
                    let image = upload_texture(ctx, up, tex)?;
                    self.texture_index.insert(key, self.textures.len());
                    self.textures.push(image);
                }
            }
        }
        Ok(())
    }

    fn describe(
        &mut self,
        ctx: &Context,
        scene: &Scene,
        frame_layout: vk::DescriptorSetLayout,
        material_layouts: &HashMap<VariantKey, vk::DescriptorSetLayout>,
        sampler: vk::Sampler,
    ) -> Result<GpuScene> {
        let n = scene.materials.len() as u32;
        let pool = ctx.create_descriptor_pool(&format!("{} sets", scene.name), n + 1, n + 1, n * 2)?;
        self.pool = Some(pool);
        let ubo_desc = |size: usize| BufferDesc::cpu_to_gpu(size as u64, vk::BufferUsageFlags::UNIFORM_BUFFER);
        let mut frame_ubo = ctx.create_buffer("frame uniforms", &ubo_desc(uniforms::FRAME_UNIFORMS_SIZE))?;
        let written = frame_ubo.write(0, &vec![0; uniforms::FRAME_UNIFORMS_SIZE]);
        self.ubos.push(frame_ubo);
        written?;
        let frame_set = ctx.allocate_set("set 0 (frame)", pool, frame_layout)?;
        let frame_raw = self.ubos[0].raw;
        ctx.write_uniform(frame_set, 0, frame_raw, uniforms::FRAME_UNIFORMS_SIZE as u64);
        let mut materials = Vec::new();
        for m in &scene.materials {
            let key = VariantKey::for_material(m, scene.lights.len());
            let mut ubo =
                ctx.create_buffer(&format!("material `{}`", m.name), &ubo_desc(uniforms::MATERIAL_UNIFORMS_SIZE))?;
            let written = ubo.write(0, &uniforms::material_uniforms(m));
            let raw = ubo.raw;
            self.ubos.push(ubo);
            written?;
            let layout = *material_layouts
                .get(&key)
                .unwrap_or_else(|| panic!("renderer did not create the set-1 layout of {}", key.name()));
            let set = ctx.allocate_set(&format!("set 1 (material `{}`)", m.name), pool, layout)?;
            ctx.write_uniform(set, binding::MATERIAL, raw, uniforms::MATERIAL_UNIFORMS_SIZE as u64);
            for (b, tex) in [(binding::DIFFUSE_MAP, &m.diffuse_map), (binding::NORMAL_MAP, &m.normal_map)] {
                if let Some(t) = tex {
                    let image = &self.textures[self.texture_index[&Arc::as_ptr(t)]];
                    ctx.write_image(set, b, image.view, sampler);
                }
            }
            materials.push((key, set));
        }
        let mut draws: Vec<Draw> = scene
            .objects
            .iter()
            .map(|o| Draw {
                mesh: self.mesh_index[&Arc::as_ptr(&o.mesh)],
                material: o.material,
                transform: o.transform,
            })
            .collect();
        draws.sort_by_key(|d| (materials[d.material].0, d.material, d.mesh));
        let mut ubos = std::mem::take(&mut self.ubos).into_iter();
        let frame_ubo = ubos.next().ok_or_else(|| crate::Error::invalid("scene", "no frame buffer"))?;
        let materials =
            materials.into_iter().zip(ubos).map(|((key, set), ubo)| GpuMaterial { key, ubo, set }).collect();
        Ok(GpuScene {
            meshes: std::mem::take(&mut self.meshes),
            materials,
            textures: std::mem::take(&mut self.textures),
            frame_ubo,
            frame_set,
            pool,
            draws,
            geometry_bytes: self.geometry_bytes,
        })
    }

    fn destroy(self, ctx: &Context) {
        for m in self.meshes {
            for b in m.streams.into_iter().flatten() {
                ctx.destroy_buffer(b);
            }
            ctx.destroy_buffer(m.indices);
        }
        for t in self.textures {
            ctx.destroy_image(t);
        }
        for b in self.ubos {
            ctx.destroy_buffer(b);
        }
        if let Some(p) = self.pool {
            // SAFETY: no command buffer using the pool's sets is pending.
            unsafe { ctx.device.destroy_descriptor_pool(p, None) };
        }
    }
}

fn upload_mesh(up: &mut Uploader<'_>, mesh: &Mesh, tangents: bool) -> Result<GpuMesh> {
    let usage = vk::BufferUsageFlags::VERTEX_BUFFER;
    let name = |s: &str| format!("mesh `{}` {s}", mesh.name);
    let mut streams = vec![
        Some(up.buffer(&name("positions"), usage, &f32_bytes(&mesh.positions, |v| v.to_array()))?),
        Some(up.buffer(&name("normals"), usage, &f32_bytes(&mesh.normals, |v| v.to_array()))?),
        Some(up.buffer(&name("uvs"), usage, &f32_bytes(&mesh.uvs, |v| v.to_array()))?),
        None,
    ];
    if tangents {
        streams[3] = Some(up.buffer(&name("tangents"), usage, &f32_bytes(&mesh.tangents, |v| v.to_array()))?);
    }
    let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    let indices = up.buffer(&name("indices"), vk::BufferUsageFlags::INDEX_BUFFER, &index_bytes)?;
    Ok(GpuMesh { streams, indices, index_count: mesh.indices.len() as u32 })
}

fn upload_texture(ctx: &Context, up: &mut Uploader<'_>, tex: &Texture) -> Result<Image> {
    let format = match tex.color_space {
        ColorSpace::Srgb => vk::Format::R8G8B8A8_SRGB,
        ColorSpace::Linear => vk::Format::R8G8B8A8_UNORM,
    };
    let blit = vk::FormatFeatureFlags::BLIT_SRC
        | vk::FormatFeatureFlags::BLIT_DST
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
    let levels = if ctx.format_supports(format, blit) { mip_count(tex.width, tex.height) } else { 1 };
    let desc = ImageDesc::new_2d(format, [tex.width, tex.height], vk::ImageUsageFlags::SAMPLED).mip_levels(levels);
    up.image(&format!("texture `{}`", tex.name), &desc, &tex.rgba8)
}

#[cfg(test)]
mod tests {
    #[test]
    fn mip_chain_lengths() {
        assert_eq!(super::mip_count(1, 1), 1);
        assert_eq!(super::mip_count(512, 512), 10);
        assert_eq!(super::mip_count(640, 1), 10);
    }
}
