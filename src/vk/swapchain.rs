//! Presentation: a surface made from a caller-owned window, and its swapchain.
//!
//! The window stays the caller's (its event loop, its size); lamina only keeps an `Arc` of
//! it, so the surface can never outlive it. A frame is rendered into the offscreen target as
//! always and *blitted* to the acquired swapchain image: the blit converts RGBA to the
//! surface's BGRA and keeps sRGB encoding exact (both sides sRGB, equal sizes), and no
//! pipeline depends on the surface's format.
//!
//! Synchronisation, per the Vulkan guide's swapchain pattern: one acquire semaphore per frame
//! in flight (reused only after that frame's submission is known finished), one
//! "rendered" semaphore per swapchain image (an image is re-acquired only after the
//! presentation engine is done with it, and with the semaphore its present waited on). The
//! swapchain is recreated — after a device wait, the one place presentation waits — when it
//! is out of date or suboptimal, or the window was resized. A zero extent (a minimised
//! window) presents nothing and is not an error.

use std::sync::Arc;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};

use super::Context;
use crate::error::{Error, Result, vk_err};

/// A window lamina can present to: anything with both raw handles, shared so the surface
/// keeps it alive.
pub trait PresentWindow: HasWindowHandle + HasDisplayHandle + Send + Sync {}
impl<T: HasWindowHandle + HasDisplayHandle + Send + Sync> PresentWindow for T {}

/// How presented frames are paced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PresentMode {
    /// Wait for vertical blank, never tear (always supported; the default).
    #[default]
    Fifo,
    /// Replace the queued frame with the newest; no tearing, no waiting. Falls back to FIFO
    /// where the surface lacks it.
    Mailbox,
    /// Present at once; may tear. Falls back to FIFO where the surface lacks it.
    Immediate,
}

impl PresentMode {
    fn vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

/// An acquired image, ready to be blitted into and presented.
pub(crate) struct Acquired {
    pub index: u32,
    /// Signalled when the image may be written: the frame's submission waits on it.
    pub ready: vk::Semaphore,
    /// Signalled by the frame's submission; the present waits on it.
    pub rendered: vk::Semaphore,
    pub image: vk::Image,
    pub extent: [u32; 2],
    /// The swapchain works but no longer matches the surface: recreate after presenting.
    pub suboptimal: bool,
}

/// A surface and its swapchain.
pub(crate) struct Swapchain {
    ctx: Context,
    surface_fn: ash::khr::surface::Instance,
    swapchain_fn: ash::khr::swapchain::Device,
    surface: vk::SurfaceKHR,
    raw: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    format: vk::SurfaceFormatKHR,
    extent: [u32; 2],
    /// The size the caller last gave (the window's inner size).
    wanted: [u32; 2],
    mode: PresentMode,
    /// The mode in use (the requested one, or FIFO where it is not offered).
    pub(crate) active_mode: vk::PresentModeKHR,
    acquire: Vec<vk::Semaphore>,
    rendered: Vec<vk::Semaphore>,
    stale: bool,
    /// Times the swapchain was (re)created.
    pub(crate) generation: u32,
    _window: Arc<dyn PresentWindow>,
}

impl Swapchain {
    /// A surface for `window` and a swapchain of `size` (the window's inner size, pixels).
    /// `frames` acquire semaphores are made, one per frame in flight.
    pub fn new(
        ctx: &Context,
        window: Arc<dyn PresentWindow>,
        size: [u32; 2],
        mode: PresentMode,
        frames: usize,
    ) -> Result<Self> {
        if !ctx.presentation_enabled() {
            return Err(Error::invalid(
                "presentation",
                "the renderer was created without presentation (RendererConfig::presentation)",
            ));
        }
        let display =
            window.display_handle().map_err(|e| Error::invalid("window", format!("no display handle: {e}")))?;
        let handle = window.window_handle().map_err(|e| Error::invalid("window", format!("no window handle: {e}")))?;
        let shared = &ctx.shared;
        let (entry, instance) = (&shared.instance.entry, &shared.instance.raw);
        // SAFETY: the instance has the platform's surface extension (presentation_enabled);
        // the window outlives the surface: `_window` holds it until after Drop destroys it.
        let surface = unsafe { ash_window::create_surface(entry, instance, display.as_raw(), handle.as_raw(), None) }
            .map_err(vk_err("vkCreate*SurfaceKHR"))?;
        let surface_fn = ash::khr::surface::Instance::new(entry, instance);
        let swapchain_fn = ash::khr::swapchain::Device::new(instance, &shared.device);
        let mut s = Self {
            ctx: ctx.clone(),
            surface_fn,
            swapchain_fn,
            surface,
            raw: vk::SwapchainKHR::null(),
            images: Vec::new(),
            format: vk::SurfaceFormatKHR::default(),
            extent: [0, 0],
            wanted: size,
            mode,
            active_mode: vk::PresentModeKHR::FIFO,
            acquire: Vec::new(),
            rendered: Vec::new(),
            stale: true,
            generation: 0,
            _window: window,
        };
        // SAFETY: plain query on this device's queue family and the new surface.
        let supported =
            unsafe { s.surface_fn.get_physical_device_surface_support(shared.physical, shared.queue_family, surface) }
                .map_err(vk_err("vkGetPhysicalDeviceSurfaceSupportKHR"))?;
        if !supported {
            return Err(Error::invalid("presentation", format!("{} cannot present to this window", shared.info.name)));
        }
        for _ in 0..frames {
            let sem = s.semaphore("acquire")?;
            s.acquire.push(sem);
        }
        s.recreate()?;
        Ok(s)
    }

    fn semaphore(&self, name: &str) -> Result<vk::Semaphore> {
        // SAFETY: a plain binary semaphore of this device.
        let sem = unsafe { self.ctx.shared.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
            .map_err(vk_err("vkCreateSemaphore"))?;
        self.ctx.shared.set_name(sem, &format!("swapchain {name}"));
        Ok(sem)
    }

    /// The size the caller last asked for (the next frame recreates to it if it differs).
    pub fn resize(&mut self, size: [u32; 2]) {
        if size != self.wanted {
            self.wanted = size;
            self.stale = true;
        }
    }

    /// The current swapchain extent ([0, 0] while minimised).
    pub fn extent(&self) -> [u32; 2] {
        self.extent
    }

    /// The surface format in use.
    pub fn format(&self) -> vk::Format {
        self.format.format
    }

    /// (Re)creates the swapchain for the surface's current extent; with a zero extent there
    /// is none until the window has a size again.
    fn recreate(&mut self) -> Result<()> {
        let shared = &self.ctx.shared;
        let (pd, surface) = (shared.physical, self.surface);
        // SAFETY: plain surface queries.
        let (caps, formats, modes) = unsafe {
            (
                self.surface_fn.get_physical_device_surface_capabilities(pd, surface),
                self.surface_fn.get_physical_device_surface_formats(pd, surface),
                self.surface_fn.get_physical_device_surface_present_modes(pd, surface),
            )
        };
        let caps = caps.map_err(vk_err("vkGetPhysicalDeviceSurfaceCapabilitiesKHR"))?;
        let formats = formats.map_err(vk_err("vkGetPhysicalDeviceSurfaceFormatsKHR"))?;
        let modes = modes.map_err(vk_err("vkGetPhysicalDeviceSurfacePresentModesKHR"))?;
        // The surface's extent where it dictates one; else the window's size, clamped. A zero
        // size from the caller means minimised, whatever the surface still reports (X11
        // keeps an iconified window's geometry).
        let extent = if self.wanted.contains(&0) {
            [0, 0]
        } else if caps.current_extent.width != u32::MAX {
            [caps.current_extent.width, caps.current_extent.height]
        } else {
            [
                self.wanted[0].clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                self.wanted[1].clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            ]
        };
        // Every use of the old swapchain's images and semaphores (presentation's included)
        // must be over before they are destroyed.
        self.ctx.device_wait_idle()?;
        if extent[0] == 0 || extent[1] == 0 {
            self.destroy_swapchain();
            self.extent = [0, 0];
            self.stale = true;
            return Ok(());
        }
        // sRGB where offered (the blit then copies encoded values exactly), BGRA first.
        let preferred = [vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB];
        let format = preferred
            .iter()
            .find_map(|f| formats.iter().find(|s| s.format == *f && s.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR))
            .or_else(|| formats.first())
            .copied()
            .ok_or_else(|| Error::invalid("presentation", "the surface offers no format"))?;
        let usage = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        if !caps.supported_usage_flags.contains(usage) {
            return Err(Error::invalid("presentation", "the surface's images cannot be blitted to and copied from"));
        }
        let mode = if modes.contains(&self.mode.vk()) { self.mode.vk() } else { vk::PresentModeKHR::FIFO };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let old = self.raw;
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(vk::Extent2D { width: extent[0], height: extent[1] })
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(mode)
            .clipped(true)
            .old_swapchain(old);
        // SAFETY: the surface is live and supported; `old` (if any) is idle.
        let raw = unsafe { self.swapchain_fn.create_swapchain(&info, None) }.map_err(vk_err("vkCreateSwapchainKHR"))?;
        self.destroy_swapchain();
        self.raw = raw;
        // SAFETY: the swapchain was just created.
        self.images =
            unsafe { self.swapchain_fn.get_swapchain_images(raw) }.map_err(vk_err("vkGetSwapchainImagesKHR"))?;
        for (i, image) in self.images.iter().enumerate() {
            self.ctx.shared.set_name(*image, &format!("swapchain image {i}"));
        }
        for _ in 0..self.images.len() {
            let sem = self.semaphore("rendered")?;
            self.rendered.push(sem);
        }
        self.format = format;
        self.extent = extent;
        self.active_mode = mode;
        self.stale = false;
        self.generation += 1;
        Ok(())
    }

    /// Destroys the swapchain and its per-image semaphores (the device is idle).
    fn destroy_swapchain(&mut self) {
        let device = &self.ctx.shared.device;
        // SAFETY: called after a device wait: nothing uses them.
        unsafe {
            for s in self.rendered.drain(..) {
                device.destroy_semaphore(s, None);
            }
            if self.raw != vk::SwapchainKHR::null() {
                self.swapchain_fn.destroy_swapchain(self.raw, None);
            }
        }
        self.raw = vk::SwapchainKHR::null();
        self.images.clear();
    }

    /// Acquires the next image with frame slot `slot`'s semaphore (whose previous
    /// submission the caller has seen finish). `None` while the window has no area.
    pub fn acquire(&mut self, slot: usize) -> Result<Option<Acquired>> {
        for _ in 0..2 {
            if self.stale {
                self.recreate()?;
            }
            if self.raw == vk::SwapchainKHR::null() {
                return Ok(None);
            }
            let ready = self.acquire[slot % self.acquire.len()];
            // SAFETY: `ready` is unsignalled with no pending operation (its frame finished).
            let result = unsafe { self.swapchain_fn.acquire_next_image(self.raw, u64::MAX, ready, vk::Fence::null()) };
            match result {
                Ok((index, suboptimal)) => {
                    let i = index as usize;
                    return Ok(Some(Acquired {
                        index,
                        ready,
                        rendered: self.rendered[i],
                        image: self.images[i],
                        extent: self.extent,
                        suboptimal,
                    }));
                }
                Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
                Err(r) => return Err(Error::Vk { call: "vkAcquireNextImageKHR", result: r }),
            }
        }
        Ok(None)
    }

    /// Presents `acquired` once its `rendered` semaphore is signalled. An out-of-date or
    /// suboptimal result marks the swapchain for recreation before the next frame.
    pub fn present(&mut self, acquired: &Acquired) -> Result<()> {
        let waits = [acquired.rendered];
        let swapchains = [self.raw];
        let indices = [acquired.index];
        let info =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        match self.ctx.queue_present(&self.swapchain_fn, &info) {
            Ok(suboptimal) => self.stale |= suboptimal || acquired.suboptimal,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
            Err(r) => return Err(Error::Vk { call: "vkQueuePresentKHR", result: r }),
        }
        Ok(())
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // Nothing may still wait on a semaphore or read an image destroyed below.
        let _ = self.ctx.device_wait_idle();
        self.destroy_swapchain();
        let device = &self.ctx.shared.device;
        // SAFETY: the device is idle; the surface goes after its swapchain, before the
        // instance (the Context this holds keeps the instance alive), and before `_window`.
        unsafe {
            for s in self.acquire.drain(..) {
                device.destroy_semaphore(s, None);
            }
            self.surface_fn.destroy_surface(self.surface, None);
        }
    }
}
