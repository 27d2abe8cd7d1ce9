//! The offscreen target: an sRGB colour image (what PNGs show), a float colour image (exact
//! linear values, for non-finite counting and EXR), and a reversed-Z depth image; plus the
//! readback that copies both colour images to host memory.

use ash::vk;

use crate::error::Result;
use crate::vk::Context;
use crate::vk::command::Transition;
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc};

/// Format of the image written to PNG: the hardware encodes linear → sRGB on store.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// Format of the linear float copy.
pub const LINEAR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Depth format; cleared to 0 and tested with GREATER (reversed Z).
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The three attachments of an offscreen render.
pub struct OffscreenTarget {
    /// sRGB colour.
    pub color: Image,
    /// Linear float colour.
    pub linear: Image,
    /// Depth.
    pub depth: Image,
    /// Size.
    pub extent: [u32; 2],
}

impl OffscreenTarget {
    /// Creates the attachments at `extent`.
    pub fn new(ctx: &Context, extent: [u32; 2]) -> Result<Self> {
        let attach = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = ctx.create_image("offscreen color (sRGB)", &ImageDesc::new_2d(COLOR_FORMAT, extent, attach))?;
        let linear =
            match ctx.create_image("offscreen color (linear f32)", &ImageDesc::new_2d(LINEAR_FORMAT, extent, attach)) {
                Ok(i) => i,
                Err(e) => {
                    ctx.destroy_image(color);
                    return Err(e);
                }
            };
        let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        match ctx.create_image("offscreen depth", &ImageDesc::new_2d(DEPTH_FORMAT, extent, depth_usage)) {
            Ok(depth) => Ok(Self { color, linear, depth, extent }),
            Err(e) => {
                ctx.destroy_image(color);
                ctx.destroy_image(linear);
                Err(e)
            }
        }
    }

    /// Records the transitions into attachment layouts (contents discarded).
    pub fn begin(&self, ctx: &Context, cmd: vk::CommandBuffer) {
        let to_color = Transition {
            old: vk::ImageLayout::UNDEFINED,
            new: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            src_stage: vk::PipelineStageFlags2::COPY | vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            src_access: vk::AccessFlags2::NONE,
            dst_stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            dst_access: vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
        };
        ctx.cmd_transition(cmd, self.color.raw, self.color.full_range(), to_color);
        ctx.cmd_transition(cmd, self.linear.raw, self.linear.full_range(), to_color);
        let depth_stages = vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS;
        ctx.cmd_transition(
            cmd,
            self.depth.raw,
            self.depth.full_range(),
            Transition {
                old: vk::ImageLayout::UNDEFINED,
                new: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
                src_stage: depth_stages,
                src_access: vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
                dst_stage: depth_stages,
                dst_access: vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
                    | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ,
            },
        );
    }

    /// The dynamic-rendering info clearing colour to `clear` and depth to 0 (reversed Z).
    pub fn attachments(
        &self,
        clear: [f32; 4],
    ) -> ([vk::RenderingAttachmentInfo<'static>; 2], vk::RenderingAttachmentInfo<'static>) {
        let color = |view| {
            vk::RenderingAttachmentInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: clear } })
        };
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
        ([color(self.color.view), color(self.linear.view)], depth)
    }

    /// Destroys the attachments.
    pub fn destroy(self, ctx: &Context) {
        ctx.destroy_image(self.color);
        ctx.destroy_image(self.linear);
        ctx.destroy_image(self.depth);
    }
}

/// Host-visible copies of both colour attachments, with their row pitches.
pub struct Readback {
    color: Buffer,
    linear: Buffer,
    color_pitch: u64,
    linear_pitch: u64,
    extent: [u32; 2],
}

/// Rounds `row_bytes` up to a multiple of both the device's optimal copy pitch alignment and
/// the texel size (so it can be expressed as `bufferRowLength` in texels).
fn pitch(row_bytes: u64, texel: u64, align: u64) -> u64 {
    let gcd = |mut a: u64, mut b: u64| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    let lcm = align / gcd(align, texel) * texel;
    row_bytes.div_ceil(lcm) * lcm
}

impl Readback {
    /// Buffers for a target of `extent`.
    pub fn new(ctx: &Context, extent: [u32; 2]) -> Result<Self> {
        let align = ctx.info().optimal_row_pitch_alignment;
        let [w, h] = extent.map(u64::from);
        let color_pitch = pitch(w * 4, 4, align);
        let linear_pitch = pitch(w * 16, 16, align);
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let color = ctx.create_buffer("readback color", &BufferDesc::gpu_to_cpu(color_pitch * h, usage))?;
        match ctx.create_buffer("readback linear", &BufferDesc::gpu_to_cpu(linear_pitch * h, usage)) {
            Ok(linear) => Ok(Self { color, linear, color_pitch, linear_pitch, extent }),
            Err(e) => {
                ctx.destroy_buffer(color);
                Err(e)
            }
        }
    }

    /// Records: attachments → TRANSFER_SRC, copy both images, make the writes host-visible.
    pub fn record(&self, ctx: &Context, cmd: vk::CommandBuffer, target: &OffscreenTarget) {
        let to_src = Transition {
            old: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            new: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            src_stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            src_access: vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            dst_stage: vk::PipelineStageFlags2::COPY,
            dst_access: vk::AccessFlags2::TRANSFER_READ,
        };
        let [w, h] = self.extent;
        for (image, buffer, pitch, texel) in
            [(&target.color, &self.color, self.color_pitch, 4), (&target.linear, &self.linear, self.linear_pitch, 16)]
        {
            ctx.cmd_transition(cmd, image.raw, image.full_range(), to_src);
            let region = [vk::BufferImageCopy::default()
                .buffer_row_length((pitch / texel) as u32)
                .image_subresource(
                    vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                )
                .image_extent(vk::Extent3D { width: w, height: h, depth: 1 })];
            // SAFETY: image in TRANSFER_SRC_OPTIMAL; the buffer holds `pitch * h` bytes.
            unsafe {
                ctx.device.cmd_copy_image_to_buffer(
                    cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.raw,
                    &region,
                )
            };
        }
        let host = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        // SAFETY: `cmd` is recording.
        unsafe { ctx.device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&host)) };
    }

    /// The tightly packed sRGB RGBA8 pixels and linear RGBA f32 pixels, stepping each buffer
    /// by its real row pitch.
    pub fn read(&self) -> Result<(Vec<u8>, Vec<f32>)> {
        let [w, h] = self.extent.map(|v| v as usize);
        let not_mapped = || crate::Error::invalid("readback", "buffer is not host-visible");
        let c = self.color.mapped().ok_or_else(not_mapped)?;
        let l = self.linear.mapped().ok_or_else(not_mapped)?;
        let mut rgba8 = Vec::with_capacity(w * h * 4);
        let mut linear = Vec::with_capacity(w * h * 4);
        for y in 0..h {
            let row = y * self.color_pitch as usize;
            rgba8.extend_from_slice(&c[row..row + w * 4]);
            let row = y * self.linear_pitch as usize;
            linear.extend(l[row..row + w * 16].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
        }
        Ok((rgba8, linear))
    }

    /// Frees the buffers.
    pub fn destroy(self, ctx: &Context) {
        ctx.destroy_buffer(self.color);
        ctx.destroy_buffer(self.linear);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn pitch_is_aligned_and_covers_the_row() {
        assert_eq!(super::pitch(100 * 4, 4, 1), 400);
        assert_eq!(super::pitch(100 * 4, 4, 256), 512);
        assert_eq!(super::pitch(3 * 16, 16, 24), 48);
        assert_eq!(super::pitch(100 * 16, 16, 24), 1632);
    }
}
