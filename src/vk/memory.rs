//! Buffers and images with their memory, through gpu-allocator.
//!
//! Resources are destroyed explicitly (`Context::destroy_buffer`, `destroy_image`) by their
//! owner, because destruction must be ordered after the GPU's last use, which only the owner
//! knows. The price of explicit destruction is the risk of a leak (kajiya's staging-buffer
//! story), so [`Context::allocation_report`] is asserted to be empty by the tests after every
//! render.

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::Context;
use crate::error::{Error, Result, vk_err};

/// What to create a [`Buffer`] with.
#[derive(Clone, Debug)]
pub struct BufferDesc {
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

/// A buffer and its memory.
pub struct Buffer {
    /// The Vulkan handle.
    pub raw: vk::Buffer,
    /// Size in bytes.
    pub size: u64,
    allocation: Allocation,
}

impl Buffer {
    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.mapped_slice()
    }
    /// Writes `bytes` at `offset` into a host-visible buffer.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<()> {
        let size = self.size;
        let slice = self
            .allocation
            .mapped_slice_mut()
            .ok_or_else(|| Error::invalid("buffer write", "buffer is not host-visible"))?;
        let dst = slice.get_mut(offset..offset + bytes.len()).ok_or_else(|| {
            Error::invalid("buffer write", format!("{} bytes at {offset} overflow a {size}-byte buffer", bytes.len()))
        })?;
        dst.copy_from_slice(bytes);
        Ok(())
    }
}

/// What to create an [`Image`] with (2D, optionally cube-compatible later).
#[derive(Clone, Debug)]
pub struct ImageDesc {
    /// Texel format.
    pub format: vk::Format,
    /// Width and height.
    pub extent: [u32; 2],
    /// Mip levels (≥ 1).
    pub mip_levels: u32,
    /// Usage flags.
    pub usage: vk::ImageUsageFlags,
    /// Array layers: 1, or 6 for a cube map.
    pub layers: u32,
}

impl ImageDesc {
    /// A single-level 2D image.
    pub fn new_2d(format: vk::Format, extent: [u32; 2], usage: vk::ImageUsageFlags) -> Self {
        Self { format, extent, mip_levels: 1, usage, layers: 1 }
    }
    /// A single-level cube map (six square layers, viewed as a cube).
    pub fn new_cube(format: vk::Format, size: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { format, extent: [size, size], mip_levels: 1, usage, layers: 6 }
    }
    /// Whether this is a cube map.
    pub fn is_cube(&self) -> bool {
        self.layers == 6
    }
    /// Sets the mip count.
    pub fn mip_levels(mut self, n: u32) -> Self {
        self.mip_levels = n.max(1);
        self
    }
}

/// An image, its memory and a view of all its levels.
pub struct Image {
    /// The Vulkan handle.
    pub raw: vk::Image,
    /// A view of every mip level.
    pub view: vk::ImageView,
    /// What it was created with.
    pub desc: ImageDesc,
    allocation: Allocation,
}

impl Image {
    /// The aspect its view covers.
    pub fn aspect(&self) -> vk::ImageAspectFlags {
        aspect_of(self.desc.format)
    }
    /// The subresource range covering the whole image.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect())
            .level_count(self.desc.mip_levels)
            .layer_count(self.desc.layers)
    }
}

/// Depth formats get the depth aspect; everything else colour.
pub fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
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
        let mut guard = self.allocator.lock().unwrap_or_else(|p| p.into_inner());
        let allocator = guard.as_mut().ok_or_else(|| Error::invalid("allocator", "used after shutdown"))?;
        allocator
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| Error::Alloc { name: name.into(), source })
    }

    fn free(&self, allocation: Allocation) {
        let mut guard = self.allocator.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(a) = guard.as_mut() {
            if let Err(e) = a.free(allocation) {
                log::error!("freeing GPU memory failed: {e}");
            }
        }
    }

    /// Creates a named buffer with memory bound.
    pub fn create_buffer(&self, name: &str, desc: &BufferDesc) -> Result<Buffer> {
        if desc.size == 0 {
            return Err(Error::invalid("buffer size", format!("`{name}` has size 0")));
        }
        let info = vk::BufferCreateInfo::default().size(desc.size).usage(desc.usage);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { self.device.create_buffer(&info, None) }.map_err(vk_err("vkCreateBuffer"))?;
        // SAFETY: `raw` was just created from this device.
        let req = unsafe { self.device.get_buffer_memory_requirements(raw) };
        let allocation = match self.allocate(name, req, desc.location, true) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound buffer.
                unsafe { self.device.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: the allocation satisfies `req` and is not bound to anything else.
        let bound = unsafe { self.device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let buffer = Buffer { raw, size: desc.size, allocation };
        if let Err(r) = bound {
            self.destroy_buffer(buffer);
            return Err(Error::Vk { call: "vkBindBufferMemory", result: r });
        }
        self.set_name(raw, name);
        Ok(buffer)
    }

    /// Destroys a buffer the GPU no longer uses, and frees its memory.
    pub fn destroy_buffer(&self, buffer: Buffer) {
        // SAFETY: the caller guarantees the GPU is done with it.
        unsafe { self.device.destroy_buffer(buffer.raw, None) };
        self.free(buffer.allocation);
    }

    /// Creates a named, device-local 2D image with a view of all levels.
    pub fn create_image(&self, name: &str, desc: &ImageDesc) -> Result<Image> {
        let [w, h] = desc.extent;
        let max = self.info().max_image_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(Error::invalid("image size", format!("`{name}` is {w}x{h}; allowed 1..={max}")));
        }
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: w, height: h, depth: 1 })
            .mip_levels(desc.mip_levels)
            .array_layers(desc.layers)
            .flags(if desc.is_cube() { vk::ImageCreateFlags::CUBE_COMPATIBLE } else { vk::ImageCreateFlags::empty() })
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { self.device.create_image(&info, None) }.map_err(vk_err("vkCreateImage"))?;
        // SAFETY: `raw` was just created from this device.
        let req = unsafe { self.device.get_image_memory_requirements(raw) };
        let allocation = match self.allocate(name, req, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound image.
                unsafe { self.device.destroy_image(raw, None) };
                return Err(e);
            }
        };
        // SAFETY: the allocation satisfies `req` and is not bound to anything else.
        let bound = unsafe { self.device.bind_image_memory(raw, allocation.memory(), allocation.offset()) };
        let mut image = Image { raw, view: vk::ImageView::null(), desc: desc.clone(), allocation };
        if let Err(r) = bound {
            self.destroy_image(image);
            return Err(Error::Vk { call: "vkBindImageMemory", result: r });
        }
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(if desc.is_cube() { vk::ImageViewType::CUBE } else { vk::ImageViewType::TYPE_2D })
            .format(desc.format)
            .subresource_range(image.full_range());
        // SAFETY: the image is bound and the range is within it.
        match unsafe { self.device.create_image_view(&view_info, None) } {
            Ok(v) => image.view = v,
            Err(r) => {
                self.destroy_image(image);
                return Err(Error::Vk { call: "vkCreateImageView", result: r });
            }
        }
        self.set_name(raw, name);
        self.set_name(image.view, &format!("{name} view"));
        Ok(image)
    }

    /// Destroys an image the GPU no longer uses, its view, and frees its memory.
    pub fn destroy_image(&self, image: Image) {
        // SAFETY: the caller guarantees the GPU is done with it; a null view is ignored.
        unsafe {
            self.device.destroy_image_view(image.view, None);
            self.device.destroy_image(image.raw, None);
        }
        self.free(image.allocation);
    }
}
