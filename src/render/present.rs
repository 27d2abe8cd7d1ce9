//! Presenting a prepared scene to a window the caller owns.
//!
//! The engine keeps its window and its event loop; it hands lamina an `Arc` of the window
//! ([`Renderer::create_window_target`]), tells it the window's size when that changes
//! ([`WindowTarget::resize`]) and calls [`Renderer::present`] once per frame. Each call
//! renders one frame of the [`PreparedScene`] into its offscreen target, blits it to the
//! acquired swapchain image and presents, leaving the frame in flight: the only wait is for
//! the frame that last used the same per-frame resources (two frames in flight), never for
//! the device — except when the swapchain is recreated (a resize, an out-of-date or
//! suboptimal swapchain), which is rare.

use std::sync::Arc;

use ash::vk;

use super::frame::{Destination, FrameInputs};
use super::target::{OffscreenTarget, Outputs};
use super::{DrawOptions, PreparedScene, RenderOptions, Renderer, ms_since};
use crate::error::{Error, Result};
use crate::vk::memory::{Buffer, BufferDesc};
use crate::vk::swapchain::Swapchain;
use crate::vk::{PresentMode, PresentWindow};

/// A window lamina presents to: its surface, swapchain and synchronisation.
pub struct WindowTarget {
    swapchain: Swapchain,
    /// Host-visible copy of the next presented frame, when one was asked for.
    screenshot: Option<(Buffer, [u32; 2])>,
    want_screenshot: bool,
    last_screenshot: Option<Screenshot>,
    presented: u64,
    /// Samples per pixel of the frames presented (1 = no MSAA).
    msaa: u32,
    /// Whether the fragment shader runs per sample (with `msaa` > 1).
    sample_shading: bool,
    /// Supersampling factor of the frames presented (`RenderOptions::supersample`).
    supersample: u32,
}

/// The pixels of one presented frame.
#[derive(Clone, Debug)]
pub struct Screenshot {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// sRGB RGBA8, tightly packed, top row first.
    pub rgba8: Vec<u8>,
}

/// What one [`Renderer::present`] call did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Presented {
    /// A frame was presented. `gpu_ms` is the GPU time of the last finished frame that
    /// used the same per-frame resources (timestamps), when there is one yet.
    Frame {
        /// Its extent.
        extent: [u32; 2],
        /// CPU time of this call: waiting for the frame's resources, acquiring, recording,
        /// submitting and presenting.
        cpu_ms: f64,
        /// See above.
        gpu_ms: Option<f64>,
    },
    /// The window has no area (minimised): nothing was rendered.
    Skipped,
}

impl WindowTarget {
    /// Tells lamina the window's inner size (pixels); the swapchain follows before the next
    /// frame. A zero size (minimised) is allowed: frames are skipped until it has area.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.swapchain.resize([width, height]);
    }

    /// The swapchain's extent ([0, 0] while the window has no area).
    pub fn extent(&self) -> [u32; 2] {
        self.swapchain.extent()
    }

    /// How many times the swapchain was created (1 + recreations).
    pub fn swapchain_generation(&self) -> u32 {
        self.swapchain.generation
    }

    /// The present mode in use (`Fifo` where the requested one is not offered).
    pub fn present_mode(&self) -> PresentMode {
        match self.swapchain.active_mode {
            vk::PresentModeKHR::MAILBOX => PresentMode::Mailbox,
            vk::PresentModeKHR::IMMEDIATE => PresentMode::Immediate,
            _ => PresentMode::Fifo,
        }
    }

    /// The swapchain's format, as Vulkan names it (e.g. `B8G8R8A8_SRGB`).
    pub fn format_name(&self) -> String {
        format!("{:?}", self.swapchain.format())
    }

    /// Frames presented so far.
    pub fn frames_presented(&self) -> u64 {
        self.presented
    }

    /// Samples per pixel of the presented frames.
    pub fn msaa(&self) -> u32 {
        self.msaa
    }

    /// Whether the presented frames shade every sample (supersampling).
    pub fn sample_shading(&self) -> bool {
        self.sample_shading
    }

    /// Supersampling factor of the presented frames (1: none).
    pub fn supersample(&self) -> u32 {
        self.supersample
    }

    /// Asks for the pixels of the next presented frame ([`take_screenshot`](Self::take_screenshot)).
    pub fn request_screenshot(&mut self) {
        self.want_screenshot = true;
    }

    /// The pixels of the frame presented after the last request, once it was presented.
    pub fn take_screenshot(&mut self) -> Option<Screenshot> {
        self.last_screenshot.take()
    }
}

impl Renderer {
    /// A target presenting to `window`, whose inner size is `size` (pixels). The renderer
    /// must have been created with [`RendererConfig::presentation`](super::RendererConfig).
    /// The target keeps the window alive; drop it before the renderer for a clean teardown.
    pub fn create_window_target(
        &self,
        window: Arc<dyn PresentWindow>,
        size: [u32; 2],
        mode: PresentMode,
    ) -> Result<WindowTarget> {
        let swapchain = Swapchain::new(&self.ctx, window, size, mode, super::FRAMES_IN_FLIGHT)?;
        let source = super::target::COLOR_FORMAT;
        let blit = vk::FormatFeatureFlags::BLIT_SRC;
        if !self.ctx.format_supports(source, blit) {
            return Err(Error::invalid("presentation", format!("{source:?} cannot be blitted from on this device")));
        }
        Ok(WindowTarget {
            swapchain,
            screenshot: None,
            want_screenshot: false,
            last_screenshot: None,
            presented: 0,
            msaa: 1,
            sample_shading: false,
            supersample: 1,
        })
    }

    /// Presents the window's later frames with `samples` samples per pixel (MSAA), or an
    /// error naming the counts the device offers.
    pub fn set_msaa(&self, window: &mut WindowTarget, samples: u32) -> Result<()> {
        self.check_msaa(samples)?;
        window.msaa = samples;
        Ok(())
    }

    /// Shades every sample of the window's later frames (supersampling, with
    /// [`set_msaa`](Self::set_msaa) > 1: `RenderOptions::sample_shading`), or an error where
    /// the device lacks `sampleRateShading`.
    pub fn set_sample_shading(&self, window: &mut WindowTarget, on: bool) -> Result<()> {
        self.check_sample_shading(on)?;
        window.sample_shading = on;
        Ok(())
    }

    /// Draws the window's later frames at `factor` (1, 2 or 4) times its size across and
    /// down and averages them down to it (`RenderOptions::supersample`), or an error where
    /// the factor is not offered. A window resized beyond what the device draws at that
    /// factor fails its next [`present`](Self::present) with the same error.
    pub fn set_supersample(&self, window: &mut WindowTarget, factor: u32) -> Result<()> {
        self.check_supersample(factor, window.extent().map(|v| v.max(1)), false)?;
        window.supersample = factor;
        Ok(())
    }

    /// Renders one frame of `prepared` at the window's size and presents it (see the module
    /// docs). The camera's aspect follows the window.
    pub fn present(&mut self, prepared: &mut PreparedScene, window: &mut WindowTarget) -> Result<Presented> {
        let t0 = std::time::Instant::now();
        self.check_owner(prepared)?;
        self.refresh_variants(prepared)?;
        // The acquire semaphore of this slot is reused: its last frame must be finished.
        let slot = prepared.ring.next_slot();
        let finished = prepared.ring.retire_slot(&self.ctx, slot)?;
        if finished.is_some() && self.first_frame_ms.is_none() {
            // The renderer's first frame was a presented one, and it has ended by now.
            self.first_frame_ms = Some(ms_since(self.created_at()));
        }
        let Some(acquired) = window.swapchain.acquire(slot)? else {
            return Ok(Presented::Skipped);
        };
        let extent = acquired.extent;
        self.check_supersample(window.supersample, extent, false)?;
        let outputs = [Outputs {
            sample_shading: window.sample_shading,
            supersample: window.supersample,
            ..Outputs::color_only(window.msaa)
        }];
        let (list, plan) = self.prepare_frame(prepared, extent, DrawOptions::default(), &outputs)?;
        let shot = window.want_screenshot;
        if shot && window.screenshot.as_ref().is_none_or(|(_, e)| *e != extent) {
            let bytes = u64::from(extent[0]) * u64::from(extent[1]) * 4;
            let desc = BufferDesc::gpu_to_cpu(bytes, vk::BufferUsageFlags::TRANSFER_DST);
            window.screenshot = Some((self.ctx.create_buffer("screenshot", &desc)?, extent));
        }
        let Some(target) = prepared.target.as_ref() else {
            return Err(Error::invalid("present", "the offscreen target was not created"));
        };
        let buffer = if shot { window.screenshot.as_ref().map(|(b, _)| b) } else { None };
        let inputs = FrameInputs {
            scene: &prepared.scene,
            gpu: &prepared.gpu,
            list: &list,
            plan: &plan,
            target,
            destination: Destination::Present(&acquired, buffer),
        };
        let opts = RenderOptions::new(extent[0], extent[1])
            .shading(prepared.shading)
            .msaa(window.msaa)
            .sample_shading(window.sample_shading)
            .supersample(window.supersample);
        self.run_frames(&inputs, &mut prepared.ring, prepared.shadows.as_mut(), &opts)?;
        window.swapchain.present(&acquired)?;
        window.presented += 1;
        if shot {
            window.want_screenshot = false;
            window.last_screenshot = Some(read_screenshot(self, window, extent)?);
        }
        Ok(Presented::Frame { extent, cpu_ms: ms_since(t0), gpu_ms: finished.map(|(ms, _)| ms) })
    }
}

impl Renderer {
    /// Recompiles every pipeline `prepared` draws from the current shader source (with
    /// `LAMINA_GLSL_DIR` set: the files as they are now on disk) — live editing. On a
    /// compile error the pipelines in use stay and the error (file, line, message) is
    /// returned, so a viewer can show it and keep running.
    pub fn reload_shaders(&mut self, prepared: &mut PreparedScene) -> Result<()> {
        let old = (
            std::mem::take(&mut self.pipelines),
            std::mem::take(&mut self.sky),
            std::mem::take(&mut self.shadow_pipelines),
        );
        let extent = prepared.target.as_ref().map_or([1, 1], OffscreenTarget::extent);
        // The pipelines of the outputs the last frame wrote (a presented frame's sample
        // shading, a read-back frame's second output), else a presented frame's.
        let outputs = match prepared.outputs.as_slice() {
            [] => vec![match prepared.target.as_ref() {
                Some(t) => Outputs { supersample: t.supersample(), ..Outputs::color_only(t.samples()) },
                None => Outputs::color_only(1),
            }],
            last => last.to_vec(),
        };
        match self.prepare_frame(prepared, extent, DrawOptions::default(), &outputs) {
            Ok(_) => Ok(()),
            Err(e) => {
                // What was built before the error is dropped (retired safely); the old set
                // comes back whole.
                (self.pipelines, self.sky, self.shadow_pipelines) = old;
                Err(e)
            }
        }
    }
}

/// Waits for the screenshot frame and converts the swapchain's pixels to RGBA8.
fn read_screenshot(r: &Renderer, window: &WindowTarget, extent: [u32; 2]) -> Result<Screenshot> {
    r.ctx.wait_idle()?;
    let Some((buffer, _)) = window.screenshot.as_ref() else {
        return Err(Error::invalid("screenshot", "no screenshot buffer"));
    };
    let mut rgba8 = vec![0u8; extent[0] as usize * extent[1] as usize * 4];
    buffer.read(0, &mut rgba8)?;
    let format = window.swapchain.format();
    match format {
        vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM => rgba8.chunks_exact_mut(4).for_each(|p| p.swap(0, 2)),
        vk::Format::R8G8B8A8_SRGB | vk::Format::R8G8B8A8_UNORM => {}
        f => return Err(Error::invalid("screenshot", format!("swapchain format {f:?} is not 8-bit RGBA or BGRA"))),
    }
    Ok(Screenshot { width: extent[0], height: extent[1], rgba8 })
}
