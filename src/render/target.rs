//! The offscreen target: an sRGB colour image (what PNGs show), a float colour image (exact
//! linear values, for non-finite counting and EXR — written only by the frame that is read
//! back), and a reversed-Z depth image that is never stored; plus the readback that copies
//! both colour images to host memory. With MSAA the pass draws into multisampled colour
//! images (transient: never stored) and depth, and resolves (averages) the colour samples
//! into the two single-sample images at the end of the pass, so everything after the pass —
//! readback, EXR, the blit to a window — is the same at every sample count.

use ash::vk;

use crate::error::Result;
use crate::vk::Context;
use crate::vk::command::{ColorAttachment, DepthAttachment, Encoder, RenderPassDesc};
use crate::vk::conv::ImageUse;
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc};

/// Format of the image written to PNG: the hardware encodes linear → sRGB on store.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// Format of the linear float copy.
pub const LINEAR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Depth format; cleared to 0 and tested with GREATER (reversed Z).
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// What a frame writes: the sRGB colour target alone (timed frames), or also the float copy
/// (the frame that is read back); and whether the test hook that writes NaN is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Outputs {
    /// The linear float copy is written too.
    pub linear: bool,
    /// `RenderOptions::debug_inject_nan`: fragments of the 4 leftmost pixel columns write NaN.
    pub inject_nan: bool,
    /// `RenderOptions::debug_parallax_uv`: the colour is the parallax hit (uv, depth).
    pub parallax_uv: bool,
    /// `RenderOptions::debug_shading_normal`: the colour is the shading normal.
    pub shading_normal: bool,
    /// Samples per pixel (`RenderOptions::msaa`): 1, or a count the device offers.
    pub samples: u32,
}

impl Outputs {
    /// The colour attachment formats, in location order.
    pub fn formats(self) -> &'static [vk::Format] {
        if self.linear { &[COLOR_FORMAT, LINEAR_FORMAT] } else { &[COLOR_FORMAT] }
    }

    /// The `LINEAR_OUTPUT`, `DEBUG_INJECT_NAN` (`output.glsl`), `DEBUG_PARALLAX_UV`,
    /// `DEBUG_SHADING_NORMAL` and `ALPHA_TO_COVERAGE` (`main.frag`: multisampled, masked
    /// materials turn their alpha test into coverage instead of discarding) defines.
    pub fn defines(self) -> [(String, String); 5] {
        [
            ("LINEAR_OUTPUT".into(), (self.linear as u8).to_string()),
            ("DEBUG_INJECT_NAN".into(), (self.inject_nan as u8).to_string()),
            ("DEBUG_PARALLAX_UV".into(), (self.parallax_uv as u8).to_string()),
            ("DEBUG_SHADING_NORMAL".into(), (self.shading_normal as u8).to_string()),
            ("ALPHA_TO_COVERAGE".into(), ((self.samples > 1) as u8).to_string()),
        ]
    }
}

/// The attachments of an offscreen render.
pub(crate) struct OffscreenTarget {
    color: Image,
    linear: Image,
    depth: Image,
    /// With MSAA: the multisampled sRGB and float images the pass draws into, resolved into
    /// `color` and `linear`.
    multisampled: Option<(Image, Image)>,
}

impl OffscreenTarget {
    /// Creates the attachments at `extent` with `samples` samples per pixel.
    pub fn new(ctx: &Context, extent: [u32; 2], samples: u32) -> Result<Self> {
        let attach = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let color = ctx.create_image("offscreen color (sRGB)", &ImageDesc::new_2d(COLOR_FORMAT, extent, attach))?;
        let linear =
            ctx.create_image("offscreen color (linear f32)", &ImageDesc::new_2d(LINEAR_FORMAT, extent, attach))?;
        let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        let depth_desc = ImageDesc::new_2d(DEPTH_FORMAT, extent, depth_usage).samples(samples);
        let depth = ctx.create_image("offscreen depth", &depth_desc)?;
        let multisampled = if samples > 1 {
            let transient = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT;
            let ms =
                |name, format| ctx.create_image(name, &ImageDesc::new_2d(format, extent, transient).samples(samples));
            Some((
                ms("offscreen color (sRGB, multisampled)", COLOR_FORMAT)?,
                ms("offscreen color (linear f32, multisampled)", LINEAR_FORMAT)?,
            ))
        } else {
            None
        };
        Ok(Self { color, linear, depth, multisampled })
    }

    /// Size in pixels.
    pub fn extent(&self) -> [u32; 2] {
        self.color.extent()
    }

    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.depth.desc().samples
    }

    /// The sRGB colour attachment (what is read back, or blitted to a window).
    pub fn color(&self) -> &Image {
        &self.color
    }

    /// Records the transitions into attachment layouts of what `outputs` writes, discarding
    /// the contents — after the previous frame's attachment writes and, when it was read
    /// back, its copies.
    pub fn begin<'a>(&'a self, enc: &mut Encoder<'a>, outputs: Outputs) {
        let previous = [ImageUse::ColorTarget, ImageUse::TransferSrc];
        enc.discard_into(&self.color, &previous, ImageUse::ColorTarget);
        if outputs.linear {
            enc.discard_into(&self.linear, &previous, ImageUse::ColorTarget);
        }
        if let Some((color, linear)) = &self.multisampled {
            enc.discard_into(color, &[ImageUse::ColorTarget], ImageUse::ColorTarget);
            if outputs.linear {
                enc.discard_into(linear, &[ImageUse::ColorTarget], ImageUse::ColorTarget);
            }
        }
        enc.discard_into(&self.depth, &[ImageUse::DepthTarget], ImageUse::DepthTarget);
    }

    /// The render pass writing `outputs`: colour cleared to `clear`, depth to 0 (reversed Z)
    /// and not stored (nothing reads it after the pass); multisampled colour is resolved and
    /// not stored either.
    pub fn pass<'a, 'd>(
        &'a self,
        outputs: Outputs,
        clear: [f32; 4],
        colors: &'d mut Vec<ColorAttachment<'a>>,
    ) -> RenderPassDesc<'a, 'd> {
        colors.clear();
        let attach = |single: &'a Image, multi: Option<&'a Image>| match multi {
            Some(ms) => ColorAttachment { image: ms, clear: Some(clear), store: false, resolve: Some(single) },
            None => ColorAttachment { image: single, clear: Some(clear), store: true, resolve: None },
        };
        let ms = self.multisampled.as_ref();
        colors.push(attach(&self.color, ms.map(|m| &m.0)));
        if outputs.linear {
            colors.push(attach(&self.linear, ms.map(|m| &m.1)));
        }
        RenderPassDesc {
            label: "main pass",
            colors,
            depth: Some(DepthAttachment { image: &self.depth, layer: 0, clear: Some(0.0), store: false }),
        }
    }
}

/// Host-visible copies of both colour attachments, with their row pitches.
pub(crate) struct Readback {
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
        let linear = ctx.create_buffer("readback linear", &BufferDesc::gpu_to_cpu(linear_pitch * h, usage))?;
        Ok(Self { color, linear, color_pitch, linear_pitch, extent })
    }

    /// The target size these buffers hold.
    pub fn extent(&self) -> [u32; 2] {
        self.extent
    }

    /// Records: attachments → transfer source, copy both images, make the writes
    /// host-visible.
    pub fn record<'a>(&'a self, enc: &mut Encoder<'a>, target: &'a OffscreenTarget) {
        for (image, buffer, pitch, texel) in
            [(&target.color, &self.color, self.color_pitch, 4), (&target.linear, &self.linear, self.linear_pitch, 16)]
        {
            enc.transition(image, ImageUse::ColorTarget, ImageUse::TransferSrc);
            enc.copy_image_to_buffer(image, buffer, pitch, texel);
        }
        enc.memory_barrier(
            (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_WRITE),
            (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
        );
    }

    /// The tightly packed sRGB RGBA8 pixels and linear RGBA f32 pixels, stepping each buffer
    /// by its real row pitch (after the submission that recorded the copies finished).
    pub fn read(&self) -> Result<(Vec<u8>, Vec<f32>)> {
        let [w, h] = self.extent.map(|v| v as usize);
        let mut rgba8 = vec![0u8; w * h * 4];
        let mut row = vec![0u8; w * 16];
        let mut linear = Vec::with_capacity(w * h * 4);
        for y in 0..h {
            self.color.read(y * self.color_pitch as usize, &mut rgba8[y * w * 4..(y + 1) * w * 4])?;
            self.linear.read(y * self.linear_pitch as usize, &mut row)?;
            linear.extend(row.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
        }
        Ok((rgba8, linear))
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
