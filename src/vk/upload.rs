//! Uploads: every staging copy of a scene is recorded into one command buffer and submitted
//! once — one submission per scene load instead of one per resource, and no wait: later
//! submissions on the queue are ordered after it by the final barrier, and the staging
//! buffers are retired behind it. Mip chains arrive complete (built on the CPU, see
//! `scene::mipmap`), so an image is one copy, not a chain of blits.

use ash::vk;

use super::Context;
use super::command::Encoder;
use super::context::SubmissionIndex;
use super::conv::ImageUse;
use super::memory::{Buffer, BufferDesc, BufferInner, Image, ImageDesc, ImageInner, IndexBuffer, IndexSource};
use crate::error::{Error, Result};

/// What an upload keeps alive until it is submitted: its staging buffers and its
/// destinations (a caller may drop a destination before `finish`).
enum Held {
    Staging(#[allow(dead_code)] Buffer),
    Buffer(#[allow(dead_code)] std::sync::Arc<BufferInner>),
    Image(#[allow(dead_code)] std::sync::Arc<ImageInner>),
}

/// Batches staging uploads into one submission.
pub(crate) struct Uploader<'c> {
    ctx: &'c Context,
    enc: Encoder<'c>,
    held: Vec<Held>,
}

impl<'c> Uploader<'c> {
    /// Starts recording uploads.
    pub fn new(ctx: &'c Context) -> Result<Self> {
        Ok(Self { ctx, enc: Encoder::new(ctx, "lamina upload")?, held: Vec::new() })
    }

    /// The context it uploads to.
    pub fn context(&self) -> &'c Context {
        self.ctx
    }

    /// A staging buffer of `size` bytes that `fill` writes, kept until submission.
    fn stage_filled(&mut self, name: &str, size: u64, fill: impl FnOnce(&mut [u8])) -> Result<vk::Buffer> {
        let desc = BufferDesc::cpu_to_gpu(size, vk::BufferUsageFlags::TRANSFER_SRC);
        let mut buf = self.ctx.create_buffer(&format!("{name} staging"), &desc)?;
        fill(buf.mapped_mut()?);
        let raw = buf.raw();
        self.held.push(Held::Staging(buf));
        Ok(raw)
    }

    /// A device-local buffer of `size` bytes that `fill` writes once, never assembled on the
    /// host first: into a staging buffer, or, where the device shares the host's memory,
    /// into the buffer itself. There a staging copy would only double the memory a big mesh
    /// takes while it loads (the copy is the host's work too), and the submission that
    /// follows makes host writes visible to the device.
    pub fn buffer_filled(
        &mut self,
        name: &str,
        usage: vk::BufferUsageFlags,
        size: u64,
        fill: impl FnOnce(&mut [u8]),
    ) -> Result<Buffer> {
        if self.ctx.info().unified_memory {
            let mut buf = self.ctx.create_buffer(name, &BufferDesc::cpu_to_gpu(size, usage))?;
            fill(buf.mapped_mut()?);
            return Ok(buf);
        }
        let src = self.stage_filled(name, size, fill)?;
        let desc = BufferDesc::gpu_only(size, usage | vk::BufferUsageFlags::TRANSFER_DST);
        let dst = self.ctx.create_buffer(name, &desc)?;
        let region = [vk::BufferCopy::default().size(size)];
        // SAFETY: both buffers are alive until submission (held) and `size` bytes large.
        unsafe { self.enc.device().cmd_copy_buffer(self.enc.raw(), src, dst.raw(), &region) };
        self.held.push(Held::Buffer(dst.keep_alive()));
        Ok(dst)
    }

    /// A device-local index buffer holding `parts` (each mesh's indices, renumbered where it
    /// says so, in one pass: no renumbered copy on the host).
    pub fn index_buffer(&mut self, name: &str, parts: &[IndexSource<'_>]) -> Result<IndexBuffer> {
        let size: u64 = parts.iter().map(|(i, _, _)| 4 * i.len() as u64).sum();
        let buffer = self.buffer_filled(name, vk::BufferUsageFlags::INDEX_BUFFER, size, |dst| {
            let mut offset = 0;
            for &(indices, _, number) in parts {
                let part = &mut dst[offset..offset + 4 * indices.len()];
                match number {
                    None => part.copy_from_slice(bytemuck::cast_slice(indices)),
                    Some(n) => {
                        for (out, &i) in part.chunks_exact_mut(4).zip(indices) {
                            out.copy_from_slice(&n[i as usize].to_le_bytes());
                        }
                    }
                }
                offset += part.len();
            }
        })?;
        Ok(IndexBuffer::new(buffer, parts))
    }

    /// Sampled images, each of whose levels its [`ImageUpload`] gives, left in `Sampled`:
    /// one staging buffer and one copy command (a region per level) per image. Every
    /// staging buffer is created first and then filled on every core, each level written
    /// straight from its source (converted on the way where it says so): no level is
    /// assembled on the host before the staging copy.
    pub fn images(&mut self, uploads: &[ImageUpload<'_>]) -> Result<Vec<Image>> {
        let mut regions = Vec::with_capacity(uploads.len());
        for u in uploads {
            regions.push(u.regions()?);
        }
        let mut staging = Vec::with_capacity(uploads.len());
        for u in uploads {
            let size: usize = u.levels.iter().map(Texels::len).sum();
            let desc = BufferDesc::cpu_to_gpu(size as u64, vk::BufferUsageFlags::TRANSFER_SRC);
            staging.push(self.ctx.create_buffer(&format!("{} staging", u.name), &desc)?);
        }
        // Each level's destination in its image's staging buffer, filled in parallel.
        let mut writes: Vec<(&mut [u8], &Texels<'_>)> = Vec::new();
        for (buf, u) in staging.iter_mut().zip(uploads) {
            let mut rest = buf.mapped_mut()?;
            for level in &u.levels {
                let (dst, tail) = std::mem::take(&mut rest).split_at_mut(level.len());
                writes.push((dst, level));
                rest = tail;
            }
        }
        {
            use rayon::prelude::*;
            writes.into_par_iter().for_each(|(dst, level)| level.write(dst));
        }
        let mut images = Vec::with_capacity(uploads.len());
        for ((u, regions), buf) in uploads.iter().zip(&regions).zip(staging) {
            let src = buf.raw();
            self.held.push(Held::Staging(buf));
            let mut desc = u.desc.clone();
            desc.usage |= vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED;
            let image = self.ctx.create_image(&u.name, &desc)?;
            self.held.push(Held::Image(image.keep_alive()));
            self.enc.barrier_range(image.raw(), desc.full_range(), &[], ImageUse::TransferDst, false);
            // SAFETY: the image is in TRANSFER_DST_OPTIMAL; the staging buffer holds every
            // level at the offsets of `regions` (sizes checked by `regions`).
            unsafe {
                self.enc.device().cmd_copy_buffer_to_image(
                    self.enc.raw(),
                    src,
                    image.raw(),
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    regions,
                )
            };
            self.enc.barrier_range(image.raw(), desc.full_range(), &[ImageUse::TransferDst], ImageUse::Sampled, true);
            images.push(image);
        }
        Ok(images)
    }

    /// Submits every recorded upload. Nothing waits: the staging buffers are retired behind
    /// the submission, and the final barrier orders every later use of the uploads.
    pub fn finish(mut self) -> Result<SubmissionIndex> {
        // Make the buffer copies visible to vertex, index and shader reads (images got their
        // own barriers into SHADER_READ_ONLY_OPTIMAL).
        self.enc.memory_barrier(
            (vk::PipelineStageFlags2::ALL_TRANSFER, vk::AccessFlags2::TRANSFER_WRITE),
            (
                vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT
                    | vk::PipelineStageFlags2::INDEX_INPUT
                    | vk::PipelineStageFlags2::VERTEX_SHADER
                    | vk::PipelineStageFlags2::FRAGMENT_SHADER,
                vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ | vk::AccessFlags2::SHADER_READ,
            ),
        );
        let index = self.enc.submit()?;
        // Dropping `held` now retires the staging buffers behind `index`.
        drop(std::mem::take(&mut self.held));
        Ok(index)
    }
}

/// One level's texels (every layer consecutive) as the source of an image upload: bytes the
/// image holds as they are, or bytes that a conversion turns into `ratio.0 / ratio.1` times
/// as many on their way into the staging buffer (8-bit sRGB texels stored as 16-bit linear,
/// 2/1; 32-bit floats as 16-bit UNORM, 1/2).
#[derive(Clone, Copy)]
pub(crate) struct Texels<'a> {
    src: &'a [u8],
    ratio: (usize, usize),
    convert: fn(&[u8], &mut [u8]),
}

impl<'a> Texels<'a> {
    /// Bytes the image holds as they are.
    pub fn bytes(src: &'a [u8]) -> Self {
        Self { src, ratio: (1, 1), convert: |s, d| d.copy_from_slice(s) }
    }

    /// Bytes that `convert` writes into `ratio.0 / ratio.1` times as many (it fills the
    /// whole slice).
    pub fn converted(src: &'a [u8], ratio: (usize, usize), convert: fn(&[u8], &mut [u8])) -> Self {
        Self { src, ratio, convert }
    }

    /// The bytes it takes in the image.
    pub fn len(&self) -> usize {
        self.src.len() * self.ratio.0 / self.ratio.1
    }

    fn write(&self, dst: &mut [u8]) {
        (self.convert)(self.src, dst)
    }
}

/// A sampled image to upload: its description, its levels (level 0 first) and the bytes of
/// a texel in the image.
pub(crate) struct ImageUpload<'a> {
    pub name: String,
    pub desc: ImageDesc,
    pub levels: Vec<Texels<'a>>,
    pub texel_bytes: u32,
}

impl ImageUpload<'_> {
    /// Bytes of all its levels, as the image holds them.
    pub fn bytes(&self) -> u64 {
        self.levels.iter().map(|l| l.len() as u64).sum()
    }

    /// The copy regions of its levels, back to back in one staging buffer; an error naming
    /// the image where a level's size does not match the description.
    fn regions(&self) -> Result<Vec<vk::BufferImageCopy>> {
        let (name, desc, texel_bytes) = (&self.name, &self.desc, self.texel_bytes);
        if self.levels.len() != desc.mip_levels as usize {
            return Err(Error::invalid(
                "texture data",
                format!("`{name}`: {} levels for {}", self.levels.len(), desc.mip_levels),
            ));
        }
        let [w, h] = desc.extent;
        let mut regions = Vec::with_capacity(self.levels.len());
        let mut offset = 0u64;
        for (i, level) in self.levels.iter().enumerate() {
            let (lw, lh) = ((w >> i).max(1), (h >> i).max(1));
            let want = u64::from(lw) * u64::from(lh) * u64::from(texel_bytes) * u64::from(desc.layers);
            if level.len() as u64 != want {
                let msg = format!(
                    "`{name}` level {i}: {} bytes for {lw}x{lh}x{} texels of {texel_bytes} bytes",
                    level.len(),
                    desc.layers
                );
                return Err(Error::invalid("texture data", msg));
            }
            regions.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(desc.aspect())
                            .mip_level(i as u32)
                            .layer_count(desc.layers),
                    )
                    .image_extent(vk::Extent3D { width: lw, height: lh, depth: 1 }),
            );
            offset += want;
        }
        Ok(regions)
    }
}
