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

    /// A staging buffer holding `parts` back to back.
    fn stage(&mut self, name: &str, parts: &[&[u8]]) -> Result<vk::Buffer> {
        let size: usize = parts.iter().map(|p| p.len()).sum();
        self.stage_filled(name, size as u64, |dst| {
            let mut offset = 0;
            for part in parts {
                dst[offset..offset + part.len()].copy_from_slice(part);
                offset += part.len();
            }
        })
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

    /// A sampled image whose levels are `levels` (level 0 first; every layer of a level
    /// consecutive; `texel_bytes` a texel), left in `Sampled`. One staging copy, one copy
    /// command with a region per level.
    pub fn image(&mut self, name: &str, desc: &ImageDesc, levels: &[&[u8]], texel_bytes: u32) -> Result<Image> {
        if levels.len() != desc.mip_levels as usize {
            return Err(Error::invalid(
                "texture data",
                format!("`{name}`: {} levels for {}", levels.len(), desc.mip_levels),
            ));
        }
        let [w, h] = desc.extent;
        let mut regions = Vec::with_capacity(levels.len());
        let mut offset = 0u64;
        for (i, level) in levels.iter().enumerate() {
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
        let src = self.stage(name, levels)?;
        let mut desc = desc.clone();
        desc.usage |= vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED;
        let image = self.ctx.create_image(name, &desc)?;
        self.held.push(Held::Image(image.keep_alive()));
        self.enc.barrier_range(image.raw(), desc.full_range(), &[], ImageUse::TransferDst, false);
        // SAFETY: the image is in TRANSFER_DST_OPTIMAL; the staging buffer holds every level
        // at the offsets of `regions` (sizes checked above).
        unsafe {
            self.enc.device().cmd_copy_buffer_to_image(
                self.enc.raw(),
                src,
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            )
        };
        self.enc.barrier_range(image.raw(), desc.full_range(), &[ImageUse::TransferDst], ImageUse::Sampled, true);
        Ok(image)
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
