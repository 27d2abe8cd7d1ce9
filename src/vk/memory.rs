//! Buffers and images with their memory, through gpu-allocator.
//!
//! Both own their lifetime: dropping one retires its handles and memory to the context,
//! which destroys them once the GPU has finished every submission made before the drop (see
//! [`super::context`]). Descriptor sets keep what they point at alive through the same shared
//! inner object, so a set can never refer to a destroyed buffer or image. gpu-allocator's
//! report is empty again after teardown — the tests assert it after every render.

use std::ptr::NonNull;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::Context;
use super::context::{Garbage, Shared};
use crate::error::{Error, Result, vk_err};

/// What to create a [`Buffer`] with.
#[derive(Clone, Debug)]
pub(crate) struct BufferDesc {
    /// Size in bytes (non-zero).
    pub size: u64,
    /// Vulkan usage flags.
    pub usage: vk::BufferUsageFlags,
    /// Where the memory lives.
    pub location: MemoryLocation,
}

impl BufferDesc {
    /// Device-local memory, filled by copies.
    pub fn gpu_only(size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self { size, usage, location: MemoryLocation::GpuOnly }
    }
    /// Host-visible memory written by the CPU and read by the GPU (uniforms, staging).
    pub fn cpu_to_gpu(size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self { size, usage, location: MemoryLocation::CpuToGpu }
    }
    /// Host-visible, cached memory the GPU writes and the CPU reads (readback).
    pub fn gpu_to_cpu(size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self { size, usage, location: MemoryLocation::GpuToCpu }
    }
}

/// The shared part of a buffer: its handle and memory, kept alive by the buffer and by every
/// descriptor set pointing at it.
pub(super) struct BufferInner {
    shared: Arc<Shared>,
    pub(super) raw: vk::Buffer,
    pub(super) size: u64,
    allocation: Option<Allocation>,
}

impl Drop for BufferInner {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            self.shared.retire(Garbage::Buffer(self.raw, a));
        }
    }
}

/// A buffer and its memory. Host-visible buffers are mapped for their whole life.
pub(crate) struct Buffer {
    inner: Arc<BufferInner>,
    /// The mapping of a host-visible buffer (gpu-allocator maps persistently).
    mapped: Option<NonNull<u8>>,
    usage: vk::BufferUsageFlags,
}

// SAFETY: the only non-Send/Sync field is the mapping pointer, which points into memory this
// buffer owns for as long as it lives; writing through it needs `&mut self`.
unsafe impl Send for Buffer {}
// SAFETY: as above; `&self` methods only copy out of the mapping.
unsafe impl Sync for Buffer {}

impl Buffer {
    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.inner.size
    }

    /// The usage it was created with.
    pub fn usage(&self) -> vk::BufferUsageFlags {
        self.usage
    }

    /// Writes `bytes` at `offset` into a host-visible buffer. A buffer the GPU may be reading
    /// gets undefined contents there (not unsafety): write per-frame data into per-frame
    /// buffers.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<()> {
        let ptr = self.mapped.ok_or_else(|| Error::invalid("buffer write", "buffer is not host-visible"))?;
        self.check_range(offset, bytes.len(), "write")?;
        // SAFETY: the range is inside the mapping, which lives as long as `self`; `&mut self`
        // excludes any other host access through this buffer.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr.as_ptr().add(offset), bytes.len()) };
        Ok(())
    }

    /// The whole mapping of a host-visible buffer, to be filled in place (in an order other
    /// than a source's, say). Same rules as [`Buffer::write`].
    pub fn mapped_mut(&mut self) -> Result<&mut [u8]> {
        let ptr = self.mapped.ok_or_else(|| Error::invalid("buffer write", "buffer is not host-visible"))?;
        // SAFETY: the mapping spans the buffer's `size` bytes and lives as long as `self`;
        // `&mut self` excludes any other host access through this buffer.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr.as_ptr(), self.inner.size as usize) })
    }

    /// Copies `out.len()` bytes at `offset` out of a host-visible buffer (after the
    /// submission that wrote them has finished).
    pub fn read(&self, offset: usize, out: &mut [u8]) -> Result<()> {
        let ptr = self.mapped.ok_or_else(|| Error::invalid("buffer read", "buffer is not host-visible"))?;
        self.check_range(offset, out.len(), "read")?;
        // SAFETY: the range is inside the mapping, which lives as long as `self`.
        unsafe { std::ptr::copy_nonoverlapping(ptr.as_ptr().add(offset), out.as_mut_ptr(), out.len()) };
        Ok(())
    }

    fn check_range(&self, offset: usize, len: usize, what: &str) -> Result<()> {
        let size = self.inner.size;
        if offset.checked_add(len).is_none_or(|end| end as u64 > size) {
            return Err(Error::invalid(
                "buffer access",
                format!("{what} of {len} bytes at {offset} overflows a {size}-byte buffer"),
            ));
        }
        Ok(())
    }

    pub(super) fn raw(&self) -> vk::Buffer {
        self.inner.raw
    }

    pub(super) fn keep_alive(&self) -> Arc<BufferInner> {
        self.inner.clone()
    }
}

/// What to create an [`Image`] with: 2D, with array layers (6 and `cube` for a cube map).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ImageDesc {
    /// Texel format.
    pub format: vk::Format,
    /// Width and height.
    pub extent: [u32; 2],
    /// Mip levels (≥ 1).
    pub mip_levels: u32,
    /// Usage flags.
    pub usage: vk::ImageUsageFlags,
    /// Array layers.
    pub layers: u32,
    /// Viewed as a cube map (six layers).
    pub cube: bool,
    /// Viewed as a 2D array even with one layer.
    pub array: bool,
    /// Samples per texel (1, or a multisampled attachment's count).
    pub samples: u32,
}

impl ImageDesc {
    /// A single-level 2D image.
    pub fn new_2d(format: vk::Format, extent: [u32; 2], usage: vk::ImageUsageFlags) -> Self {
        Self { format, extent, mip_levels: 1, usage, layers: 1, cube: false, array: false, samples: 1 }
    }
    /// A single-level 2D array of `layers` layers (viewed as an array even with one layer, so
    /// a shader declares one sampler type whatever the count).
    pub fn new_2d_array(format: vk::Format, extent: [u32; 2], layers: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { format, extent, mip_levels: 1, usage, layers: layers.max(1), cube: false, array: true, samples: 1 }
    }
    /// A single-level cube map (six square layers, viewed as a cube).
    pub fn new_cube(format: vk::Format, size: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { format, extent: [size, size], mip_levels: 1, usage, layers: 6, cube: true, array: false, samples: 1 }
    }
    /// Sets the sample count (a multisampled attachment: one level, one layer).
    pub fn samples(mut self, n: u32) -> Self {
        self.samples = n.max(1);
        self
    }
    /// Sets the mip count.
    pub fn mip_levels(mut self, n: u32) -> Self {
        self.mip_levels = n.max(1);
        self
    }
    /// The aspect of its format.
    pub fn aspect(&self) -> vk::ImageAspectFlags {
        aspect_of(self.format)
    }
    /// The subresource range covering the whole image.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect())
            .level_count(self.mip_levels)
            .layer_count(self.layers)
    }
}

/// The shared part of an image: handle, views and memory.
pub(super) struct ImageInner {
    shared: Arc<Shared>,
    pub(super) raw: vk::Image,
    pub(super) view: vk::ImageView,
    /// One 2D view per layer, for attachments of layered images (a pass renders one layer:
    /// a cascade, a cube face); empty otherwise.
    pub(super) layer_views: Vec<vk::ImageView>,
    pub(super) desc: ImageDesc,
    allocation: Option<Allocation>,
}

impl Drop for ImageInner {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            let mut views = vec![self.view];
            views.append(&mut self.layer_views);
            self.shared.retire(Garbage::Image(self.raw, views, a));
        }
    }
}

/// An image, its memory and a view of all its levels and layers. Clones share the image.
#[derive(Clone)]
pub(crate) struct Image {
    inner: Arc<ImageInner>,
}

impl Image {
    /// What it was created with.
    pub fn desc(&self) -> &ImageDesc {
        &self.inner.desc
    }

    /// Width and height.
    pub fn extent(&self) -> [u32; 2] {
        self.inner.desc.extent
    }

    pub(super) fn raw(&self) -> vk::Image {
        self.inner.raw
    }

    pub(super) fn view(&self) -> vk::ImageView {
        self.inner.view
    }

    /// The view an attachment of layer `layer` renders through.
    ///
    /// # Panics
    /// If the layer does not exist.
    pub(super) fn attachment_view(&self, layer: u32) -> vk::ImageView {
        let layers = self.inner.desc.layers;
        assert!(layer < layers, "layer {layer} of an image of {layers}");
        if layers == 1 { self.inner.view } else { self.inner.layer_views[layer as usize] }
    }

    pub(super) fn keep_alive(&self) -> Arc<ImageInner> {
        self.inner.clone()
    }
}

/// Depth formats get the depth aspect; everything else colour.
pub(crate) fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D32_SFLOAT | vk::Format::D16_UNORM => vk::ImageAspectFlags::DEPTH,
        _ => vk::ImageAspectFlags::COLOR,
    }
}

impl Context {
    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation> {
        self.shared
            .allocator()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| Error::Alloc { name: name.into(), source })
    }

    /// Creates a named buffer with memory bound (mapped when host-visible).
    pub fn create_buffer(&self, name: &str, desc: &BufferDesc) -> Result<Buffer> {
        if desc.size == 0 {
            return Err(Error::invalid("buffer size", format!("`{name}` has size 0")));
        }
        let info = vk::BufferCreateInfo::default().size(desc.size).usage(desc.usage);
        let d = self.device();
        // SAFETY: valid create info on a live device.
        let raw = unsafe { d.create_buffer(&info, None) }.map_err(vk_err("vkCreateBuffer"))?;
        // SAFETY: `raw` was just created from this device.
        let req = unsafe { d.get_buffer_memory_requirements(raw) };
        let allocation = match self.allocate(name, req, desc.location, true) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound buffer.
                unsafe { d.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: the allocation satisfies `req` and is not bound to anything else.
        let bound = unsafe { d.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let mapped = allocation.mapped_ptr().map(|p| p.cast::<u8>());
        let inner = BufferInner { shared: self.shared.clone(), raw, size: desc.size, allocation: Some(allocation) };
        // From here on, dropping `inner` retires the buffer and its memory.
        bound.map_err(vk_err("vkBindBufferMemory"))?;
        self.set_name(raw, name);
        Ok(Buffer { inner: Arc::new(inner), mapped, usage: desc.usage })
    }

    /// An error unless the device makes images like `desc` (`vkGetPhysicalDeviceImageFormatProperties`:
    /// its format with these usages, sample count, levels and layers) as large as `desc`'s,
    /// in bytes too (`maxResourceSize`; lavapipe: 4 GiB less one byte): a 16384² target at 4
    /// samples of RGBA32F is 16 GiB, which creating would report as a limits violation and
    /// allocating as an out-of-memory error naming neither the image nor the limit.
    fn check_image_limits(&self, name: &str, desc: &ImageDesc) -> Result<()> {
        let s = &self.shared;
        let flags = if desc.cube { vk::ImageCreateFlags::CUBE_COMPATIBLE } else { vk::ImageCreateFlags::empty() };
        // SAFETY: a query on a physical device of this instance.
        let props = unsafe {
            s.instance.raw.get_physical_device_image_format_properties(
                s.physical,
                desc.format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                desc.usage,
                flags,
            )
        };
        let what = format!("{name} ({:?}, {}x{}", desc.format, desc.extent[0], desc.extent[1]);
        let samples = desc.samples.max(1);
        let props = props.map_err(|e| {
            Error::invalid("image", format!("{what}): {} does not make such images ({e})", self.info().name))
        })?;
        let [w, h] = desc.extent;
        let m = props.max_extent;
        if w > m.width || h > m.height || desc.mip_levels > props.max_mip_levels || desc.layers > props.max_array_layers
        {
            let msg = format!(
                "{what}, {} levels, {} layers): {} makes at most {}x{}, {} levels, {} layers of it",
                desc.mip_levels,
                desc.layers,
                self.info().name,
                m.width,
                m.height,
                props.max_mip_levels,
                props.max_array_layers
            );
            return Err(Error::invalid("image size", msg));
        }
        if !props.sample_counts.contains(vk::SampleCountFlags::from_raw(samples)) {
            let msg = format!("{what}): {} does not make it with {samples} samples", self.info().name);
            return Err(Error::invalid("image", msg));
        }
        let texels: u64 =
            (0..desc.mip_levels).map(|l| u64::from((w >> l).max(1)) * u64::from((h >> l).max(1))).sum::<u64>()
                * u64::from(desc.layers)
                * u64::from(samples);
        let bytes = texels.saturating_mul(super::conv::texel_bytes(desc.format));
        if bytes > props.max_resource_size {
            let gib = |b: u64| b as f64 / f64::from(1u32 << 30);
            let msg = format!(
                "{what}{}) takes {bytes} bytes ({:.2} GiB); {} holds at most {} bytes ({:.2} GiB) in one image",
                if samples > 1 { format!(", {samples} samples") } else { String::new() },
                gib(bytes),
                self.info().name,
                props.max_resource_size,
                gib(props.max_resource_size)
            );
            return Err(Error::invalid("image size", msg));
        }
        Ok(())
    }

    /// Creates a named, device-local 2D (or cube) image with a view of all levels and layers.
    pub fn create_image(&self, name: &str, desc: &ImageDesc) -> Result<Image> {
        let [w, h] = desc.extent;
        let max = self.info().max_image_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(Error::invalid(
                "image size",
                format!("{name} is {w}x{h}; {} makes 1 to {max} a side", self.info().name),
            ));
        }
        if desc.cube && (desc.layers != 6 || w != h) {
            return Err(Error::invalid("image", format!("cube map {name} needs 6 square layers")));
        }
        self.check_image_limits(name, desc)?;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: w, height: h, depth: 1 })
            .mip_levels(desc.mip_levels)
            .array_layers(desc.layers)
            .flags(if desc.cube { vk::ImageCreateFlags::CUBE_COMPATIBLE } else { vk::ImageCreateFlags::empty() })
            .samples(vk::SampleCountFlags::from_raw(desc.samples.max(1)))
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let d = self.device();
        // SAFETY: valid create info on a live device.
        let raw = unsafe { d.create_image(&info, None) }.map_err(vk_err("vkCreateImage"))?;
        // SAFETY: `raw` was just created from this device.
        let req = unsafe { d.get_image_memory_requirements(raw) };
        let allocation = match self.allocate(name, req, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound image.
                unsafe { d.destroy_image(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: the allocation satisfies `req` and is not bound to anything else.
        let bound = unsafe { d.bind_image_memory(raw, allocation.memory(), allocation.offset()) };
        let mut inner = ImageInner {
            shared: self.shared.clone(),
            raw,
            view: vk::ImageView::null(),
            layer_views: Vec::new(),
            desc: desc.clone(),
            allocation: Some(allocation),
        };
        bound.map_err(vk_err("vkBindImageMemory"))?;
        let view_type = match (desc.cube, desc.layers) {
            (true, _) => vk::ImageViewType::CUBE,
            (false, 1) if !desc.array => vk::ImageViewType::TYPE_2D,
            (false, _) => vk::ImageViewType::TYPE_2D_ARRAY,
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(view_type)
            .format(desc.format)
            .subresource_range(desc.full_range());
        // An image only copied and blitted (a supersampled target's halving steps) has no
        // usage a view may have, and needs none: its view stays null.
        use vk::ImageUsageFlags as U;
        let viewed = U::SAMPLED
            | U::STORAGE
            | U::COLOR_ATTACHMENT
            | U::DEPTH_STENCIL_ATTACHMENT
            | U::TRANSIENT_ATTACHMENT
            | U::INPUT_ATTACHMENT;
        if desc.usage.intersects(viewed) {
            // SAFETY: the image is bound and the range is within it. A null view is ignored
            // when `inner` is retired after a failure here.
            inner.view = unsafe { d.create_image_view(&view_info, None) }.map_err(vk_err("vkCreateImageView"))?;
        }
        let attachment = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        if desc.layers > 1 && desc.usage.intersects(attachment) {
            for layer in 0..desc.layers {
                let range = vk::ImageSubresourceRange { base_array_layer: layer, layer_count: 1, ..desc.full_range() };
                let info = vk::ImageViewCreateInfo::default()
                    .image(raw)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(desc.format)
                    .subresource_range(range);
                // SAFETY: as above; views made so far are retired with `inner` on failure.
                let v = unsafe { d.create_image_view(&info, None) }.map_err(vk_err("vkCreateImageView"))?;
                self.set_name(v, &format!("{name} layer {layer}"));
                inner.layer_views.push(v);
            }
        }
        self.set_name(raw, name);
        if inner.view != vk::ImageView::null() {
            self.set_name(inner.view, &format!("{name} view"));
        }
        Ok(Image { inner: Arc::new(inner) })
    }
}

/// One mesh's share of an [`IndexBuffer`] that holds several meshes' indices: indices
/// `first..first + count`, which count from vertex `base_vertex` of the streams bound beside
/// it (Vulkan's `vertexOffset`), so the meshes of a pool share one set of vertex buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct IndexPart {
    /// First index of the part.
    pub first: u32,
    /// Indices in the part.
    pub count: u32,
    /// The vertex that index 0 of the part names.
    pub base_vertex: i32,
    /// The largest vertex a draw of the part reads: `base_vertex` plus its largest index.
    pub max_vertex: u32,
}

/// A buffer of 32-bit triangle-list indices in parts (one per mesh) that knows each part's
/// range and the largest vertex it reads: a draw names a part and checks it against what it
/// binds, so no index can fetch past a vertex buffer.
pub(crate) struct IndexBuffer {
    pub(super) buffer: Buffer,
    parts: Vec<IndexPart>,
}

/// One mesh's part of an index buffer: its indices, the vertex of the shared streams its
/// index 0 names, and, where its vertices were renumbered, the new number of each (the
/// indices are stored renumbered).
pub type IndexSource<'a> = (&'a [u32], u32, Option<&'a [u32]>);

impl IndexBuffer {
    /// `parts` are each mesh's indices with the vertex its index 0 names, in buffer order,
    /// and where its vertices were renumbered the new number of each.
    pub(super) fn new(buffer: Buffer, parts: &[IndexSource<'_>]) -> Self {
        let mut first = 0u32;
        let parts = parts
            .iter()
            .map(|&(indices, base, number)| {
                let max = match number {
                    None => indices.iter().copied().max(),
                    Some(n) => indices.iter().map(|&i| n[i as usize]).max(),
                }
                .unwrap_or(0);
                let part =
                    IndexPart { first, count: indices.len() as u32, base_vertex: base as i32, max_vertex: base + max };
                first += indices.len() as u32;
                part
            })
            .collect();
        Self { buffer, parts }
    }

    /// The parts, in buffer order.
    pub fn parts(&self) -> &[IndexPart] {
        &self.parts
    }

    /// Bytes of index data.
    pub fn size(&self) -> u64 {
        self.buffer.size()
    }
}
