//! Command recording and submission: one-shot submits, barriers, uploads, timestamps.
//!
//! Uploads go through an [`Uploader`]: every staging copy of a scene is recorded into one
//! command buffer and submitted once, then the staging buffers are freed — one queue wait
//! per scene load instead of one per resource.

use ash::vk;

use super::Context;
use super::memory::{Buffer, BufferDesc, Image, ImageDesc};
use crate::error::{Error, Result, vk_err};

/// One image layout transition, expressed with synchronization2 stage and access masks.
#[derive(Clone, Copy, Debug)]
pub struct Transition {
    /// Layout before.
    pub old: vk::ImageLayout,
    /// Layout after.
    pub new: vk::ImageLayout,
    /// Stages that wrote (or must finish) before.
    pub src_stage: vk::PipelineStageFlags2,
    /// Writes to make available.
    pub src_access: vk::AccessFlags2,
    /// Stages that wait.
    pub dst_stage: vk::PipelineStageFlags2,
    /// Accesses that must see the writes.
    pub dst_access: vk::AccessFlags2,
}

impl Context {
    /// Records an image barrier for `range` of `image`.
    pub fn cmd_transition(
        &self,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        range: vk::ImageSubresourceRange,
        t: Transition,
    ) {
        let barrier = vk::ImageMemoryBarrier2::default()
            .image(image)
            .subresource_range(range)
            .old_layout(t.old)
            .new_layout(t.new)
            .src_stage_mask(t.src_stage)
            .src_access_mask(t.src_access)
            .dst_stage_mask(t.dst_stage)
            .dst_access_mask(t.dst_access);
        let barriers = [barrier];
        let dep = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: `cmd` is recording; the image is live.
        unsafe { self.device.cmd_pipeline_barrier2(cmd, &dep) };
    }

    /// Allocates a primary command buffer from the context's pool.
    pub fn allocate_command_buffer(&self, name: &str) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: valid pool owned by this device.
        let cmd =
            unsafe { self.device.allocate_command_buffers(&info) }.map_err(vk_err("vkAllocateCommandBuffers"))?[0];
        self.set_name(cmd, name);
        Ok(cmd)
    }

    /// Frees a command buffer that is not pending.
    pub fn free_command_buffer(&self, cmd: vk::CommandBuffer) {
        // SAFETY: the caller waited for its submission.
        unsafe { self.device.free_command_buffers(self.command_pool, &[cmd]) };
    }

    /// Begins a one-time-submit recording on `cmd` (resetting it).
    pub fn begin(&self, cmd: vk::CommandBuffer) -> Result<()> {
        let info = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: `cmd` is not pending (callers wait on their fences before re-recording).
        unsafe {
            self.device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vk_err("vkResetCommandBuffer"))?;
            self.device.begin_command_buffer(cmd, &info).map_err(vk_err("vkBeginCommandBuffer"))
        }
    }

    /// Ends `cmd`, submits it and blocks until the GPU has finished it.
    pub fn end_submit_wait(&self, cmd: vk::CommandBuffer) -> Result<()> {
        // SAFETY: `cmd` is recording and was begun by `begin`.
        unsafe { self.device.end_command_buffer(cmd) }.map_err(vk_err("vkEndCommandBuffer"))?;
        // SAFETY: default fence create info.
        let fence = unsafe { self.device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .map_err(vk_err("vkCreateFence"))?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        // SAFETY: the queue is externally synchronised by `&self` use on one thread at a time
        // (Context is not Sync for queue submission: Renderer methods take `&mut self`).
        let result = unsafe {
            self.device
                .queue_submit2(self.queue, &submit, fence)
                .map_err(vk_err("vkQueueSubmit2"))
                .and_then(|_| self.device.wait_for_fences(&[fence], true, u64::MAX).map_err(vk_err("vkWaitForFences")))
        };
        // SAFETY: the fence is signalled (or the submit failed and it was never used).
        unsafe { self.device.destroy_fence(fence, None) };
        result
    }

    /// Records `f` into a fresh command buffer, submits it and waits.
    pub fn one_shot(&self, name: &str, f: impl FnOnce(vk::CommandBuffer) -> Result<()>) -> Result<()> {
        let cmd = self.allocate_command_buffer(name)?;
        let result = self.begin(cmd).and_then(|_| f(cmd)).and_then(|_| self.end_submit_wait(cmd));
        if result.is_err() {
            // Wait so freeing cannot race a submission that did go out.
            let _ = self.wait_idle();
        }
        self.free_command_buffer(cmd);
        result
    }
}

/// Batches staging uploads into one submission.
pub struct Uploader<'a> {
    ctx: &'a Context,
    cmd: vk::CommandBuffer,
    staging: Vec<Buffer>,
}

impl<'a> Uploader<'a> {
    /// Starts recording uploads.
    pub fn new(ctx: &'a Context) -> Result<Self> {
        let cmd = ctx.allocate_command_buffer("lamina upload")?;
        if let Err(e) = ctx.begin(cmd) {
            ctx.free_command_buffer(cmd);
            return Err(e);
        }
        Ok(Self { ctx, cmd, staging: Vec::new() })
    }

    fn stage(&mut self, name: &str, bytes: &[u8]) -> Result<vk::Buffer> {
        let desc = BufferDesc::cpu_to_gpu(bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC);
        let mut buf = self.ctx.create_buffer(&format!("{name} staging"), &desc)?;
        let written = buf.write(0, bytes);
        let raw = buf.raw;
        self.staging.push(buf);
        written.map(|_| raw)
    }

    /// A device-local buffer filled with `bytes`.
    pub fn buffer(&mut self, name: &str, usage: vk::BufferUsageFlags, bytes: &[u8]) -> Result<Buffer> {
        let src = self.stage(name, bytes)?;
        let desc = BufferDesc::gpu_only(bytes.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST);
        let dst = self.ctx.create_buffer(name, &desc)?;
        let region = [vk::BufferCopy::default().size(bytes.len() as u64)];
        // SAFETY: both buffers are live and large enough; `cmd` is recording.
        unsafe { self.ctx.device.cmd_copy_buffer(self.cmd, src, dst.raw, &region) };
        Ok(dst)
    }

    /// A sampled image whose level 0 (every layer) is `texels` (`texel_bytes` per texel,
    /// layers consecutive), with the remaining levels generated by blits (each level from the
    /// one above, linear filter — see [`generate_mips`]).
    pub fn image(&mut self, name: &str, desc: &ImageDesc, texels: &[u8], texel_bytes: u32) -> Result<Image> {
        let [w, h] = desc.extent;
        if texels.len() as u64 != u64::from(w) * u64::from(h) * u64::from(texel_bytes) * u64::from(desc.layers) {
            let msg =
                format!("`{name}`: {} bytes for {w}x{h}x{} texels of {texel_bytes} bytes", texels.len(), desc.layers);
            return Err(Error::invalid("texture data", msg));
        }
        let src = self.stage(name, texels)?;
        let mut desc = desc.clone();
        desc.usage |= vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED;
        if desc.mip_levels > 1 {
            desc.usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let image = self.ctx.create_image(name, &desc)?;
        self.ctx.cmd_transition(
            self.cmd,
            image.raw,
            image.full_range(),
            Transition {
                old: vk::ImageLayout::UNDEFINED,
                new: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                src_stage: vk::PipelineStageFlags2::NONE,
                src_access: vk::AccessFlags2::NONE,
                // Both the copy into level 0 and the blits into levels 1.. wait on this.
                dst_stage: vk::PipelineStageFlags2::ALL_TRANSFER,
                dst_access: vk::AccessFlags2::TRANSFER_WRITE,
            },
        );
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(desc.layers),
            )
            .image_extent(vk::Extent3D { width: w, height: h, depth: 1 })];
        // SAFETY: the image is in TRANSFER_DST_OPTIMAL and the staging buffer holds w*h texels.
        unsafe {
            self.ctx.device.cmd_copy_buffer_to_image(
                self.cmd,
                src,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &region,
            )
        };
        generate_mips(self.ctx, self.cmd, &image);
        Ok(image)
    }

    /// The context uploads are made on.
    pub fn context(&self) -> &'a Context {
        self.ctx
    }

    /// Submits every recorded upload, waits, and frees the staging memory.
    pub fn finish(self) -> Result<()> {
        // Make the buffer copies visible to vertex and index fetches (images got their own
        // barriers into SHADER_READ_ONLY_OPTIMAL).
        let reads = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT | vk::PipelineStageFlags2::INDEX_INPUT)
            .dst_access_mask(vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ)];
        // SAFETY: `cmd` is recording.
        unsafe {
            self.ctx.device.cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().memory_barriers(&reads))
        };
        let result = self.ctx.end_submit_wait(self.cmd);
        if result.is_err() {
            let _ = self.ctx.wait_idle();
        }
        self.ctx.free_command_buffer(self.cmd);
        for b in self.staging {
            self.ctx.destroy_buffer(b);
        }
        result
    }

    /// Abandons the batch (after an error), freeing everything it staged.
    pub fn abandon(self) {
        // SAFETY: ending a recording command buffer that is never submitted.
        let _ = unsafe { self.ctx.device.end_command_buffer(self.cmd) };
        self.ctx.free_command_buffer(self.cmd);
        for b in self.staging {
            self.ctx.destroy_buffer(b);
        }
    }
}

/// Fills levels 1.. of `image` (level 0 in TRANSFER_DST) by successive linear blits and
/// leaves every level in SHADER_READ_ONLY_OPTIMAL.
///
/// Why blits from level i−1: each level averages 2×2 texels of the previous one, which is a
/// box filter; blitting between `_SRGB` images filters in linear space (the spec requires
/// the conversion), so sRGB data stays correct.
pub fn generate_mips(ctx: &Context, cmd: vk::CommandBuffer, image: &Image) {
    let levels = image.desc.mip_levels;
    let layers = image.desc.layers;
    let level = |l: u32| {
        vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .base_mip_level(l)
            .level_count(1)
            .layer_count(layers)
    };
    let to_src = Transition {
        old: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        new: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        src_stage: vk::PipelineStageFlags2::ALL_TRANSFER,
        src_access: vk::AccessFlags2::TRANSFER_WRITE,
        dst_stage: vk::PipelineStageFlags2::BLIT,
        dst_access: vk::AccessFlags2::TRANSFER_READ,
    };
    let [mut w, mut h] = image.desc.extent.map(|v| v as i32);
    for l in 1..levels {
        ctx.cmd_transition(cmd, image.raw, level(l - 1), to_src);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let sub = |m| {
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .mip_level(m)
                .layer_count(layers)
        };
        let blit = [vk::ImageBlit::default()
            .src_subresource(sub(l - 1))
            .src_offsets([vk::Offset3D::default(), vk::Offset3D { x: w, y: h, z: 1 }])
            .dst_subresource(sub(l))
            .dst_offsets([vk::Offset3D::default(), vk::Offset3D { x: nw, y: nh, z: 1 }])];
        // SAFETY: level l-1 is TRANSFER_SRC, level l TRANSFER_DST; format features were
        // checked by the caller (linear blit support) before asking for mips.
        unsafe {
            ctx.device.cmd_blit_image(
                cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &blit,
                vk::Filter::LINEAR,
            )
        };
        (w, h) = (nw, nh);
    }
    // Levels 0..levels-1 are TRANSFER_SRC now, the last one TRANSFER_DST.
    let read = |old, src_access| Transition {
        old,
        new: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        src_stage: vk::PipelineStageFlags2::ALL_TRANSFER,
        src_access,
        dst_stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        dst_access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };
    if levels > 1 {
        let t = read(vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::AccessFlags2::TRANSFER_READ);
        ctx.cmd_transition(cmd, image.raw, level(0).level_count(levels - 1), t);
    }
    let t = read(vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::AccessFlags2::TRANSFER_WRITE);
    ctx.cmd_transition(cmd, image.raw, level(levels - 1), t);
}

/// A timestamp query pool: two queries (begin, end) per frame slot.
pub struct Timestamps {
    pool: vk::QueryPool,
    slots: u32,
}

impl Timestamps {
    /// A pool for `slots` frames.
    pub fn new(ctx: &Context, slots: u32) -> Result<Self> {
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(slots * 2);
        // SAFETY: valid create info.
        let pool = unsafe { ctx.device.create_query_pool(&info, None) }.map_err(vk_err("vkCreateQueryPool"))?;
        ctx.set_name(pool, "lamina timestamps");
        Ok(Self { pool, slots })
    }

    /// Resets slot `i` and writes its begin stamp (call before any work in `cmd`).
    pub fn begin(&self, ctx: &Context, cmd: vk::CommandBuffer, i: u32) {
        let i = i % self.slots;
        // SAFETY: `cmd` is recording outside a rendering scope; queries are in range.
        unsafe {
            ctx.device.cmd_reset_query_pool(cmd, self.pool, i * 2, 2);
            ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::TOP_OF_PIPE, self.pool, i * 2);
        }
    }

    /// Writes the end stamp of slot `i`, after all work in `cmd`.
    pub fn end(&self, ctx: &Context, cmd: vk::CommandBuffer, i: u32) {
        let i = i % self.slots;
        // SAFETY: as in `begin`.
        unsafe { ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::BOTTOM_OF_PIPE, self.pool, i * 2 + 1) };
    }

    /// Milliseconds between the two stamps of slot `i` (the submission must have completed).
    pub fn read_ms(&self, ctx: &Context, i: u32) -> Result<f64> {
        let i = i % self.slots;
        let mut data = [0u64; 2];
        // SAFETY: both queries were written by a completed submission.
        unsafe {
            ctx.device.get_query_pool_results(
                self.pool,
                i * 2,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(vk_err("vkGetQueryPoolResults"))?;
        let ticks = data[1].saturating_sub(data[0]) as f64;
        Ok(ticks * ctx.info().timestamp_period_ns as f64 / 1.0e6)
    }

    /// Destroys the pool.
    pub fn destroy(self, ctx: &Context) {
        // SAFETY: no pending submission uses it.
        unsafe { ctx.device.destroy_query_pool(self.pool, None) };
    }
}
