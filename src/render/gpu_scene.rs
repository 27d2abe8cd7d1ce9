//! A scene's GPU resources: vertex streams, index buffers, textures, the environment cube,
//! uniform and storage buffers and descriptor sets, uploaded in one batch and destroyed
//! together.
//!
//! Meshes and textures shared through `Arc` are uploaded once. A mesh's tangent stream and
//! second uv stream are uploaded only when some material drawing it reads them (the
//! uber-shader reads everything, so in uber mode every mesh gets every stream). Mip chains
//! are generated only for textures some map samples with a mipmapped filter.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;
use glam::{Vec2, Vec4};

use super::uniforms;
use super::variant::{Shading, VariantKey, stream};
use crate::error::Result;
use crate::scene::{ColorSpace, Filter, MapKind, Mesh, Scene, Texture, TextureMap, Wrap};
use crate::vk::Context;
use crate::vk::command::Uploader;
use crate::vk::descriptor::SamplerDesc;
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc};

/// One mesh's streams and its object-space bounding sphere.
pub struct GpuMesh {
    /// Stream buffers by location: position, normal, uv, tangent, uv1 (those uploaded).
    pub streams: [Option<Buffer>; 5],
    /// 32-bit indices.
    pub indices: Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// Bounding sphere centre (object space).
    pub center: glam::Vec3,
    /// Bounding sphere radius (object space).
    pub radius: f32,
}

/// One material's set-1 resources.
pub struct GpuMaterial {
    /// Its shader variant.
    pub key: VariantKey,
    /// Material factors.
    pub ubo: Buffer,
    /// Set 1.
    pub set: vk::DescriptorSet,
}

/// Everything a scene put on the GPU.
pub struct GpuScene {
    /// Unique meshes.
    pub meshes: Vec<GpuMesh>,
    /// Mesh index of each scene object.
    pub object_mesh: Vec<usize>,
    /// Materials, in scene order.
    pub materials: Vec<GpuMaterial>,
    /// Unique textures, then the environment cube (or its black stand-in).
    pub textures: Vec<Image>,
    /// Per-frame uniforms (set 0, binding 0).
    pub frame_ubo: Buffer,
    /// Object transforms (set 0, binding 1), one slot per scene object.
    pub transforms: Buffer,
    /// Set 0.
    pub frame_set: vk::DescriptorSet,
    /// Pool for all sets of this scene.
    pub pool: vk::DescriptorPool,
    /// Bytes of vertex and index data uploaded.
    pub geometry_bytes: u64,
}

/// What the upload needs from the renderer: layouts and samplers it created beforehand.
pub struct UploadContext<'a> {
    /// Shader family of this render.
    pub shading: Shading,
    /// Set 0 layout for this scene (with or without the environment binding).
    pub frame_layout: vk::DescriptorSetLayout,
    /// Set 1 layout of each variant.
    pub material_layouts: &'a HashMap<VariantKey, vk::DescriptorSetLayout>,
    /// Sampler of each sampler description.
    pub samplers: &'a HashMap<SamplerDesc, vk::Sampler>,
}

/// The sampler a map asks for.
pub fn sampler_desc(map: &TextureMap, anisotropy: u32) -> SamplerDesc {
    let address = match map.wrap {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    };
    let (linear, mipmaps, aniso) = match map.filter {
        Filter::Nearest => (false, false, 1),
        Filter::Linear => (true, false, 1),
        Filter::Mipmapped => (true, true, 1),
        Filter::Anisotropic => (true, true, anisotropy.max(1)),
    };
    SamplerDesc { address, linear, mipmaps, anisotropy: aniso }
}

/// The sampler of the environment cube and of the uber-shader's neutral texture.
pub const CUBE_SAMPLER: SamplerDesc =
    SamplerDesc { address: vk::SamplerAddressMode::CLAMP_TO_EDGE, linear: true, mipmaps: true, anisotropy: 1 };

/// Full mip chain length for a `w`×`h` image.
pub fn mip_count(w: u32, h: u32) -> u32 {
    32 - w.max(h).max(1).leading_zeros()
}

fn bytes<T: Copy, const N: usize>(items: &[T], to: impl Fn(&T) -> [f32; N]) -> Vec<u8> {
    items.iter().flat_map(|v| to(v).into_iter().flat_map(f32::to_le_bytes)).collect()
}

impl GpuScene {
    /// Uploads `scene`; `keys[i]` is material i's variant.
    pub fn upload(ctx: &Context, scene: &Scene, keys: &[VariantKey], uc: &UploadContext<'_>) -> Result<Self> {
        let mut up = Uploader::new(ctx)?;
        let mut partial = Partial::default();
        let uploaded = match partial.fill(ctx, &mut up, scene, keys, uc.shading) {
            Ok(()) => up.finish(),
            Err(e) => {
                up.abandon();
                Err(e)
            }
        };
        match uploaded.and_then(|_| partial.describe(ctx, scene, keys, uc)) {
            Ok(s) => Ok(s),
            Err(e) => {
                partial.destroy(ctx);
                Err(e)
            }
        }
    }

    /// Destroys every resource (the GPU must be done with them).
    pub fn destroy(self, ctx: &Context) {
        let mut ubos: Vec<Buffer> = self.materials.into_iter().map(|m| m.ubo).collect();
        ubos.push(self.frame_ubo);
        ubos.push(self.transforms);
        Partial { meshes: self.meshes, textures: self.textures, ubos, pool: Some(self.pool), ..Default::default() }
            .destroy(ctx);
    }
}

/// Resources created so far, so a failure half-way frees exactly what exists.
#[derive(Default)]
struct Partial {
    meshes: Vec<GpuMesh>,
    mesh_index: HashMap<*const Mesh, usize>,
    textures: Vec<Image>,
    texture_index: HashMap<*const Texture, usize>,
    neutral: Option<usize>,
    environment: Option<usize>,
    ubos: Vec<Buffer>,
    pool: Option<vk::DescriptorPool>,
    geometry_bytes: u64,
}

impl Partial {
    fn fill(
        &mut self,
        ctx: &Context,
        up: &mut Uploader<'_>,
        scene: &Scene,
        keys: &[VariantKey],
        shading: Shading,
    ) -> Result<()> {
        // Which optional streams each mesh needs, over every object that draws it.
        let mut needs: HashMap<*const Mesh, (bool, bool)> = HashMap::new();
        for o in &scene.objects {
            let k = keys[o.material];
            let e = needs.entry(Arc::as_ptr(&o.mesh)).or_default();
            e.0 |= k.tangents;
            e.1 |= k.uv1;
        }
        for o in &scene.objects {
            let key = Arc::as_ptr(&o.mesh);
            if !self.mesh_index.contains_key(&key) {
                let (t, u) = needs[&key];
                let mesh = upload_mesh(up, &o.mesh, t, u)?;
                self.geometry_bytes += mesh.streams.iter().flatten().map(|b| b.size).sum::<u64>() + mesh.indices.size;
                self.mesh_index.insert(key, self.meshes.len());
                self.meshes.push(mesh);
            }
        }
        let mut mipmapped: HashMap<*const Texture, bool> = HashMap::new();
        for m in &scene.materials {
            for map in m.maps.iter().flatten() {
                *mipmapped.entry(Arc::as_ptr(&map.texture)).or_default() |=
                    matches!(map.filter, Filter::Mipmapped | Filter::Anisotropic);
            }
        }
        for m in &scene.materials {
            for map in m.maps.iter().flatten() {
                let key = Arc::as_ptr(&map.texture);
                if !self.texture_index.contains_key(&key) {
                    let image = upload_texture(ctx, up, &map.texture, mipmapped[&key])?;
                    self.texture_index.insert(key, self.textures.len());
                    self.textures.push(image);
                }
            }
        }
        // Set 0 always has an environment binding; without an environment it holds a 1×1
        // black cube that no shader reads (lavapipe does not tolerate unwritten descriptors).
        let black;
        let env = match &scene.environment {
            Some(env) => env.as_ref(),
            None => {
                let face = || Texture::solid("no environment", [0, 0, 0, 255], ColorSpace::Linear);
                black = Texture::cube("no environment", std::array::from_fn(|_| face()))?;
                &black
            }
        };
        self.environment = Some(self.textures.len());
        self.textures.push(upload_texture(ctx, up, env, scene.environment.is_some())?);
        if shading == Shading::Uber {
            let white = Texture::solid("neutral white", [255; 4], ColorSpace::Linear);
            self.neutral = Some(self.textures.len());
            self.textures.push(upload_texture(ctx, up, &white, false)?);
        }
        Ok(())
    }

    fn describe(
        &mut self,
        ctx: &Context,
        scene: &Scene,
        keys: &[VariantKey],
        uc: &UploadContext<'_>,
    ) -> Result<GpuScene> {
        let n = scene.materials.len() as u32;
        let maps = (MapKind::COUNT as u32) * n + 1;
        let pool = ctx.create_descriptor_pool(&format!("`{}` sets", scene.name), n + 1, n + 1, 1, maps)?;
        self.pool = Some(pool);
        let ubo = |size: usize| BufferDesc::cpu_to_gpu(size as u64, vk::BufferUsageFlags::UNIFORM_BUFFER);
        let frame_ubo = ctx.create_buffer("frame uniforms", &ubo(uniforms::FRAME_UNIFORMS_SIZE))?;
        self.ubos.push(frame_ubo);
        let slots = scene.objects.len().max(1) * uniforms::OBJECT_TRANSFORM_SIZE;
        let ssbo = BufferDesc::cpu_to_gpu(slots as u64, vk::BufferUsageFlags::STORAGE_BUFFER);
        let transforms = ctx.create_buffer("object transforms", &ssbo)?;
        self.ubos.push(transforms);
        let frame_set = ctx.allocate_set("set 0 (frame)", pool, uc.frame_layout)?;
        ctx.write_uniform(frame_set, 0, self.ubos[0].raw, uniforms::FRAME_UNIFORMS_SIZE as u64);
        ctx.write_storage(frame_set, 1, self.ubos[1].raw, slots as u64);
        if let Some(env) = self.environment {
            ctx.write_image(frame_set, 2, self.textures[env].view, uc.samplers[&CUBE_SAMPLER]);
        }
        let mut sets = Vec::with_capacity(keys.len());
        for (m, key) in scene.materials.iter().zip(keys) {
            let mut buf =
                ctx.create_buffer(&format!("material `{}`", m.name), &ubo(uniforms::MATERIAL_UNIFORMS_SIZE))?;
            let written = buf.write(0, &uniforms::material_uniforms(m));
            let raw = buf.raw;
            self.ubos.push(buf);
            written?;
            let layout = *uc
                .material_layouts
                .get(key)
                .unwrap_or_else(|| panic!("renderer did not create the set-1 layout of {}", key.name()));
            let set = ctx.allocate_set(&format!("set 1 (material `{}`)", m.name), pool, layout)?;
            ctx.write_uniform(set, 0, raw, uniforms::MATERIAL_UNIFORMS_SIZE as u64);
            for kind in MapKind::ALL.into_iter().filter(|k| key.has(*k)) {
                let (view, sampler) = match m.map(kind) {
                    Some(map) => (
                        self.textures[self.texture_index[&Arc::as_ptr(&map.texture)]].view,
                        uc.samplers[&sampler_desc(map, scene.anisotropy)],
                    ),
                    None => {
                        let neutral = self.neutral.unwrap_or_else(|| panic!("variant binds an absent map"));
                        (self.textures[neutral].view, uc.samplers[&CUBE_SAMPLER])
                    }
                };
                ctx.write_image(set, kind as u32 + 1, view, sampler);
            }
            sets.push(set);
        }
        let object_mesh = scene.objects.iter().map(|o| self.mesh_index[&Arc::as_ptr(&o.mesh)]).collect();
        let mut ubos = std::mem::take(&mut self.ubos).into_iter();
        let (Some(frame_ubo), Some(transforms)) = (ubos.next(), ubos.next()) else {
            unreachable!("frame and transform buffers were pushed first")
        };
        let materials =
            keys.iter().zip(ubos).zip(sets).map(|((key, ubo), set)| GpuMaterial { key: *key, ubo, set }).collect();
        Ok(GpuScene {
            meshes: std::mem::take(&mut self.meshes),
            object_mesh,
            materials,
            textures: std::mem::take(&mut self.textures),
            frame_ubo,
            transforms,
            frame_set,
            pool,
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

/// Uploads one mesh's streams; on failure frees the streams already created.
fn upload_mesh(up: &mut Uploader<'_>, mesh: &Mesh, tangents: bool, uv1: bool) -> Result<GpuMesh> {
    let mut done: Vec<Buffer> = Vec::new();
    match upload_streams(up, mesh, tangents, uv1, &mut done) {
        Ok(m) => Ok(m),
        Err(e) => {
            for b in done {
                up.context().destroy_buffer(b);
            }
            Err(e)
        }
    }
}

fn upload_streams(
    up: &mut Uploader<'_>,
    mesh: &Mesh,
    tangents: bool,
    uv1: bool,
    done: &mut Vec<Buffer>,
) -> Result<GpuMesh> {
    let mut data: Vec<(u32, &str, Vec<u8>)> = vec![
        (stream::POSITION, "positions", bytes(&mesh.positions, |v| v.to_array())),
        (stream::NORMAL, "normals", bytes(&mesh.normals, |v| v.to_array())),
        (stream::UV, "uvs", bytes(&mesh.uvs, |v| v.to_array())),
    ];
    if tangents {
        // The uber-shader reads tangents from every mesh; a mesh without them gets +u, w = +1.
        let t = if mesh.tangents.is_empty() {
            vec![Vec4::new(1.0, 0.0, 0.0, 1.0); mesh.positions.len()]
        } else {
            mesh.tangents.clone()
        };
        data.push((stream::TANGENT, "tangents", bytes(&t, |v| v.to_array())));
    }
    if uv1 {
        let uvs: &[Vec2] = if mesh.uvs1.is_empty() { &mesh.uvs } else { &mesh.uvs1 };
        data.push((stream::UV1, "uvs1", bytes(uvs, |v| v.to_array())));
    }
    let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    data.push((u32::MAX, "indices", index_bytes));
    let mut locations = Vec::with_capacity(data.len());
    for (location, what, bytes) in data {
        let usage =
            if location == u32::MAX { vk::BufferUsageFlags::INDEX_BUFFER } else { vk::BufferUsageFlags::VERTEX_BUFFER };
        done.push(up.buffer(&format!("mesh `{}` {what}", mesh.name), usage, &bytes)?);
        locations.push(location);
    }
    let mut streams: [Option<Buffer>; 5] = Default::default();
    let mut indices = None;
    for (location, buffer) in locations.into_iter().zip(done.drain(..)) {
        match streams.get_mut(location as usize) {
            Some(slot) => *slot = Some(buffer),
            None => indices = Some(buffer),
        }
    }
    let indices = indices.unwrap_or_else(|| unreachable!("the index buffer was uploaded last"));
    let (lo, hi) = mesh.bounds();
    let center = (lo + hi) * 0.5;
    let radius = mesh.positions.iter().map(|p| p.distance(center)).fold(0.0, f32::max);
    Ok(GpuMesh { streams, indices, index_count: mesh.indices.len() as u32, center, radius })
}

fn upload_texture(ctx: &Context, up: &mut Uploader<'_>, tex: &Texture, mipmapped: bool) -> Result<Image> {
    let (format, texel_bytes) = match tex.color_space {
        ColorSpace::Srgb => (vk::Format::R8G8B8A8_SRGB, 4),
        ColorSpace::Linear => (vk::Format::R8G8B8A8_UNORM, 4),
        ColorSpace::Float => (vk::Format::R32G32B32A32_SFLOAT, 16),
    };
    let blit = vk::FormatFeatureFlags::BLIT_SRC
        | vk::FormatFeatureFlags::BLIT_DST
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
    let levels = if mipmapped && ctx.format_supports(format, blit) { mip_count(tex.width, tex.height) } else { 1 };
    let mut desc = ImageDesc::new_2d(format, [tex.width, tex.height], vk::ImageUsageFlags::SAMPLED).mip_levels(levels);
    desc.layers = tex.layers;
    let float_bytes: Vec<u8>;
    let data: &[u8] = if tex.color_space == ColorSpace::Float {
        float_bytes = tex.rgba32f.iter().flat_map(|f| f.to_le_bytes()).collect();
        &float_bytes
    } else {
        &tex.rgba8
    };
    up.image(&format!("texture `{}`", tex.name), &desc, data, texel_bytes)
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
