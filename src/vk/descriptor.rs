//! Samplers, descriptor set layouts and descriptor sets.
//!
//! Sets are immutable: each is written once, completely, when it is created, and keeps alive
//! every buffer, image and sampler it points at. That rules out the two ways descriptor sets
//! go wrong from safe code — updating a set a pending command buffer uses, and binding a set
//! whose resources were destroyed — and it is what lavapipe needs too (it does not tolerate
//! unwritten bindings). A frame that needs different contents uses a different set (one per
//! frame in flight).
//!
//! The set convention itself (set 0 per frame, set 1 per material) belongs to `render/`;
//! this module builds what it is told and checks that each set is complete and each resource
//! was created for its binding's use.

use std::sync::Arc;

use ash::vk;

use super::Context;
use super::context::{Garbage, Shared};
use super::memory::{Buffer, BufferInner, Image, ImageInner};
use crate::error::{Error, Result, vk_err};

/// How a texture is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct SamplerDesc {
    /// Wrap mode for u and v.
    pub address: vk::SamplerAddressMode,
    /// Linear (true) or nearest magnification/minification.
    pub linear: bool,
    /// Mipmapped or level 0 only.
    pub mipmaps: bool,
    /// With mipmaps: blend the two nearest levels (trilinear), else read the nearest one.
    pub mip_linear: bool,
    /// Anisotropy in 1..=16 (1 = off); clamped to the device limit.
    pub anisotropy: u32,
    /// Level-of-detail bias (`mipLodBias`) in 1/256 levels, so that the description stays a
    /// hash key; clamped to the device limit.
    pub lod_bias_256: i16,
    /// A depth-compare sampler (shadow maps): returns `reference <= depth` (filtered), and
    /// 1 outside the map (an opaque white border: nothing there casts a shadow).
    pub compare: bool,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        Self {
            address: vk::SamplerAddressMode::REPEAT,
            linear: true,
            mipmaps: true,
            mip_linear: true,
            anisotropy: 1,
            lod_bias_256: 0,
            compare: false,
        }
    }
}

struct SamplerInner {
    shared: Arc<Shared>,
    raw: vk::Sampler,
}

impl Drop for SamplerInner {
    fn drop(&mut self) {
        self.shared.retire(Garbage::Sampler(self.raw));
    }
}

/// A sampler. Clones share it.
#[derive(Clone)]
pub(crate) struct Sampler {
    inner: Arc<SamplerInner>,
}

/// What a binding holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum BindingKind {
    /// A uniform buffer (std140 block).
    Uniform,
    /// A combined image sampler.
    Texture,
    /// A storage buffer (std430 block), read or written by compute shaders.
    Storage,
}

/// One binding of a set layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Binding {
    /// Binding number.
    pub binding: u32,
    /// What it holds.
    pub kind: BindingKind,
    /// Which stages read it.
    pub stages: vk::ShaderStageFlags,
}

struct SetLayoutInner {
    shared: Arc<Shared>,
    raw: vk::DescriptorSetLayout,
    bindings: Vec<Binding>,
}

impl Drop for SetLayoutInner {
    fn drop(&mut self) {
        self.shared.retire(Garbage::SetLayout(self.raw));
    }
}

/// A descriptor set layout and the bindings it was made of. Clones share it.
#[derive(Clone)]
pub(crate) struct SetLayout {
    inner: Arc<SetLayoutInner>,
}

impl SetLayout {
    pub(super) fn raw(&self) -> vk::DescriptorSetLayout {
        self.inner.raw
    }

    /// Its bindings.
    pub(super) fn bindings(&self) -> &[Binding] {
        &self.inner.bindings
    }
}

/// What one binding of a new set points at.
#[derive(Clone, Copy)]
pub(crate) enum Resource<'a> {
    /// The whole of a uniform buffer.
    Uniform(&'a Buffer),
    /// An image (all its levels, in `SHADER_READ_ONLY_OPTIMAL` when sampled) and a sampler.
    Texture(&'a Image, &'a Sampler),
    /// The whole of a storage buffer.
    Storage(&'a Buffer),
}

/// Something a set keeps alive.
enum Held {
    Buffer(#[allow(dead_code)] Arc<BufferInner>),
    Image(#[allow(dead_code)] Arc<ImageInner>),
    Sampler(#[allow(dead_code)] Arc<SamplerInner>),
}

struct PoolInner {
    shared: Arc<Shared>,
    raw: vk::DescriptorPool,
}

impl Drop for PoolInner {
    fn drop(&mut self) {
        self.shared.retire(Garbage::DescriptorPool(self.raw));
    }
}

/// A complete, immutable descriptor set. Its pool is freed when the last set of the batch it
/// was created in is dropped.
pub(crate) struct DescriptorSet {
    raw: vk::DescriptorSet,
    layout: vk::DescriptorSetLayout,
    _held: Vec<Held>,
    _pool: Arc<PoolInner>,
}

impl DescriptorSet {
    pub(super) fn raw(&self) -> vk::DescriptorSet {
        self.raw
    }

    /// The layout it was allocated with (for the encoder's compatibility check).
    pub(super) fn layout(&self) -> vk::DescriptorSetLayout {
        self.layout
    }
}

/// One set to create: a debug name, its layout and every binding's resource.
pub(crate) struct SetDesc<'a> {
    /// Debug name.
    pub name: String,
    /// The layout.
    pub layout: &'a SetLayout,
    /// `(binding, resource)` for every binding of the layout, each exactly once.
    pub writes: Vec<(u32, Resource<'a>)>,
}

fn descriptor_type(kind: BindingKind) -> vk::DescriptorType {
    match kind {
        BindingKind::Uniform => vk::DescriptorType::UNIFORM_BUFFER,
        BindingKind::Texture => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        BindingKind::Storage => vk::DescriptorType::STORAGE_BUFFER,
    }
}

/// Checks that `desc` writes every binding of its layout exactly once with a resource made
/// for that use.
fn check_set(desc: &SetDesc<'_>) -> Result<()> {
    let fail = |m: String| Err(Error::invalid("descriptor set", format!("`{}`: {m}", desc.name)));
    let bindings = &desc.layout.inner.bindings;
    if desc.writes.len() != bindings.len() {
        return fail(format!("{} writes for a layout of {} bindings", desc.writes.len(), bindings.len()));
    }
    for b in bindings {
        let mut writes = desc.writes.iter().filter(|(n, _)| *n == b.binding);
        let (Some((_, r)), None) = (writes.next(), writes.next()) else {
            return fail(format!("binding {} must be written exactly once", b.binding));
        };
        let ok = match (b.kind, r) {
            (BindingKind::Uniform, Resource::Uniform(buf)) => {
                buf.usage().contains(vk::BufferUsageFlags::UNIFORM_BUFFER)
            }
            (BindingKind::Texture, Resource::Texture(img, _)) => {
                img.desc().usage.contains(vk::ImageUsageFlags::SAMPLED)
            }
            (BindingKind::Storage, Resource::Storage(buf)) => {
                buf.usage().contains(vk::BufferUsageFlags::STORAGE_BUFFER)
            }
            _ => false,
        };
        if !ok {
            return fail(format!("binding {} ({:?}) given a resource not made for it", b.binding, b.kind));
        }
    }
    Ok(())
}

impl Context {
    /// Creates a sampler; anisotropy is clamped to what the device supports.
    pub fn create_sampler(&self, name: &str, desc: &SamplerDesc) -> Result<Sampler> {
        let filter = if desc.linear { vk::Filter::LINEAR } else { vk::Filter::NEAREST };
        let aniso = (desc.anisotropy.max(1) as f32).min(self.info().max_sampler_anisotropy);
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(if desc.mip_linear { vk::SamplerMipmapMode::LINEAR } else { vk::SamplerMipmapMode::NEAREST })
            .address_mode_u(desc.address)
            .address_mode_v(desc.address)
            .address_mode_w(desc.address)
            .anisotropy_enable(aniso > 1.0)
            .max_anisotropy(aniso)
            .mip_lod_bias(
                (f32::from(desc.lod_bias_256) / 256.0)
                    .clamp(-self.info().max_sampler_lod_bias, self.info().max_sampler_lod_bias),
            )
            .min_lod(0.0)
            .max_lod(if desc.mipmaps { vk::LOD_CLAMP_NONE } else { 0.0 })
            .compare_enable(desc.compare)
            .compare_op(vk::CompareOp::LESS_OR_EQUAL)
            .border_color(if desc.compare {
                vk::BorderColor::FLOAT_OPAQUE_WHITE
            } else {
                vk::BorderColor::FLOAT_OPAQUE_BLACK
            });
        // SAFETY: valid create info; anisotropy only enabled when the feature was enabled
        // (the limit is 1 otherwise).
        let raw = unsafe { self.device().create_sampler(&info, None) }.map_err(vk_err("vkCreateSampler"))?;
        self.set_name(raw, name);
        Ok(Sampler { inner: Arc::new(SamplerInner { shared: self.shared.clone(), raw }) })
    }

    /// Creates a descriptor set layout.
    pub fn create_set_layout(&self, name: &str, bindings: &[Binding]) -> Result<SetLayout> {
        let b: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(descriptor_type(b.kind))
                    .descriptor_count(1)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&b);
        // SAFETY: valid create info.
        let raw = unsafe { self.device().create_descriptor_set_layout(&info, None) }
            .map_err(vk_err("vkCreateDescriptorSetLayout"))?;
        self.set_name(raw, name);
        let inner = SetLayoutInner { shared: self.shared.clone(), raw, bindings: bindings.to_vec() };
        Ok(SetLayout { inner: Arc::new(inner) })
    }

    /// Creates `sets` from one pool sized exactly for them, each written completely.
    pub fn create_sets(&self, pool_name: &str, sets: &[SetDesc<'_>]) -> Result<Vec<DescriptorSet>> {
        for s in sets {
            check_set(s)?;
        }
        let mut counts = [0u32; 3];
        for b in sets.iter().flat_map(|s| &s.layout.inner.bindings) {
            counts[b.kind as usize] += 1;
        }
        let kinds = [BindingKind::Uniform, BindingKind::Texture, BindingKind::Storage];
        let sizes: Vec<_> = kinds
            .iter()
            .zip(counts)
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| vk::DescriptorPoolSize { ty: descriptor_type(*k), descriptor_count: n })
            .collect();
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(sets.len().max(1) as u32).pool_sizes(&sizes);
        // SAFETY: valid create info.
        let raw =
            unsafe { self.device().create_descriptor_pool(&info, None) }.map_err(vk_err("vkCreateDescriptorPool"))?;
        self.set_name(raw, pool_name);
        let pool = Arc::new(PoolInner { shared: self.shared.clone(), raw });
        if sets.is_empty() {
            return Ok(Vec::new());
        }
        let layouts: Vec<_> = sets.iter().map(|s| s.layout.raw()).collect();
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(raw).set_layouts(&layouts);
        // SAFETY: the pool was sized for exactly these layouts; it is freed (with the sets)
        // when `pool` drops on error.
        let raws =
            unsafe { self.device().allocate_descriptor_sets(&alloc) }.map_err(vk_err("vkAllocateDescriptorSets"))?;
        let mut out = Vec::with_capacity(sets.len());
        for (s, set) in sets.iter().zip(raws) {
            self.set_name(set, &s.name);
            out.push(self.write_set(set, s, pool.clone()));
        }
        Ok(out)
    }

    /// Writes every binding of a freshly allocated set.
    fn write_set(&self, set: vk::DescriptorSet, desc: &SetDesc<'_>, pool: Arc<PoolInner>) -> DescriptorSet {
        // One info per write, built first: the writes point into this vector.
        enum Info {
            Buffer([vk::DescriptorBufferInfo; 1], vk::DescriptorType),
            Image([vk::DescriptorImageInfo; 1]),
        }
        let mut held = Vec::with_capacity(desc.writes.len() + 1);
        let infos: Vec<Info> = desc
            .writes
            .iter()
            .map(|(_, r)| match r {
                Resource::Uniform(b) | Resource::Storage(b) => {
                    held.push(Held::Buffer(b.keep_alive()));
                    let kind = if matches!(r, Resource::Storage(_)) {
                        vk::DescriptorType::STORAGE_BUFFER
                    } else {
                        vk::DescriptorType::UNIFORM_BUFFER
                    };
                    Info::Buffer([vk::DescriptorBufferInfo::default().buffer(b.raw()).range(vk::WHOLE_SIZE)], kind)
                }
                Resource::Texture(img, sampler) => {
                    held.push(Held::Image(img.keep_alive()));
                    held.push(Held::Sampler(sampler.inner.clone()));
                    Info::Image([vk::DescriptorImageInfo::default()
                        .image_view(img.view())
                        .sampler(sampler.inner.raw)
                        .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)])
                }
            })
            .collect();
        let writes: Vec<_> = desc
            .writes
            .iter()
            .zip(&infos)
            .map(|((binding, _), info)| {
                let w = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(*binding);
                match info {
                    Info::Buffer(b, kind) => w.descriptor_type(*kind).buffer_info(b),
                    Info::Image(i) => w.descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER).image_info(i),
                }
            })
            .collect();
        // SAFETY: the set was just allocated and no command buffer uses it; every resource is
        // alive and checked against its binding by `check_set`.
        unsafe { self.device().update_descriptor_sets(&writes, &[]) };
        DescriptorSet { raw: set, layout: desc.layout.raw(), _held: held, _pool: pool }
    }
}
