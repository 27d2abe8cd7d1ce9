//! A scene's GPU resources that stay the same from frame to frame: vertex streams, index
//! buffers, textures, the environment cube, and each material's uniform buffer and set 1 —
//! uploaded in one batch and freed together when the [`GpuScene`] drops.
//!
//! Meshes and textures shared through `Arc` are uploaded once. A mesh's tangent stream and
//! second uv stream are uploaded only when some material drawing it reads them (the
//! uber-shader reads everything, so in uber mode every mesh gets every stream). Mip chains
//! are generated only for textures some map samples with a mipmapped filter.

use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use super::constants::set1;
use super::variant::{Shading, VariantKey, smooth_texels, stream};
use super::{packing, uniforms, vertex_order};
use crate::error::{Error, Result};
use crate::scene::{
    ColorSpace, Filter, MapKind, Material, Mesh, Scene, SrgbStorage, Texture, TextureMap, Wrap, mipmap, storage,
};
use crate::vk::Context;
use crate::vk::descriptor::{DescriptorSet, Resource, Sampler, SamplerDesc, SetDesc, SetLayout};
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc, IndexBuffer, IndexSource};
use crate::vk::upload::{ImageUpload, Texels, Uploader};

/// The vertex streams and indices of meshes that have the same streams, in one set of
/// vertex buffers and one index buffer: a frame binds a pool once and each draw names its
/// mesh's part (first index and base vertex), instead of binding each mesh's own buffers
/// (on a CPU driver every bind is a recorded command, so this is most of a draw's cost).
pub(crate) struct MeshPool {
    /// Stream buffers by location: position, normal, uv, tangent, uv1 (those its meshes have).
    pub streams: [Option<Buffer>; 5],
    /// 32-bit indices, one part per mesh.
    pub indices: IndexBuffer,
    /// How many of its meshes have their vertices renumbered for llvmpipe's vertex cache
    /// ([`vertex_order`]).
    pub renumbered: u32,
}

impl MeshPool {
    fn bytes(&self) -> u64 {
        self.streams.iter().flatten().map(Buffer::size).sum::<u64>() + self.indices.size()
    }
}

/// One mesh: where its streams live and its object-space bounding sphere.
pub(crate) struct GpuMesh {
    /// The mesh it was made from, held so its address — the key meshes are found by —
    /// cannot be reused by another mesh while this one is resident.
    pub source: Arc<Mesh>,
    /// Whether the tangent and second-uv streams were uploaded.
    pub has: (bool, bool),
    /// Its pool, in `GpuScene::pools`.
    pub pool: usize,
    /// Its part of the pool's index buffer.
    pub part: usize,
    /// Bounding sphere centre (object space).
    pub center: glam::Vec3,
    /// Bounding sphere radius (object space).
    pub radius: f32,
    /// The plane every vertex lies on, if the mesh is flat (`shadow::mesh_plane`): a flat
    /// caster may be left out of a shadow pass.
    pub plane: Option<glam::DVec4>,
}

/// One material's shader variant and its set 1 (which keeps its uniform buffer and maps).
pub(crate) struct GpuMaterial {
    /// Its shader variant.
    pub key: VariantKey,
    /// Set 1.
    pub set: DescriptorSet,
}

/// Everything of a scene that does not change from frame to frame, on the GPU.
pub(crate) struct GpuScene {
    /// The meshes' streams and indices, one pool per combination of streams.
    pub pools: Vec<MeshPool>,
    /// Unique meshes.
    pub meshes: Vec<GpuMesh>,
    /// Mesh index of each scene object.
    pub object_mesh: Vec<usize>,
    /// Materials, in scene order.
    pub materials: Vec<GpuMaterial>,
    /// The environment cube (or a black stand-in), bound in every frame's set 0.
    pub environment: Image,
    /// Bytes of vertex and index data uploaded.
    pub geometry_bytes: u64,
    /// Bytes of texels uploaded (the scene's maps, packed ones, their mip chains and the
    /// environment), as the GPU images hold them.
    pub texture_bytes: u64,
    /// How the sRGB colour maps were stored ([`SrgbStorage::Auto`] resolved for the device).
    pub srgb_storage: SrgbStorage,
}

/// What the upload needs from the renderer: layouts and samplers it created beforehand.
pub(crate) struct UploadContext<'a> {
    /// Shader family of this render.
    pub shading: Shading,
    /// Set 1 layout of each variant.
    pub material_layouts: &'a HashMap<u16, SetLayout>,
    /// Sampler of each sampler description.
    pub samplers: &'a HashMap<SamplerDesc, Sampler>,
}

/// The sampler a map asks for, with the scene's anisotropy and level-of-detail bias (which
/// only a mipmapped map takes); `smooth`, a nearest map whose texel edges the shader
/// anti-aliases ([`super::variant::smooth_texels`]), is read bilinearly at level 0, the shader
/// choosing where within the texel.
pub(crate) fn sampler_desc(map: &TextureMap, smooth: bool, anisotropy: u32, lod_bias: f32) -> SamplerDesc {
    let address = match map.wrap {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        Wrap::ClampToBorder => vk::SamplerAddressMode::CLAMP_TO_BORDER,
    };
    let f = map.filter;
    let aniso = if f == Filter::Anisotropic { anisotropy.max(1) } else { 1 };
    SamplerDesc {
        address,
        linear: smooth || f.linear_texels(),
        mipmaps: f.uses_mips(),
        mip_linear: f.linear_mips(),
        anisotropy: aniso,
        lod_bias_256: if f.uses_mips() { (lod_bias * 256.0).round() as i16 } else { 0 },
        compare: false,
    }
}

/// The sampler of the environment cube and of the uber-shader's neutral texture.
pub(crate) const CUBE_SAMPLER: SamplerDesc = SamplerDesc {
    address: vk::SamplerAddressMode::CLAMP_TO_EDGE,
    linear: true,
    mipmaps: true,
    mip_linear: true,
    anisotropy: 1,
    lod_bias_256: 0,
    compare: false,
};

/// Direction `v` (made unit length; zero stays zero) and `w` (a sign, or 0) as
/// [`UNIT_FORMAT`](super::variant::UNIT_FORMAT): each component rounded to the nearest of
/// 65,535 steps over [−1, 1], which the vertex fetch reads back as `k / 32767`.
pub(crate) fn unit_snorm16(v: glam::Vec3, w: f32) -> [i16; 4] {
    let q = |x: f32| (x.clamp(-1.0, 1.0) * 32767.0).round() as i16;
    let u = v.normalize_or_zero();
    [q(u.x), q(u.y), q(u.z), q(w)]
}

/// The bytes of vertex data as the GPU reads them (lamina runs on little-endian hosts, as
/// every Vulkan driver's host does): no copy.
fn bytes<T: bytemuck::Pod>(items: &[T]) -> &[u8] {
    bytemuck::cast_slice(items)
}

impl GpuScene {
    /// Uploads `scene` in one submission; `keys[i]` is material i's variant.
    pub fn upload(ctx: &Context, scene: &Scene, keys: &[VariantKey], uc: &UploadContext<'_>) -> Result<Self> {
        let mut up = Uploader::new(ctx)?;
        let (pools, meshes, object_mesh) = upload_meshes(&mut up, scene, keys)?;
        let geometry_bytes = pools.iter().map(MeshPool::bytes).sum();
        let storage = Storage { srgb: srgb_storage(ctx, scene.srgb_storage)?, unorm16: ctx.info().unorm16_textures };
        let (textures, map_bytes) = upload_textures(ctx, &mut up, scene, keys, storage)?;
        let (environment, environment_bytes) = upload_environment(ctx, &mut up, scene, storage)?;
        let texture_bytes = map_bytes + environment_bytes;
        let neutral = match uc.shading {
            Shading::Uber => {
                let white = Texture::solid("neutral white", [255; 4], ColorSpace::Linear);
                Some(upload_texture(&mut up, &white, &[], storage)?)
            }
            _ => None,
        };
        let materials = material_sets(ctx, scene, keys, uc, &textures, neutral.as_ref())?;
        // Submitted, not waited for: the upload's last barrier orders every later use.
        up.finish()?;
        Ok(GpuScene {
            pools,
            meshes,
            object_mesh,
            materials,
            environment,
            geometry_bytes,
            texture_bytes,
            srgb_storage: storage.srgb,
        })
    }
}

/// The optional streams (tangents, uv set 1) each distinct mesh needs, over every object
/// that draws it.
fn stream_needs(scene: &Scene, keys: &[VariantKey]) -> HashMap<*const Mesh, (bool, bool)> {
    let mut needs: HashMap<*const Mesh, (bool, bool)> = HashMap::new();
    for o in &scene.objects {
        let k = keys[o.material];
        let e = needs.entry(Arc::as_ptr(&o.mesh)).or_default();
        e.0 |= k.tangents;
        e.1 |= k.uv1;
    }
    needs
}

/// Each distinct mesh once, with the optional streams some material drawing it reads; the
/// meshes that read the same streams share a pool.
fn upload_meshes(
    up: &mut Uploader<'_>,
    scene: &Scene,
    keys: &[VariantKey],
) -> Result<(Vec<MeshPool>, Vec<GpuMesh>, Vec<usize>)> {
    let needs = stream_needs(scene, keys);
    let mut index: HashMap<*const Mesh, usize> = HashMap::new();
    let mut unique: Vec<&Arc<Mesh>> = Vec::new();
    let mut object_mesh = Vec::with_capacity(scene.objects.len());
    for o in &scene.objects {
        let i = *index.entry(Arc::as_ptr(&o.mesh)).or_insert_with(|| {
            unique.push(&o.mesh);
            unique.len() - 1
        });
        object_mesh.push(i);
    }
    // Meshes by the streams they get, in order of first appearance.
    let mut groups: Vec<((bool, bool), Vec<usize>)> = Vec::new();
    for (i, m) in unique.iter().enumerate() {
        let has = needs[&Arc::as_ptr(m)];
        match groups.iter_mut().find(|(h, _)| *h == has) {
            Some(g) => g.1.push(i),
            None => groups.push((has, vec![i])),
        }
    }
    let mut placed: Vec<Option<GpuMesh>> = unique.iter().map(|_| None).collect();
    let mut pools = Vec::new();
    for (has, members) in groups {
        for chunk in pool_chunks(&unique, &members) {
            let sources: Vec<&Arc<Mesh>> = chunk.iter().map(|&i| unique[i]).collect();
            let (pool, parts) = upload_pool(up, &sources, has)?;
            for (&i, part) in chunk.iter().zip(parts) {
                placed[i] = Some(placed_mesh(unique[i], has, pools.len(), part));
            }
            pools.push(pool);
        }
    }
    let meshes = placed.into_iter().map(|m| m.expect("every mesh is in a pool")).collect();
    Ok((pools, meshes, object_mesh))
}

/// Splits `members` into runs whose vertices fit a signed 32-bit base vertex and whose
/// indices fit a 32-bit count (Vulkan's `vertexOffset` and `firstIndex`).
fn pool_chunks(unique: &[&Arc<Mesh>], members: &[usize]) -> Vec<Vec<usize>> {
    const MAX_VERTICES: u64 = i32::MAX as u64;
    const MAX_INDICES: u64 = u32::MAX as u64;
    let mut chunks: Vec<Vec<usize>> = Vec::new();
    let (mut vertices, mut indices) = (0u64, 0u64);
    for &i in members {
        let (v, n) = (unique[i].positions.len() as u64, unique[i].indices.len() as u64);
        if chunks.is_empty() || vertices + v > MAX_VERTICES || indices + n > MAX_INDICES {
            chunks.push(Vec::new());
            (vertices, indices) = (0, 0);
        }
        chunks.last_mut().expect("a chunk was pushed").push(i);
        (vertices, indices) = (vertices + v, indices + n);
    }
    chunks
}

fn placed_mesh(mesh: &Arc<Mesh>, has: (bool, bool), pool: usize, part: usize) -> GpuMesh {
    let (lo, hi) = mesh.bounds();
    let center = (lo + hi) * 0.5;
    let radius = mesh.positions.iter().map(|p| p.distance(center)).fold(0.0, f32::max);
    let plane = super::shadow::mesh_plane(mesh);
    GpuMesh { source: mesh.clone(), has, pool, part, center, radius, plane }
}

impl GpuScene {
    /// The resident mesh of `object` of `scene` (uploading it, in its own submission and its
    /// own pool, when it is new or lacks a stream its material reads): what adding an object
    /// to a prepared scene costs. A mesh uploaded again with more streams leaves its old
    /// copy in its pool until the scene drops.
    pub fn mesh_for(&mut self, ctx: &Context, mesh: &Arc<Mesh>, key: VariantKey) -> Result<usize> {
        let found = self.meshes.iter().position(|m| Arc::ptr_eq(&m.source, mesh));
        if let Some(i) = found {
            let (t, u) = self.meshes[i].has;
            if (t || !key.tangents) && (u || !key.uv1) {
                return Ok(i);
            }
        }
        let mut up = Uploader::new(ctx)?;
        let (t, u) = found.map_or((false, false), |i| self.meshes[i].has);
        let has = (t || key.tangents, u || key.uv1);
        let (pool, parts) = upload_pool(&mut up, &[mesh], has)?;
        up.finish()?;
        self.geometry_bytes += pool.bytes();
        let uploaded = placed_mesh(mesh, has, self.pools.len(), parts[0]);
        self.pools.push(pool);
        match found {
            // Objects already drawing it keep working: the new one has every stream the old had.
            Some(i) => self.meshes[i] = uploaded,
            None => self.meshes.push(uploaded),
        }
        Ok(found.unwrap_or(self.meshes.len() - 1))
    }
}

/// Which image a material's map binds: a texture of the scene (the second pointer null), or
/// a diffuse texture with a specular texture packed into its alpha.
type TextureKey = (*const Texture, *const Texture);

/// The image `key` binds for map `kind` of material `m`, if it binds one: its key, the map,
/// and the map packed into its alpha.
fn texture_key<'m>(
    m: &'m Material,
    key: &VariantKey,
    kind: MapKind,
) -> Option<(TextureKey, &'m TextureMap, Option<&'m TextureMap>)> {
    let map = m.map(kind).filter(|_| key.has(kind))?;
    let packed = key.packing.guest(kind).and_then(|g| m.map(g));
    let other = packed.map_or(std::ptr::null(), |s| Arc::as_ptr(&s.texture));
    Some(((Arc::as_ptr(&map.texture), other), map, packed))
}

/// Each distinct image the variants bind, once: the scene's textures and the packed ones
/// (a texture only some packed map uses is not uploaded by itself). Mip chains only for
/// those some map samples with mipmaps.
fn upload_textures(
    ctx: &Context,
    up: &mut Uploader<'_>,
    scene: &Scene,
    keys: &[VariantKey],
    storage: Storage,
) -> Result<(HashMap<TextureKey, Image>, u64)> {
    let mut mipmapped: HashMap<TextureKey, bool> = HashMap::new();
    let mut unique: Vec<(TextureKey, &TextureMap, Option<&TextureMap>)> = Vec::new();
    for (m, key) in scene.materials.iter().zip(keys) {
        for (tk, map, packed) in MapKind::ALL.into_iter().filter_map(|kind| texture_key(m, key, kind)) {
            let e = mipmapped.entry(tk).or_insert_with(|| {
                unique.push((tk, map, packed));
                false
            });
            *e |= map.filter.uses_mips();
        }
    }
    // Packing and the chains of all textures at once, on every core.
    use rayon::prelude::*;
    let jobs: Vec<(&TextureMap, Option<&TextureMap>, bool)> =
        unique.iter().map(|&(tk, map, spec)| (map, spec, mipmapped[&tk])).collect();
    type Made = (Option<Texture>, Vec<Vec<u8>>);
    let made: Vec<Made> = jobs
        .par_iter()
        .map(|&(map, spec, mipmapped)| {
            let packed = spec.map(|s| packing::packed_texture(&map.texture, &s.texture));
            let chain = levels(ctx, packed.as_ref().unwrap_or(&map.texture), mipmapped, storage);
            (packed, chain)
        })
        .collect();
    let uploads: Vec<ImageUpload<'_>> = unique
        .iter()
        .zip(&made)
        .map(|((_, map, _), (packed, chain))| texture_upload(packed.as_ref().unwrap_or(&map.texture), chain, storage))
        .collect();
    let bytes = uploads.iter().map(ImageUpload::bytes).sum();
    let made_images = up.images(&uploads)?;
    let images: HashMap<TextureKey, Image> = unique.iter().map(|&(tk, _, _)| tk).zip(made_images).collect();
    Ok((images, bytes))
}

/// The environment cube; without one, a 1×1 black cube that no shader reads (set 0 always
/// has the binding, and lavapipe does not tolerate unwritten descriptors).
/// Returns it with the bytes of the scene's environment (0 for the stand-in).
fn upload_environment(ctx: &Context, up: &mut Uploader<'_>, scene: &Scene, storage: Storage) -> Result<(Image, u64)> {
    match &scene.environment {
        Some(env) => {
            let chain = levels(ctx, env, true, storage);
            let bytes = texture_upload(env, &chain, storage).bytes();
            Ok((upload_texture(up, env, &chain, storage)?, bytes))
        }
        None => {
            let face = || Texture::solid("no environment", [0, 0, 0, 255], ColorSpace::Linear);
            let black = Texture::cube("no environment", std::array::from_fn(|_| face()))?;
            Ok((upload_texture(up, &black, &[], storage)?, 0))
        }
    }
}

/// Every material's uniform buffer and set 1, in one descriptor pool.
fn material_sets(
    ctx: &Context,
    scene: &Scene,
    keys: &[VariantKey],
    uc: &UploadContext<'_>,
    textures: &HashMap<TextureKey, Image>,
    neutral: Option<&Image>,
) -> Result<Vec<GpuMaterial>> {
    let ubo = BufferDesc::cpu_to_gpu(uniforms::MATERIAL_UNIFORMS_SIZE as u64, vk::BufferUsageFlags::UNIFORM_BUFFER);
    // Each material's smooth-texel bits: its uniforms carry them for the uber-shader, and
    // its samplers follow them.
    let smooth: Vec<u16> = scene.materials.iter().zip(keys).map(|(m, k)| smooth_texels(m, scene, k.shading)).collect();
    let mut ubos = Vec::with_capacity(scene.materials.len());
    for (m, &smooth) in scene.materials.iter().zip(&smooth) {
        let mut buf = ctx.create_buffer(&format!("material `{}`", m.name), &ubo)?;
        buf.write(0, &uniforms::material_uniforms(m, smooth))?;
        ubos.push(buf);
    }
    let cube = &uc.samplers[&CUBE_SAMPLER];
    let mut descs = Vec::with_capacity(keys.len());
    for (((m, key), buf), &smooth) in scene.materials.iter().zip(keys).zip(&ubos).zip(&smooth) {
        let layout = uc
            .material_layouts
            .get(&key.maps)
            .unwrap_or_else(|| panic!("renderer did not create the set-1 layout of {}", key.name()));
        let mut writes = vec![(set1::MATERIAL_UNIFORMS, Resource::Uniform(buf))];
        for kind in MapKind::ALL.into_iter().filter(|k| key.has(*k)) {
            let (image, sampler) = match texture_key(m, key, kind) {
                Some((tk, map, _)) => {
                    let desc = sampler_desc(map, smooth >> kind as u16 & 1 != 0, scene.anisotropy, scene.lod_bias);
                    (&textures[&tk], &uc.samplers[&desc])
                }
                None => (neutral.unwrap_or_else(|| panic!("variant {} binds an absent map", key.name())), cube),
            };
            writes.push((set1::map(kind), Resource::Texture(image, sampler)));
        }
        descs.push(SetDesc { name: format!("set 1 (material `{}`)", m.name), layout, writes });
    }
    let sets = ctx.create_sets(&format!("`{}` material sets", scene.name), &descs)?;
    Ok(keys.iter().zip(sets).map(|(key, set)| GpuMaterial { key: *key, set }).collect())
}

/// Uploads `meshes` into one pool: each stream the meshes back to back (tangents and uv set
/// 1 only when `has` asks for them), and their indices, each mesh one part. Returns the pool
/// and each mesh's part, in order.
fn upload_pool(up: &mut Uploader<'_>, meshes: &[&Arc<Mesh>], has: (bool, bool)) -> Result<(MeshPool, Vec<usize>)> {
    let name = |what: &str| match meshes {
        [one] => format!("mesh `{}` {what}", one.name),
        [first, ..] => format!("pool of {} meshes (`{}`, …) {what}", meshes.len(), first.name),
        [] => unreachable!("a pool holds at least one mesh"),
    };
    // On a CPU device, big meshes' vertices renumbered for llvmpipe's vertex cache (written
    // in the new order straight into the buffers: no reordered copy of the mesh).
    let cpu = up.context().info().is_cpu();
    let numbers: Vec<Option<Vec<u32>>> =
        meshes.iter().map(|m| cpu.then(|| vertex_order::better(m)).flatten()).collect();
    let vertex = vk::BufferUsageFlags::VERTEX_BUFFER;
    let mut streams: [Option<Buffer>; 5] = Default::default();
    // Each stream holds every mesh's vertices back to back, `elem` bytes a vertex, each mesh
    // written by `write` (its index, its part of the buffer, its new numbers).
    type Write<'w> = &'w dyn Fn(usize, &mut [u8], Option<&[u32]>);
    let mut stream_of = |location: u32, what: &str, elem: usize, write: Write<'_>| -> Result<()> {
        let size = meshes.iter().map(|m| (m.positions.len() * elem) as u64).sum();
        let buffer = up.buffer_filled(&name(what), vertex, size, |dst| {
            let mut offset = 0;
            for (i, number) in numbers.iter().enumerate() {
                let len = meshes[i].positions.len() * elem;
                write(i, &mut dst[offset..offset + len], number.as_deref());
                offset += len;
            }
        })?;
        streams[location as usize] = Some(buffer);
        Ok(())
    };
    let copied = |elem: usize, of: fn(&Mesh) -> &[u8]| {
        move |i: usize, dst: &mut [u8], n: Option<&[u32]>| vertex_order::scatter(dst, of(meshes[i]), elem, n)
    };
    let (f3, f2, unit16) = (size_of::<glam::Vec3>(), size_of::<glam::Vec2>(), size_of::<[i16; 4]>());
    stream_of(stream::POSITION, "positions", f3, &copied(f3, |m| bytes(&m.positions)))?;
    // Normals and tangents as 16-bit unit vectors (`UNIT_FORMAT`), converted as they are
    // written; the mesh keeps its floats.
    let unit = |x: [i16; 4], dst: &mut [u8]| dst.copy_from_slice(bytemuck::bytes_of(&x));
    stream_of(stream::NORMAL, "normals", unit16, &|i, dst, n| {
        let normals = meshes[i].shading_normals();
        vertex_order::scatter_with(dst, &normals, unit16, n, |v, d| unit(unit_snorm16(*v, 0.0), d));
    })?;
    stream_of(stream::UV, "uvs", f2, &copied(f2, |m| bytes(&m.uvs)))?;
    if has.0 {
        // The uber-shader reads tangents from every mesh; a mesh without them gets +u, w = +1.
        stream_of(stream::TANGENT, "tangents", unit16, &|i, dst, n| match meshes[i].tangents.as_slice() {
            [] => dst.chunks_exact_mut(unit16).for_each(|d| unit(unit_snorm16(glam::Vec3::X, 1.0), d)),
            t => vertex_order::scatter_with(dst, t, unit16, n, |t, d| unit(unit_snorm16(t.truncate(), t.w), d)),
        })?;
    }
    if has.1 {
        stream_of(stream::UV1, "uvs1", f2, &copied(f2, |m| bytes(if m.uvs1.is_empty() { &m.uvs } else { &m.uvs1 })))?;
    }
    let mut base = 0u32;
    let parts: Vec<IndexSource<'_>> = meshes
        .iter()
        .zip(&numbers)
        .map(|(m, number)| {
            let part = (m.indices.as_slice(), base, number.as_deref());
            base += m.positions.len() as u32;
            part
        })
        .collect();
    let indices = up.index_buffer(&name("indices"), &parts)?;
    let renumbered = numbers.iter().filter(|n| n.is_some()).count() as u32;
    Ok((MeshPool { streams, indices, renumbered }, (0..meshes.len()).collect()))
}

/// The levels below level 0 of `tex` when it is `mipmapped` (built on the CPU, or read from
/// the disk cache) and its format can be filtered linearly (trilinear filtering needs that),
/// as the texture holds them on the host ([`texture_upload`] converts them to its storage).
fn levels(ctx: &Context, tex: &Texture, mipmapped: bool, storage: Storage) -> Vec<Vec<u8>> {
    let format = texture_format(tex, storage).0;
    if !(mipmapped && ctx.format_supports(format, vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR)) {
        return Vec::new();
    }
    mipmap::chain(tex)
}

/// How sRGB colour maps are stored on this device: `wanted` resolved
/// ([`SrgbStorage::resolve`]), 16-bit linear only where the format can be sampled and
/// filtered (automatically it falls back to 8-bit sRGB; asked for, its absence is an error).
fn srgb_storage(ctx: &Context, wanted: SrgbStorage) -> Result<SrgbStorage> {
    match wanted.resolve(ctx.info().is_cpu()) {
        SrgbStorage::Linear16 if !ctx.info().unorm16_textures => match wanted {
            SrgbStorage::Auto => Ok(SrgbStorage::Srgb8),
            _ => Err(Error::invalid(
                "sRGB storage",
                format!("linear16: {} cannot sample and filter R16G16B16A16_UNORM", ctx.info().name),
            )),
        },
        s => Ok(s),
    }
}

/// How textures are stored on this device.
#[derive(Clone, Copy)]
struct Storage {
    /// sRGB colour maps ([`srgb_storage`]).
    srgb: SrgbStorage,
    /// The device samples and filters `R16G16B16A16_UNORM`, which holds a
    /// [`Texture::unorm16`] texture exactly (else it takes RGBA32F).
    unorm16: bool,
}

/// The Vulkan format of a texture and its bytes a texel.
fn texture_format(tex: &Texture, storage: Storage) -> (vk::Format, u32) {
    match tex.color_space {
        ColorSpace::Srgb if storage.srgb == SrgbStorage::Linear16 => (vk::Format::R16G16B16A16_UNORM, 8),
        ColorSpace::Srgb => (vk::Format::R8G8B8A8_SRGB, 4),
        ColorSpace::Linear => (vk::Format::R8G8B8A8_UNORM, 4),
        ColorSpace::Float if tex.unorm16 && storage.unorm16 => (vk::Format::R16G16B16A16_UNORM, 8),
        ColorSpace::Float => (vk::Format::R32G32B32A32_SFLOAT, 16),
    }
}

/// `tex` uploaded with the levels `chain` below level 0 ([`levels`]).
fn upload_texture(up: &mut Uploader<'_>, tex: &Texture, chain: &[Vec<u8>], storage: Storage) -> Result<Image> {
    let mut images = up.images(&[texture_upload(tex, chain, storage)])?;
    images.pop().ok_or_else(|| Error::invalid("texture data", format!("`{}` was not uploaded", tex.name)))
}

/// The upload of `tex` with the levels `chain` below level 0, as the host holds them: an
/// sRGB texture stored 16-bit linear is converted on its way into the staging buffer.
fn texture_upload<'a>(tex: &'a Texture, chain: &'a [Vec<u8>], storage: Storage) -> ImageUpload<'a> {
    let (format, texel_bytes) = texture_format(tex, storage);
    let usage = vk::ImageUsageFlags::SAMPLED;
    let desc = if tex.is_cube() {
        ImageDesc::new_cube(format, tex.width, usage)
    } else {
        ImageDesc::new_2d(format, [tex.width, tex.height], usage)
    }
    .mip_levels(1 + chain.len() as u32);
    let base: &[u8] = match tex.color_space {
        ColorSpace::Float => bytes(&tex.rgba32f),
        _ => &tex.rgba8,
    };
    let texels = |level: &'a [u8]| match (tex.color_space, storage.srgb) {
        (ColorSpace::Srgb, SrgbStorage::Linear16) => Texels::converted(level, (2, 1), storage::srgb8_to_linear16),
        (ColorSpace::Float, _) if format == vk::Format::R16G16B16A16_UNORM => {
            Texels::converted(level, (1, 2), storage::f32_to_unorm16)
        }
        _ => Texels::bytes(level),
    };
    let levels = std::iter::once(base).chain(chain.iter().map(Vec::as_slice)).map(texels).collect();
    ImageUpload { name: format!("texture `{}`", tex.name), desc, levels, texel_bytes }
}

#[cfg(test)]
mod tests {
    use super::unit_snorm16;
    use glam::Vec3;

    /// What the vertex fetch reads from an `R16G16B16A16_SNORM` component.
    fn read(k: i16) -> f32 {
        (f32::from(k) / 32767.0).max(-1.0)
    }

    #[test]
    fn unit_vectors_keep_their_direction_to_a_16_bit_step_and_signs_exactly() {
        // Directions over the whole sphere (a Fibonacci spiral), the axes and their negations.
        let mut dirs: Vec<Vec3> = (0..4096)
            .map(|i| {
                let z = 1.0 - (2 * i + 1) as f32 / 4096.0;
                let phi = i as f32 * 2.399_963;
                let r = (1.0 - z * z).sqrt();
                Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
            })
            .collect();
        dirs.extend([Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z]);
        let mut worst_deg = 0.0f32;
        for d in dirs {
            for w in [1.0, -1.0] {
                let q = unit_snorm16(d, w);
                let back = Vec3::new(read(q[0]), read(q[1]), read(q[2]));
                // Each component within half a step (1/65534) of the unit vector's.
                assert!((back - d).abs().max_element() <= 0.5 / 32767.0 + 2e-7, "{d} read back as {back}");
                assert_eq!(read(q[3]), w, "the handedness is exact");
                // (atan2 of |a×b| and a·b: acos of a dot product near 1 has no digits left.)
                let angle = back.cross(d).length().atan2(back.dot(d));
                worst_deg = worst_deg.max(angle.to_degrees());
            }
        }
        // Half a step on each of three components: at most √3/65534 rad, about 0.0015°.
        assert!(worst_deg < 0.0016, "worst direction error {worst_deg}°");
        // The axes are exact.
        assert_eq!(unit_snorm16(-Vec3::Z, 0.0), [0, 0, -32767, 0]);
    }

    #[test]
    fn lengths_are_dropped_and_zero_stays_zero() {
        let d = Vec3::new(0.3, -0.5, 0.8);
        assert_eq!(unit_snorm16(d * 7.5, 1.0), unit_snorm16(d.normalize(), 1.0));
        assert_eq!(unit_snorm16(d * 1e-3, 1.0), unit_snorm16(d.normalize(), 1.0));
        assert_eq!(unit_snorm16(Vec3::ZERO, 0.0), [0; 4]);
    }
}
