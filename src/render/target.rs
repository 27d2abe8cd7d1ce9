//! The offscreen target: an sRGB colour image (what PNGs show), a second colour image written
//! only by the frame that is read back (`Aux`: a one-byte non-finite flag a pixel, or the
//! exact linear float copy for EXR and tests), and a reversed-Z depth image that is never
//! stored; plus the readback that copies both colour images to host memory. With MSAA the
//! pass draws into multisampled colour images (transient: never stored) and depth, and
//! resolves (averages) the colour samples into the single-sample images at the end of the
//! pass, so everything after the pass — readback, EXR, the blit to a window — is the same at
//! every sample count. The multisampled colour is linear float ([`drawn_color_format`]):
//! its samples are averaged in linear light, unclamped, and rounded to 8-bit sRGB once, by a
//! blit after the pass, as a supersampled reference averages its samples. (Stored as sRGB8,
//! every sample was rounded before the average and the average again: on `specular` with
//! every sample shaded that alone was a FLIP of 0.003 against truth, three times the rest of
//! the error.)
//!
//! Supersampled (`RenderOptions::supersample`: 2 or 4), the pass draws at that many times the
//! size across and down, into linear float (what the multisampled colour resolves into), and
//! blits that halve the image — exact 2×2 box filters — bring it down to the final size before
//! the one rounding. The second output is halved the same way: the float copy stays the exact
//! average of the colour's, and a flag averaged from a flagged pixel stays non-zero.

use ash::vk;

use crate::error::Result;
use crate::vk::command::{ColorAttachment, DepthAttachment, Encoder, RenderPassDesc};
use crate::vk::conv::ImageUse;
use crate::vk::memory::{Buffer, BufferDesc, Image, ImageDesc};
use crate::vk::{Context, DeviceInfo};

/// Format of the image written to PNG: the hardware encodes linear → sRGB on store.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

/// The format a pass draws its colour in with `samples` a pixel at `scale` times the size:
/// the sRGB8 image itself at one sample unscaled; else linear float, whose samples or drawn
/// pixels are averaged before the one rounding — multisampled, the device's
/// [`DeviceInfo::resolve_format`], supersampled its [`DeviceInfo::supersample_format`]
/// (what its halving blits filter).
pub(crate) fn drawn_color_format(info: &DeviceInfo, samples: u32, scale: u32) -> vk::Format {
    match (samples, scale) {
        (1, 1) => COLOR_FORMAT,
        (_, 1) => info.resolve_format,
        _ => info.supersample_format,
    }
}
/// Format of the linear float copy.
pub const LINEAR_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// Format of the non-finite flag: 1 where the shader's output had a NaN or infinity. A
/// resolve averages it, which leaves any flagged sample's pixel non-zero.
pub const FLAG_FORMAT: vk::Format = vk::Format::R8_UNORM;
/// Depth format; cleared to 0 and tested with GREATER (reversed Z).
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The second colour output (location 1) of a frame.
///
/// Timed and presented frames write none: an engine's frame writes one colour target. The
/// frame that is read back writes the flag, 1 byte a pixel, enough to count the non-finite
/// pixels every render reports; the float copy (16 bytes a pixel, and a readback of them)
/// only where the caller reads the linear values (`RenderOptions::float_output`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Aux {
    /// The colour target alone.
    #[default]
    None,
    /// The non-finite flag (`FLAG_FORMAT`).
    Flag,
    /// The exact float copy (`LINEAR_FORMAT`).
    Linear,
}

impl Aux {
    /// The attachment's format, if there is one.
    fn format(self) -> Option<vk::Format> {
        match self {
            Aux::None => None,
            Aux::Flag => Some(FLAG_FORMAT),
            Aux::Linear => Some(LINEAR_FORMAT),
        }
    }

    /// Bytes a texel.
    fn texel_bytes(self) -> u64 {
        match self {
            Aux::None => 0,
            Aux::Flag => 1,
            Aux::Linear => 16,
        }
    }
}

/// What a frame writes: the sRGB colour target alone (timed frames), or also a second output
/// (the frame that is read back); and whether the test hooks are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Outputs {
    /// The second colour output.
    pub aux: Aux,
    /// `RenderOptions::debug_inject_nan`: fragments of the 4 leftmost pixel columns write NaN.
    pub inject_nan: bool,
    /// `RenderOptions::debug_parallax_uv`: the colour is the parallax hit (uv, depth).
    pub parallax_uv: bool,
    /// `RenderOptions::debug_shading_normal`: the colour is the shading normal.
    pub shading_normal: bool,
    /// Samples per pixel (`RenderOptions::msaa`): 1, or a count the device offers.
    pub samples: u32,
    /// `RenderOptions::sample_shading`: with `samples` > 1, the fragment shader runs per
    /// sample.
    pub sample_shading: bool,
    /// `RenderOptions::supersample`: drawn at this many times the size across and down.
    pub supersample: u32,
}

impl Outputs {
    /// The colour target alone, no test hook: what a presented frame writes.
    pub fn color_only(samples: u32) -> Self {
        Self {
            aux: Aux::None,
            inject_nan: false,
            parallax_uv: false,
            shading_normal: false,
            samples,
            sample_shading: false,
            supersample: 1,
        }
    }

    /// Whether each fragment shader invocation is one sample (multisampled, sample shading).
    pub fn per_sample(self) -> bool {
        self.sample_shading && self.samples > 1
    }

    /// The colour attachment formats, in location order ([`drawn_color_format`]).
    pub fn formats(self, info: &DeviceInfo) -> Vec<vk::Format> {
        std::iter::once(drawn_color_format(info, self.samples, self.supersample)).chain(self.aux.format()).collect()
    }

    /// The `AUX_OUTPUT`, `DEBUG_INJECT_NAN` (`output.glsl`), `DEBUG_PARALLAX_UV`,
    /// `DEBUG_SHADING_NORMAL` and `ALPHA_TO_COVERAGE` (`main.frag`: multisampled, masked
    /// materials turn their alpha test into coverage instead of discarding; not per sample,
    /// where each sample's invocation tests its own alpha, as a supersampled image does)
    /// and `PER_SAMPLE` (`bindings.glsl`: inputs read at each sample; with it
    /// `SAMPLE_FOOTPRINT` and `SAMPLE_LOD_BIAS`, a sample's share of the pixel across and the
    /// level of detail that takes off every map, and `SAMPLE_EDGE_FOOTPRINT`, its share of the
    /// pixel's width along one axis) defines.
    pub fn defines(self) -> Vec<(String, String)> {
        let mut d = vec![
            ("AUX_OUTPUT".into(), (self.aux as u8).to_string()),
            // The columns of drawn pixels that are 4 of the image's.
            ("DEBUG_INJECT_NAN".into(), (u32::from(self.inject_nan) * 4 * self.supersample).to_string()),
            ("DEBUG_PARALLAX_UV".into(), (self.parallax_uv as u8).to_string()),
            ("DEBUG_SHADING_NORMAL".into(), (self.shading_normal as u8).to_string()),
            ("ALPHA_TO_COVERAGE".into(), ((self.samples > 1 && !self.per_sample()) as u8).to_string()),
            ("PER_SAMPLE".into(), (self.per_sample() as u8).to_string()),
        ];
        if self.per_sample() {
            // A sample's share of the pixel across, and the level of detail that takes off.
            let n = f64::from(self.samples);
            d.push(("SAMPLE_FOOTPRINT".into(), format!("{:.8}", 1.0 / n.sqrt())));
            // Across one axis, a sample's share of the pixel's width: Vulkan's standard
            // sample locations put n samples at n distinct columns and n distinct rows, 1/n
            // apart (`glsl/surface.glsl`'s texel edges).
            d.push(("SAMPLE_EDGE_FOOTPRINT".into(), format!("{:.8}", 1.0 / n)));
            d.push(("SAMPLE_LOD_BIAS".into(), format!("{:.8}", -0.5 * n.log2())));
        }
        d
    }
}

/// A colour image and what the pass draws into to make it: with MSAA a multisampled image,
/// resolved into it — or into `resolved`, which blits after the pass convert into `single`;
/// supersampled, `resolved` at the drawn size, halved by blits down to `single`'s.
struct Attachment {
    single: Image,
    multi: Option<Image>,
    /// The single-sample image in the multisampled image's format at the drawn size, where
    /// that is not `single` (the sRGB colour's [`drawn_color_format`], or any supersampled
    /// attachment).
    resolved: Option<Image>,
    /// Supersampled by 4 or more: the images between `resolved` and `single`, each half the
    /// size of the one before, in `resolved`'s format.
    halves: Vec<Image>,
}

impl Attachment {
    /// `samples` per pixel at `scale` times `extent` across and down, drawn (with more than
    /// one sample, or supersampled) and resolved in `multi_format`, and held in `format` at
    /// `extent`.
    fn new(
        ctx: &Context,
        name: &str,
        (format, multi_format): (vk::Format, vk::Format),
        extent: [u32; 2],
        (samples, scale): (u32, u32),
    ) -> Result<Self> {
        use vk::ImageUsageFlags as U;
        let drawn = extent.map(|v| v * scale);
        let converted = (samples > 1 && multi_format != format) || scale > 1;
        // Attachment usage even where a blit writes it: after the pass it is left as an
        // attachment the pass wrote would be.
        let usage = U::COLOR_ATTACHMENT | U::TRANSFER_SRC | if converted { U::TRANSFER_DST } else { U::empty() };
        let single = ctx.create_image(name, &ImageDesc::new_2d(format, extent, usage))?;
        let resolved = if converted {
            let desc = ImageDesc::new_2d(multi_format, drawn, U::COLOR_ATTACHMENT | U::TRANSFER_SRC);
            Some(ctx.create_image(&format!("{name}, resolved"), &desc)?)
        } else {
            None
        };
        let mut halves = Vec::new();
        let mut factor = scale / 2;
        while factor > 1 {
            let desc = ImageDesc::new_2d(multi_format, extent.map(|v| v * factor), U::TRANSFER_SRC | U::TRANSFER_DST);
            halves.push(ctx.create_image(&format!("{name}, at {factor}x"), &desc)?);
            factor /= 2;
        }
        let multi = if samples > 1 {
            let desc = ImageDesc::new_2d(multi_format, drawn, U::COLOR_ATTACHMENT | U::TRANSIENT_ATTACHMENT);
            Some(ctx.create_image(&format!("{name}, multisampled"), &desc.samples(samples))?)
        } else {
            None
        };
        Ok(Self { single, multi, resolved, halves })
    }

    /// The single-sample image the pass writes.
    fn written(&self) -> &Image {
        self.resolved.as_ref().unwrap_or(&self.single)
    }

    /// Transitions into the attachment layout, discarding the contents, after the previous
    /// frame's attachment writes and, when it was read back, its copies (or, for a resolved
    /// image, its blit).
    fn begin<'a>(&'a self, enc: &mut Encoder<'a>) {
        enc.discard_into(self.written(), &[ImageUse::ColorTarget, ImageUse::TransferSrc], ImageUse::ColorTarget);
        if let Some(ms) = &self.multi {
            enc.discard_into(ms, &[ImageUse::ColorTarget], ImageUse::ColorTarget);
        }
    }

    fn attach(&self, clear: [f32; 4]) -> ColorAttachment<'_> {
        match &self.multi {
            Some(ms) => ColorAttachment { image: ms, clear: Some(clear), store: false, resolve: Some(self.written()) },
            None => ColorAttachment { image: self.written(), clear: Some(clear), store: true, resolve: None },
        }
    }

    /// After the pass: the resolved image converted into `single` (halved down to its size
    /// where supersampled), which is left as the pass leaves an attachment it writes (what
    /// the readback and the window's blit expect).
    fn end<'a>(&'a self, enc: &mut Encoder<'a>) {
        let Some(resolved) = &self.resolved else { return };
        enc.transition(resolved, ImageUse::ColorTarget, ImageUse::TransferSrc);
        let mut source = resolved;
        for half in &self.halves {
            enc.discard_into(half, &[ImageUse::TransferSrc], ImageUse::TransferDst);
            enc.blit_halving(source, half);
            enc.transition(half, ImageUse::TransferDst, ImageUse::TransferSrc);
            source = half;
        }
        enc.discard_into(&self.single, &[ImageUse::ColorTarget, ImageUse::TransferSrc], ImageUse::TransferDst);
        if source.extent() == self.single.extent() {
            enc.blit_image(source, &self.single);
        } else {
            enc.blit_halving(source, &self.single);
        }
        enc.transition(&self.single, ImageUse::TransferDst, ImageUse::ColorTarget);
    }
}

/// The attachments of an offscreen render.
pub(crate) struct OffscreenTarget {
    color: Attachment,
    /// The second output of the read-back frame, and which one it is.
    aux: Option<(Aux, Attachment)>,
    depth: Image,
}

impl OffscreenTarget {
    /// Creates the attachments: `samples` samples per pixel at `scale` times `extent` across
    /// and down, and the images they end in at `extent`; `aux` is the second output the
    /// read-back frame writes.
    pub fn new(ctx: &Context, extent: [u32; 2], (samples, scale): (u32, u32), aux: Aux) -> Result<Self> {
        let drawn = drawn_color_format(ctx.info(), samples, scale);
        let color = Attachment::new(ctx, "offscreen color (sRGB)", (COLOR_FORMAT, drawn), extent, (samples, scale))?;
        let aux = match aux.format() {
            Some(format) => {
                let name = if aux == Aux::Flag { "offscreen non-finite flag" } else { "offscreen color (linear f32)" };
                Some((aux, Attachment::new(ctx, name, (format, format), extent, (samples, scale))?))
            }
            None => None,
        };
        let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        let depth_desc = ImageDesc::new_2d(DEPTH_FORMAT, extent.map(|v| v * scale), depth_usage).samples(samples);
        let depth = ctx.create_image("offscreen depth", &depth_desc)?;
        Ok(Self { color, aux, depth })
    }

    /// Size in pixels of the images the frame ends in.
    pub fn extent(&self) -> [u32; 2] {
        self.color.single.extent()
    }

    /// Size in pixels the pass draws at: `extent` times the supersampling factor.
    pub fn drawn_extent(&self) -> [u32; 2] {
        self.depth.extent()
    }

    /// Supersampling factor across and down (1: none).
    pub fn supersample(&self) -> u32 {
        self.drawn_extent()[0] / self.extent()[0]
    }

    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.depth.desc().samples
    }

    /// The second output this target holds.
    pub fn aux(&self) -> Aux {
        self.aux.as_ref().map_or(Aux::None, |a| a.0)
    }

    /// The sRGB colour attachment (what is read back, or blitted to a window).
    pub fn color(&self) -> &Image {
        &self.color.single
    }

    /// The attachment of `outputs.aux`, when the frame writes one.
    fn aux_for(&self, outputs: Outputs) -> Option<&Attachment> {
        self.aux.as_ref().filter(|a| outputs.aux != Aux::None && a.0 == outputs.aux).map(|a| &a.1)
    }

    /// Records the transitions into attachment layouts of what `outputs` writes, discarding
    /// the contents — after the previous frame's attachment writes and, when it was read
    /// back, its copies.
    pub fn begin<'a>(&'a self, enc: &mut Encoder<'a>, outputs: Outputs) {
        self.color.begin(enc);
        if let Some(aux) = self.aux_for(outputs) {
            aux.begin(enc);
        }
        enc.discard_into(&self.depth, &[ImageUse::DepthTarget], ImageUse::DepthTarget);
    }

    /// Records what follows the pass writing `outputs`: a multisampled colour's conversion
    /// into the sRGB image, and supersampled images' halvings down to their final size.
    pub fn end<'a>(&'a self, enc: &mut Encoder<'a>, outputs: Outputs) {
        self.color.end(enc);
        if let Some(aux) = self.aux_for(outputs) {
            aux.end(enc);
        }
    }

    /// The render pass writing `outputs`: colour cleared to `clear` (the flag to 0), depth to
    /// 0 (reversed Z) and not stored (nothing reads it after the pass); multisampled colour
    /// is resolved and not stored either.
    pub fn pass<'a, 'd>(
        &'a self,
        outputs: Outputs,
        clear: [f32; 4],
        colors: &'d mut Vec<ColorAttachment<'a>>,
    ) -> RenderPassDesc<'a, 'd> {
        colors.clear();
        colors.push(self.color.attach(clear));
        if let Some(aux) = self.aux_for(outputs) {
            colors.push(aux.attach(if outputs.aux == Aux::Flag { [0.0; 4] } else { clear }));
        }
        RenderPassDesc {
            label: "main pass",
            colors,
            depth: Some(DepthAttachment { image: &self.depth, layer: 0, clear: Some(0.0), store: false }),
        }
    }
}

/// What a read-back frame gives the host.
pub(crate) struct ReadPixels {
    /// Tightly packed sRGB RGBA8.
    pub rgba8: Vec<u8>,
    /// Tightly packed linear RGBA f32, when the target writes the float copy; else empty.
    pub linear: Vec<f32>,
    /// Pixels with a NaN or infinite channel (from the flag or the float copy).
    pub nonfinite: u64,
}

/// Host-visible copies of the colour attachment and the second output, with their row
/// pitches.
pub(crate) struct Readback {
    color: Buffer,
    aux: Option<(Aux, Buffer)>,
    color_pitch: u64,
    aux_pitch: u64,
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
    /// Buffers for a target of `extent` whose read-back frame writes `aux`.
    pub fn new(ctx: &Context, extent: [u32; 2], aux: Aux) -> Result<Self> {
        let align = ctx.info().optimal_row_pitch_alignment;
        let [w, h] = extent.map(u64::from);
        let color_pitch = pitch(w * 4, 4, align);
        let texel = aux.texel_bytes().max(1);
        let aux_pitch = pitch(w * texel, texel, align);
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let color = ctx.create_buffer("readback color", &BufferDesc::gpu_to_cpu(color_pitch * h, usage))?;
        let aux = match aux {
            Aux::None => None,
            _ => Some((aux, ctx.create_buffer("readback aux", &BufferDesc::gpu_to_cpu(aux_pitch * h, usage))?)),
        };
        Ok(Self { color, aux, color_pitch, aux_pitch, extent })
    }

    /// The target size these buffers hold.
    pub fn extent(&self) -> [u32; 2] {
        self.extent
    }

    /// The second output these buffers hold.
    pub fn aux(&self) -> Aux {
        self.aux.as_ref().map_or(Aux::None, |a| a.0)
    }

    /// Records: attachments → transfer source, copy both images, make the writes
    /// host-visible.
    pub fn record<'a>(&'a self, enc: &mut Encoder<'a>, target: &'a OffscreenTarget) {
        let color = (target.color(), &self.color, self.color_pitch, 4);
        let aux = match (&self.aux, &target.aux) {
            (Some((a, buffer)), Some((b, image))) if a == b => {
                Some((&image.single, buffer, self.aux_pitch, a.texel_bytes()))
            }
            _ => None,
        };
        for (image, buffer, pitch, texel) in std::iter::once(color).chain(aux) {
            enc.transition(image, ImageUse::ColorTarget, ImageUse::TransferSrc);
            enc.copy_image_to_buffer(image, buffer, pitch, texel);
        }
        enc.memory_barrier(
            (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_WRITE),
            (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
        );
    }

    /// The pixels, stepping each buffer by its real row pitch (after the submission that
    /// recorded the copies finished).
    pub fn read(&self) -> Result<ReadPixels> {
        let [w, h] = self.extent.map(|v| v as usize);
        let mut rgba8 = vec![0u8; w * h * 4];
        for y in 0..h {
            self.color.read(y * self.color_pitch as usize, &mut rgba8[y * w * 4..(y + 1) * w * 4])?;
        }
        let mut linear = Vec::new();
        let mut nonfinite = 0;
        if let Some((aux, buffer)) = &self.aux {
            let mut row = vec![0u8; w * aux.texel_bytes() as usize];
            if *aux == Aux::Linear {
                linear.reserve_exact(w * h * 4);
            }
            for y in 0..h {
                buffer.read(y * self.aux_pitch as usize, &mut row)?;
                if *aux == Aux::Flag {
                    nonfinite += row.iter().filter(|&&f| f != 0).count() as u64;
                } else {
                    let start = linear.len();
                    linear.extend(row.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
                    let px = linear[start..].chunks_exact(4);
                    nonfinite += px.filter(|p| p.iter().any(|c| !c.is_finite())).count() as u64;
                }
            }
        }
        Ok(ReadPixels { rgba8, linear, nonfinite })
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
