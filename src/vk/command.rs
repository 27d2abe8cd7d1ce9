//! Typed command recording: an [`Encoder`] records transfers, barriers and timestamps, and
//! opens [`RenderPass`]es that record draws; [`Encoder::submit`] hands the commands to the
//! queue.
//!
//! # What keeps this safe
//!
//! * **Lifetimes.** An encoder borrows every resource it records (`&'a Buffer`, `&'a Image`,
//!   …) until it is submitted, so nothing recorded can be dropped in between; after
//!   submission, dropping retires a resource behind that submission (see [`super::context`]).
//! * **Checks before the driver sees a draw**, each a panic with a message (they are bugs in
//!   the caller, not bad input): a pipeline is bound; every descriptor set its layout has is
//!   bound, with the layout it declares; every vertex stream it reads is bound, with enough
//!   vertices for the draw (for indexed draws: for the largest vertex the drawn part of the
//!   index buffer names, its base vertex included); a draw names a part the buffer has;
//!   attachments share one extent and were created for their use.
//! * **What stays the caller's contract** (checked by the validation layer in every test, not
//!   here): image layouts named in transitions match the image's real state, and shaders index
//!   storage buffers within their size (render/ sizes the per-draw transform buffer to its
//!   draw list).

use std::marker::PhantomData;
use std::sync::MutexGuard;

use ash::vk;

use super::Context;
use super::context::{CommandBuffers, SubmissionIndex};
use super::conv::{self, ImageUse};
use super::descriptor::DescriptorSet;
use super::memory::{Buffer, Image, IndexBuffer};
use super::pipeline::{ComputePipeline, Pipeline};
use super::query::QueryPool;
use crate::error::Result;

/// Records commands into one command buffer; see the module docs.
pub(crate) struct Encoder<'a> {
    ctx: &'a Context,
    commands: Option<MutexGuard<'a, CommandBuffers>>,
    cmd: vk::CommandBuffer,
    _borrows: PhantomData<&'a ()>,
}

impl Drop for Encoder<'_> {
    fn drop(&mut self) {
        // Not submitted (an error on the way): the buffer goes back unused.
        if let Some(commands) = self.commands.take() {
            self.ctx.release_commands(commands, self.cmd);
        }
    }
}

impl<'a> Encoder<'a> {
    /// Begins recording. Only one encoder may record at a time on a context.
    pub fn new(ctx: &'a Context, name: &str) -> Result<Self> {
        let (commands, cmd) = ctx.begin_commands(name)?;
        Ok(Self { ctx, commands: Some(commands), cmd, _borrows: PhantomData })
    }

    /// Submits the commands; the returned index can be waited on.
    pub fn submit(self) -> Result<SubmissionIndex> {
        self.submit_with(&[], &[])
    }

    /// Submits, waiting on and then signalling binary semaphores (presentation).
    pub fn submit_with(
        mut self,
        waits: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signals: &[vk::Semaphore],
    ) -> Result<SubmissionIndex> {
        let commands = self.commands.take().expect("an encoder is submitted once");
        self.ctx.submit_commands(commands, self.cmd, waits, signals)
    }

    pub(super) fn device(&self) -> &ash::Device {
        self.ctx.device()
    }

    pub(super) fn raw(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// Records an image barrier over `range` from the uses in `from` (their stages and writes
    /// are the source scope; the first one's layout is the old layout when `keep`, else the
    /// contents are discarded) to `to`.
    pub(super) fn barrier_range(
        &mut self,
        image: vk::Image,
        range: vk::ImageSubresourceRange,
        from: &[ImageUse],
        to: ImageUse,
        keep: bool,
    ) {
        let old = from.first().map_or(vk::ImageLayout::UNDEFINED, |u| conv::image_use(*u).0);
        let (src_stage, src_access) =
            from.iter().fold((vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE), |(s, a), u| {
                let (_, stage, access) = conv::image_use(*u);
                (s | stage, a | conv::writes(access))
            });
        let (new, dst_stage, dst_access) = conv::image_use(to);
        let barrier = vk::ImageMemoryBarrier2::default()
            .image(image)
            .subresource_range(range)
            .old_layout(if keep { old } else { vk::ImageLayout::UNDEFINED })
            .new_layout(new)
            .src_stage_mask(src_stage)
            .src_access_mask(src_access)
            .dst_stage_mask(dst_stage)
            .dst_access_mask(dst_access);
        let barriers = [barrier];
        let dep = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: `cmd` is recording outside a render pass; the image is alive.
        unsafe { self.device().cmd_pipeline_barrier2(self.cmd, &dep) };
    }

    /// Copies `source` (the frame's colour target, last written as a colour attachment) into
    /// the acquired swapchain image `dst` and hands that to presentation; with `screenshot`,
    /// the presented pixels are also copied into it (tightly packed, 4 bytes a texel, in the
    /// swapchain's format) and made host-visible. The submission must wait on the acquire
    /// semaphore at `ALL_TRANSFER`, the stage the first barrier below starts from, so the
    /// image's layout transition happens after the presentation engine released it.
    pub fn present_blit(
        &mut self,
        source: &'a Image,
        dst: vk::Image,
        extent: [u32; 2],
        screenshot: Option<&'a Buffer>,
    ) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        self.transition(source, ImageUse::ColorTarget, ImageUse::TransferSrc);
        let range =
            vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
        let barrier = |old, new, src: (S, A), dst_scope: (S, A)| {
            vk::ImageMemoryBarrier2::default()
                .image(dst)
                .subresource_range(range)
                .old_layout(old)
                .new_layout(new)
                .src_stage_mask(src.0)
                .src_access_mask(src.1)
                .dst_stage_mask(dst_scope.0)
                .dst_access_mask(dst_scope.1)
        };
        let transfer_write = (S::ALL_TRANSFER, A::TRANSFER_WRITE);
        let to_dst = [barrier(L::UNDEFINED, L::TRANSFER_DST_OPTIMAL, (S::ALL_TRANSFER, A::NONE), transfer_write)];
        // SAFETY: recording outside a render pass; `dst` is an acquired image of a live
        // swapchain and `source` is alive (borrowed until submission).
        unsafe {
            let d = self.device();
            d.cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().image_memory_barriers(&to_dst));
            self.cmd_blit_whole(source.raw(), dst, extent, extent);
            let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
            let present = (S::NONE, A::NONE);
            if let Some(buffer) = screenshot {
                let to_src = [barrier(
                    L::TRANSFER_DST_OPTIMAL,
                    L::TRANSFER_SRC_OPTIMAL,
                    transfer_write,
                    (S::ALL_TRANSFER, A::TRANSFER_READ),
                )];
                d.cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().image_memory_barriers(&to_src));
                let copy = vk::BufferImageCopy::default().image_subresource(layers).image_extent(vk::Extent3D {
                    width: extent[0],
                    height: extent[1],
                    depth: 1,
                });
                d.cmd_copy_image_to_buffer(self.cmd, dst, L::TRANSFER_SRC_OPTIMAL, buffer.raw(), &[copy]);
                let to_present =
                    [barrier(L::TRANSFER_SRC_OPTIMAL, L::PRESENT_SRC_KHR, (S::ALL_TRANSFER, A::NONE), present)];
                d.cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().image_memory_barriers(&to_present));
            } else {
                let to_present = [barrier(L::TRANSFER_DST_OPTIMAL, L::PRESENT_SRC_KHR, transfer_write, present)];
                d.cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().image_memory_barriers(&to_present));
            }
        }
        if screenshot.is_some() {
            self.memory_barrier((S::COPY, A::TRANSFER_WRITE), (S::HOST, A::HOST_READ));
        }
    }

    /// Copies all of `src` (in `TransferSrc`) into `dst` (in `TransferDst`, the same size),
    /// converting between their formats as a sampler read and an attachment write would
    /// (a float image into an sRGB one is encoded).
    pub fn blit_image(&mut self, src: &'a Image, dst: &'a Image) {
        assert_eq!(dst.extent(), src.extent(), "blit between images of different sizes");
        // SAFETY: recording outside a render pass; both images are alive (borrowed until
        // submission) and in the layouts named, as the caller's transitions put them.
        unsafe { self.cmd_blit_whole(src.raw(), dst.raw(), src.extent(), src.extent()) };
    }

    /// Averages each 2×2 block of `src` (in `TransferSrc`) into one texel of `dst` (in
    /// `TransferDst`, half as wide and high), converting formats as [`blit_image`] does.
    ///
    /// A linear-filtered blit reads `src` at the image of each `dst` texel's centre, which at
    /// exactly 2:1 is the shared corner of a 2×2 block: the bilinear weights are a quarter
    /// each, so the result is the block's box average, exact up to the format's rounding. The
    /// device must offer `SAMPLED_IMAGE_FILTER_LINEAR` for `src`'s format.
    ///
    /// [`blit_image`]: Self::blit_image
    pub fn blit_halving(&mut self, src: &'a Image, dst: &'a Image) {
        assert_eq!(src.extent(), dst.extent().map(|v| 2 * v), "a halving blit's source is twice its target");
        // SAFETY: as in `blit_image`.
        unsafe { self.cmd_blit_whole(src.raw(), dst.raw(), src.extent(), dst.extent()) };
    }

    /// Records a blit of all of the single-layer colour image `src` (`TRANSFER_SRC_OPTIMAL`,
    /// `from` texels) onto all of `dst` (`TRANSFER_DST_OPTIMAL`, `to` texels): unfiltered
    /// where the sizes match, else linearly filtered.
    ///
    /// # Safety
    /// Outside a render pass; both images alive until the submission ends, in those layouts.
    unsafe fn cmd_blit_whole(&self, src: vk::Image, dst: vk::Image, from: [u32; 2], to: [u32; 2]) {
        let corners = |e: [u32; 2]| [vk::Offset3D::default(), vk::Offset3D { x: e[0] as i32, y: e[1] as i32, z: 1 }];
        let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
        let region = vk::ImageBlit::default()
            .src_subresource(layers)
            .src_offsets(corners(from))
            .dst_subresource(layers)
            .dst_offsets(corners(to));
        let filter = if from == to { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
        let (src_layout, dst_layout) = (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
        // SAFETY: the caller's contract.
        unsafe { self.device().cmd_blit_image(self.cmd, src, src_layout, dst, dst_layout, &[region], filter) };
    }

    /// Moves `image` from `from` to `to`, keeping its contents.
    pub fn transition(&mut self, image: &'a Image, from: ImageUse, to: ImageUse) {
        self.barrier_range(image.raw(), image.desc().full_range(), &[from], to, true);
    }

    /// Makes `image` ready for `to`, discarding its contents, after whatever of its
    /// `previous` uses happened (so the new use waits for the old ones: a target reused
    /// frame after frame, sometimes read back).
    pub fn discard_into(&mut self, image: &'a Image, previous: &[ImageUse], to: ImageUse) {
        self.barrier_range(image.raw(), image.desc().full_range(), previous, to, false);
    }

    /// A global memory barrier between two stage/access scopes.
    pub fn memory_barrier(
        &mut self,
        src: (vk::PipelineStageFlags2, vk::AccessFlags2),
        dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barrier = [vk::MemoryBarrier2::default()
            .src_stage_mask(src.0)
            .src_access_mask(src.1)
            .dst_stage_mask(dst.0)
            .dst_access_mask(dst.1)];
        // SAFETY: `cmd` is recording outside a render pass.
        unsafe {
            self.device().cmd_pipeline_barrier2(self.cmd, &vk::DependencyInfo::default().memory_barriers(&barrier))
        };
    }

    /// Dispatches `groups` workgroups of `pipeline` with `sets` bound as sets 0, 1, … and
    /// `push` as its push constants (from offset 0).
    ///
    /// # Panics
    /// If `sets` are not exactly the pipeline layout's sets, in order, or `push` does not fit
    /// its push-constant range.
    pub fn dispatch(
        &mut self,
        pipeline: &'a ComputePipeline,
        sets: &[&'a DescriptorSet],
        push: &[u8],
        groups: [u32; 3],
    ) {
        let layout = pipeline.layout();
        assert_eq!(sets.len() as u32, layout.set_count(), "a dispatch binds every set of its layout");
        for (i, set) in sets.iter().enumerate() {
            assert_eq!(layout.set_layout(i as u32), Some(set.layout()), "set {i} does not match the pipeline's layout");
        }
        let raws: Vec<_> = sets.iter().map(|s| s.raw()).collect();
        let d = self.device();
        // SAFETY: recording outside a render pass; the pipeline and sets are alive for 'a and
        // the sets match the layout (checked above).
        unsafe {
            d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw());
            if !raws.is_empty() {
                d.cmd_bind_descriptor_sets(self.cmd, vk::PipelineBindPoint::COMPUTE, layout.raw(), 0, &raws, &[]);
            }
        }
        match layout.push_range() {
            Some((stages, size)) => {
                assert!(
                    push.len() as u32 <= size && push.len().is_multiple_of(4),
                    "{} push-constant bytes for {size}",
                    push.len()
                );
                if !push.is_empty() {
                    // SAFETY: recording; the range was checked against the layout.
                    unsafe { d.cmd_push_constants(self.cmd, layout.raw(), stages, 0, push) };
                }
            }
            None => assert!(push.is_empty(), "the pipeline's layout has no push constants"),
        }
        // SAFETY: the state the pipeline reads is bound above.
        unsafe { d.cmd_dispatch(self.cmd, groups[0], groups[1], groups[2]) };
    }

    /// Copies level 0, layer 0 of `image` (in `TransferSrc`) into `buffer` at `row_pitch`
    /// bytes a row.
    ///
    /// # Panics
    /// If the buffer is too small or the pitch is not a whole number of texels.
    pub fn copy_image_to_buffer(&mut self, image: &'a Image, buffer: &'a Buffer, row_pitch: u64, texel_bytes: u64) {
        let [w, h] = image.extent();
        assert!(
            row_pitch.is_multiple_of(texel_bytes) && row_pitch >= u64::from(w) * texel_bytes,
            "bad row pitch {row_pitch}"
        );
        assert!(buffer.size() >= row_pitch * u64::from(h), "readback buffer too small for {w}x{h}");
        assert!(buffer.usage().contains(vk::BufferUsageFlags::TRANSFER_DST), "readback buffer lacks TRANSFER_DST");
        let region = [vk::BufferImageCopy::default()
            .buffer_row_length((row_pitch / texel_bytes) as u32)
            .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.desc().aspect()).layer_count(1))
            .image_extent(vk::Extent3D { width: w, height: h, depth: 1 })];
        // SAFETY: sizes checked above; the image is in TRANSFER_SRC_OPTIMAL (caller's
        // transition, checked by validation).
        unsafe {
            self.device().cmd_copy_image_to_buffer(
                self.cmd,
                image.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw(),
                &region,
            )
        };
    }

    /// Resets queries `first..first + count` of `pool` (before writing them again).
    pub fn reset_queries(&mut self, pool: &'a QueryPool, first: u32, count: u32) {
        assert!(first + count <= pool.count(), "queries {first}..{} of {}", first + count, pool.count());
        // SAFETY: in range; outside a render pass.
        unsafe { self.device().cmd_reset_query_pool(self.cmd, pool.raw(), first, count) };
    }

    /// Writes a timestamp into query `index` of `pool` once all earlier commands have reached
    /// `stage`.
    pub fn write_timestamp(&mut self, pool: &'a QueryPool, index: u32, stage: vk::PipelineStageFlags2) {
        assert!(index < pool.count(), "query {index} of {}", pool.count());
        // SAFETY: in range; the query was reset earlier in this or a previous submission.
        unsafe { self.device().cmd_write_timestamp2(self.cmd, stage, pool.raw(), index) };
    }

    /// Opens a dynamic-rendering pass; it ends when the returned [`RenderPass`] drops.
    ///
    /// # Panics
    /// If the attachments differ in extent or were not created as attachments.
    pub fn render_pass<'e>(&'e mut self, desc: &RenderPassDesc<'a, '_>) -> RenderPass<'e, 'a> {
        let extent = desc.colors.first().map(|c| c.image.extent()).or(desc.depth.as_ref().map(|d| d.image.extent()));
        let [w, h] = extent.expect("a render pass needs an attachment");
        let color_infos: Vec<_> = desc
            .colors
            .iter()
            .map(|c| {
                assert_eq!(c.image.extent(), [w, h], "attachments of `{}` differ in size", desc.label);
                assert!(
                    c.image.desc().usage.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT),
                    "not a colour attachment"
                );
                let info = vk::RenderingAttachmentInfo::default()
                    .image_view(c.image.view())
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(conv::load_op(c.clear.is_some()))
                    .store_op(conv::store_op(c.store))
                    .clear_value(vk::ClearValue {
                        color: vk::ClearColorValue { float32: c.clear.unwrap_or([0.0; 4]) },
                    });
                match c.resolve {
                    Some(r) => {
                        assert!(
                            c.image.desc().samples > 1 && r.desc().samples == 1,
                            "resolve from multisampled to single"
                        );
                        assert_eq!(r.extent(), [w, h], "resolve target of `{}` differs in size", desc.label);
                        // The average of the samples, written at the end of the pass (in the
                        // colour-attachment-output stage, as a colour write).
                        info.resolve_mode(vk::ResolveModeFlags::AVERAGE)
                            .resolve_image_view(r.view())
                            .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    }
                    None => info,
                }
            })
            .collect();
        let depth_info = desc.depth.as_ref().map(|d| {
            assert_eq!(d.image.extent(), [w, h], "attachments of `{}` differ in size", desc.label);
            assert!(
                d.image.desc().usage.contains(vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT),
                "not a depth attachment"
            );
            vk::RenderingAttachmentInfo::default()
                .image_view(d.image.attachment_view(d.layer))
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(conv::load_op(d.clear.is_some()))
                .store_op(conv::store_op(d.store))
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue { depth: d.clear.unwrap_or(0.0), stencil: 0 },
                })
        });
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width: w, height: h } };
        let mut info = vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&color_infos);
        if let Some(d) = &depth_info {
            info = info.depth_attachment(d);
        }
        // lamina's convention: +Y up on screen, as in the lecture's OpenGL, through a
        // negative-height viewport (core since Vulkan 1.1); counter-clockwise front faces stay.
        let viewport =
            vk::Viewport { x: 0.0, y: h as f32, width: w as f32, height: -(h as f32), min_depth: 0.0, max_depth: 1.0 };
        self.ctx.begin_label(self.cmd, desc.label);
        // SAFETY: `cmd` is recording; the attachments are alive (borrowed for 'a) and in
        // attachment layouts (the caller's transitions, checked by validation).
        unsafe {
            let d = self.device();
            d.cmd_begin_rendering(self.cmd, &info);
            d.cmd_set_viewport(self.cmd, 0, &[viewport]);
            d.cmd_set_scissor(self.cmd, 0, &[area]);
            d.cmd_set_front_face(self.cmd, vk::FrontFace::COUNTER_CLOCKWISE);
        }
        RenderPass {
            enc: self,
            pipeline: None,
            sets: Vec::new(),
            streams: Vec::new(),
            index: None,
            sets_checked: false,
            checked: None,
        }
    }
}

/// One colour attachment of a render pass.
pub(crate) struct ColorAttachment<'a> {
    /// The image (in `ColorTarget`).
    pub image: &'a Image,
    /// Clear to this first, or keep what is there.
    pub clear: Option<[f32; 4]>,
    /// Keep the result after the pass.
    pub store: bool,
    /// A multisampled image's single-sample resolve target (in `ColorTarget`), which gets
    /// the average of each pixel's samples.
    pub resolve: Option<&'a Image>,
}

/// The depth attachment of a render pass.
pub(crate) struct DepthAttachment<'a> {
    /// The image (in `DepthTarget`).
    pub image: &'a Image,
    /// The array layer rendered (a cascade, a cube face; 0 for a plain image).
    pub layer: u32,
    /// Clear to this first (reversed Z: 0 is infinitely far), or keep what is there.
    pub clear: Option<f32>,
    /// Keep the result after the pass (only when something reads it later).
    pub store: bool,
}

/// What a render pass draws into.
pub(crate) struct RenderPassDesc<'a, 'd> {
    /// Debug label (shown by RenderDoc and in validation messages).
    pub label: &'d str,
    /// Colour attachments in location order.
    pub colors: &'d [ColorAttachment<'a>],
    /// The depth attachment.
    pub depth: Option<DepthAttachment<'a>>,
}

/// Records draws inside a render pass; see the module docs for what it checks.
pub(crate) struct RenderPass<'e, 'a> {
    enc: &'e mut Encoder<'a>,
    pipeline: Option<&'a Pipeline>,
    /// Bound sets' layouts by set number.
    sets: Vec<Option<vk::DescriptorSetLayout>>,
    /// Vertex buffer sizes by binding (stream location).
    streams: Vec<Option<u64>>,
    index: Option<&'a IndexBuffer>,
    /// Whether the bound sets were checked against the pipeline since the last pipeline or
    /// set bind.
    sets_checked: bool,
    /// The largest vertex index the bound streams were last checked for and the instances
    /// their instance-rate streams hold (cleared by a pipeline or buffer bind): a run of
    /// draws with unchanged bindings is checked once, and a draw after a material's set bind
    /// re-checks only the sets.
    checked: Option<(u64, u64)>,
}

impl Drop for RenderPass<'_, '_> {
    fn drop(&mut self) {
        // SAFETY: matches cmd_begin_rendering in `Encoder::render_pass`.
        unsafe { self.enc.device().cmd_end_rendering(self.enc.cmd) };
        self.enc.ctx.end_label(self.enc.cmd);
    }
}

impl<'a> RenderPass<'_, 'a> {
    /// Binds `pipeline`; descriptor sets bound before stay bound where layouts agree.
    pub fn set_pipeline(&mut self, pipeline: &'a Pipeline) {
        // SAFETY: recording inside a render pass; the pipeline is alive for 'a.
        unsafe { self.enc.device().cmd_bind_pipeline(self.enc.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw()) };
        self.pipeline = Some(pipeline);
        self.sets_checked = false;
        self.checked = None;
    }

    /// Binds `set` as set number `index` of the bound pipeline's layout.
    ///
    /// # Panics
    /// Without a bound pipeline, or if the set's layout is not the one the pipeline declares.
    pub fn bind_set(&mut self, index: u32, set: &'a DescriptorSet) {
        self.bind_sets(index, &[set]);
    }

    /// Binds `sets` as set numbers `first`, `first + 1`, … of the bound pipeline's layout, in
    /// one command.
    ///
    /// # Panics
    /// Without a bound pipeline, or if a set's layout is not the one the pipeline declares.
    pub fn bind_sets(&mut self, first: u32, sets: &[&'a DescriptorSet]) {
        let p = self.pipeline.expect("bind a pipeline before its descriptor sets");
        let layout = p.layout();
        let mut raws = [vk::DescriptorSet::null(); 4];
        assert!(sets.len() <= raws.len(), "at most {} sets at once", raws.len());
        for (k, set) in sets.iter().enumerate() {
            let index = first + k as u32;
            assert_eq!(
                layout.set_layout(index),
                Some(set.layout()),
                "set {index} does not match the pipeline's layout"
            );
            raws[k] = set.raw();
            let i = index as usize;
            if self.sets.len() <= i {
                self.sets.resize(i + 1, None);
            }
            self.sets[i] = Some(set.layout());
        }
        // SAFETY: the sets are complete (sets are written at creation) and alive for 'a;
        // their layouts match sets `first..` of the pipeline layout.
        unsafe {
            self.enc.device().cmd_bind_descriptor_sets(
                self.enc.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw(),
                first,
                &raws[..sets.len()],
                &[],
            )
        };
        self.sets_checked = false;
    }

    /// Binds `buffers` as the vertex streams at `first`, `first + 1`, … in one command.
    pub fn bind_vertex_buffers(&mut self, first: u32, buffers: &[&'a Buffer]) {
        let mut raws = [vk::Buffer::null(); 8];
        assert!(buffers.len() <= raws.len(), "at most {} streams at once", raws.len());
        for (i, b) in buffers.iter().enumerate() {
            assert!(b.usage().contains(vk::BufferUsageFlags::VERTEX_BUFFER), "not a vertex buffer");
            raws[i] = b.raw();
            let loc = first as usize + i;
            if self.streams.len() <= loc {
                self.streams.resize(loc + 1, None);
            }
            self.streams[loc] = Some(b.size());
        }
        let n = buffers.len();
        // SAFETY: the buffers are alive for 'a and vertex buffers.
        unsafe { self.enc.device().cmd_bind_vertex_buffers(self.enc.cmd, first, &raws[..n], &[0; 8][..n]) };
        self.checked = None;
    }

    /// Binds `indices` for indexed draws.
    pub fn bind_index_buffer(&mut self, indices: &'a IndexBuffer) {
        // SAFETY: the buffer is alive for 'a and holds u32 indices.
        unsafe {
            self.enc.device().cmd_bind_index_buffer(self.enc.cmd, indices.buffer.raw(), 0, vk::IndexType::UINT32)
        };
        self.index = Some(indices);
        self.checked = None;
    }

    /// Sets the bound pipeline's push constants (from offset 0).
    ///
    /// # Panics
    /// Without a bound pipeline, or if its layout has no push-constant range that holds
    /// `bytes`.
    pub fn push_constants(&mut self, bytes: &[u8]) {
        let p = self.pipeline.expect("bind a pipeline before its push constants");
        let (stages, size) = p.layout().push_range().expect("the pipeline's layout has no push constants");
        assert!(
            bytes.len() as u32 <= size && bytes.len().is_multiple_of(4),
            "{} push-constant bytes for a range of {size}",
            bytes.len()
        );
        // SAFETY: recording; the range was checked against the layout.
        unsafe { self.enc.device().cmd_push_constants(self.enc.cmd, p.layout().raw(), stages, 0, bytes) };
    }

    /// Sets which winding is the front face (mirrored transforms flip it).
    pub fn set_front_face(&mut self, face: vk::FrontFace) {
        // SAFETY: front face is dynamic state in every lamina pipeline.
        unsafe { self.enc.device().cmd_set_front_face(self.enc.cmd, face) };
    }

    /// Checks the bound state against the pipeline for a draw reading vertices
    /// `0..=max_vertex` and instances `instances`.
    fn check_draw(&mut self, max_vertex: u64, instances: &std::ops::Range<u32>) {
        let p = self.pipeline.expect("draw without a pipeline");
        if !self.sets_checked {
            for i in 0..p.layout().set_count() {
                let bound = self.sets.get(i as usize).copied().flatten();
                assert_eq!(bound, p.layout().set_layout(i), "draw with set {i} unbound or of another layout");
            }
            self.sets_checked = true;
        }
        if self.checked.is_none_or(|(m, _)| m < max_vertex) {
            // Instances the instance-rate streams hold: the cap on every draw until a bind.
            let mut instance_cap = u64::MAX;
            for s in p.streams() {
                let size = self.streams.get(s.binding as usize).copied().flatten();
                let size = size.unwrap_or_else(|| panic!("draw without vertex stream {}", s.binding));
                if s.rate == vk::VertexInputRate::INSTANCE {
                    instance_cap = instance_cap.min(size / u64::from(s.stride));
                } else {
                    assert!(
                        (max_vertex + 1) * u64::from(s.stride) <= size,
                        "stream {} holds fewer than {} vertices",
                        s.binding,
                        max_vertex + 1
                    );
                }
            }
            self.checked = Some((max_vertex, instance_cap));
        }
        let cap = self.checked.map_or(0, |(_, c)| c);
        assert!(u64::from(instances.end) <= cap, "instances {instances:?}: the instance streams hold {cap}");
    }

    /// Draws `vertices` non-indexed vertices, instances `instances`.
    pub fn draw(&mut self, vertices: u32, instances: std::ops::Range<u32>) {
        if vertices == 0 || instances.is_empty() {
            return;
        }
        self.check_draw(u64::from(vertices) - 1, &instances);
        // SAFETY: state checked above.
        unsafe { self.enc.device().cmd_draw(self.enc.cmd, vertices, instances.len() as u32, 0, instances.start) };
    }

    /// Draws part `part` of the bound index buffer (one mesh of its pool), instances
    /// `instances`.
    pub fn draw_indexed(&mut self, part: usize, instances: std::ops::Range<u32>) {
        let ib = self.index.expect("indexed draw without an index buffer");
        let p = *ib.parts().get(part).unwrap_or_else(|| panic!("index part {part} of {}", ib.parts().len()));
        if p.count == 0 || instances.is_empty() {
            return;
        }
        self.check_draw(u64::from(p.max_vertex), &instances);
        // SAFETY: state checked above; the part lies inside the buffer and, offset by its
        // base vertex, reads no vertex past `max_vertex`.
        unsafe {
            self.enc.device().cmd_draw_indexed(
                self.enc.cmd,
                p.count,
                instances.len() as u32,
                p.first,
                p.base_vertex,
                instances.start,
            )
        };
    }
}
