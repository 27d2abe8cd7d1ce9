//! Thin, safe-by-construction wrappers over `ash`.
//!
//! Nothing here knows what a material is: this layer creates, names, records and destroys
//! Vulkan objects. [`Context`] owns the instance, the device, the allocator and a command
//! pool, and tears them down in the reverse order of creation.

pub mod command;
pub mod descriptor;
pub mod device;
pub mod instance;
pub mod memory;
pub mod pipeline;
pub mod shader;

use std::sync::Mutex;

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

pub use device::DeviceInfo;
pub use instance::ValidationCounters;

use crate::error::{Error, Result, vk_err};

/// How to create a [`Context`].
#[derive(Clone, Debug, Default)]
pub struct ContextDesc {
    /// Enable the Khronos validation layer. `None`: `LAMINA_VALIDATION` decides, else on in
    /// debug builds and off in release builds.
    pub validation: Option<bool>,
    /// Substring of the device name to pick; `None`: `LAMINA_DEVICE`, else the best device.
    pub device: Option<String>,
}

impl ContextDesc {
    fn resolve_validation(&self) -> bool {
        if let Some(v) = self.validation {
            return v;
        }
        match std::env::var("LAMINA_VALIDATION").as_deref() {
            Ok("0") | Ok("false") | Ok("off") => false,
            Ok(_) => true,
            Err(_) => cfg!(debug_assertions),
        }
    }
}

/// The device-level state every other `vk` object is created from.
pub struct Context {
    // Field order is irrelevant: Drop below destroys explicitly, in dependency order.
    pub(crate) instance: instance::Instance,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) device: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) allocator: Mutex<Option<Allocator>>,
    pub(crate) command_pool: vk::CommandPool,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    info: DeviceInfo,
}

impl Context {
    /// Creates the instance, picks a device and creates it with the allocator.
    pub fn new(desc: &ContextDesc) -> Result<Self> {
        let instance = instance::Instance::new(desc.resolve_validation(), &[])?;
        let wanted = desc.device.clone().or_else(|| std::env::var("LAMINA_DEVICE").ok());
        let chosen = device::choose(&instance, wanted.as_deref())?;
        let (device, queue) = device::create_device(&instance, &chosen)?;
        let debug_utils = instance.debug_utils().then(|| ash::ext::debug_utils::Device::new(&instance.raw, &device));
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: device.clone(),
            physical_device: chosen.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { device.destroy_device(None) };
                return Err(Error::Alloc { name: "allocator".into(), source: e });
            }
        };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(chosen.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and family.
        let command_pool =
            unsafe { device.create_command_pool(&pool_info, None) }.map_err(vk_err("vkCreateCommandPool"))?;
        let ctx = Self {
            instance,
            physical: chosen.physical,
            device,
            queue,
            allocator: Mutex::new(Some(allocator)),
            command_pool,
            debug_utils,
            info: chosen.info,
        };
        ctx.set_name(ctx.command_pool, "lamina command pool");
        ctx.set_name(ctx.queue, "lamina graphics queue");
        Ok(ctx)
    }

    /// The chosen device's description.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// Validation message counters (all zero when validation is off).
    pub fn validation(&self) -> &ValidationCounters {
        self.instance.counters()
    }

    /// Whether the validation layer is on.
    pub fn validation_enabled(&self) -> bool {
        self.instance.validation_enabled()
    }

    /// The raw `ash` device, for callers that record their own commands.
    pub fn device(&self) -> &ash::Device {
        &self.device
    }

    /// Gives `handle` a debug name, so validation messages name the object.
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(cname) = std::ffi::CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&cname);
        // SAFETY: `handle` is a live object of this device; naming failure is harmless.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }

    /// Bytes currently allocated through gpu-allocator, and the number of live allocations.
    /// After every resource of a render is destroyed this must be `(0, 0)`: the leak check.
    pub fn allocation_report(&self) -> (u64, usize) {
        let guard = self.allocator.lock().unwrap_or_else(|p| p.into_inner());
        guard.as_ref().map_or((0, 0), |a| {
            let r = a.generate_report();
            (r.total_allocated_bytes, r.allocations.len())
        })
    }

    /// Whether `format` supports `features` with optimal tiling.
    pub fn format_supports(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        // SAFETY: query on a physical device of this instance.
        let props = unsafe { self.instance.raw.get_physical_device_format_properties(self.physical, format) };
        props.optimal_tiling_features.contains(features)
    }

    /// Blocks until the device is idle (before destroying resources it may still use).
    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: plain device call.
        unsafe { self.device.device_wait_idle() }.map_err(vk_err("vkDeviceWaitIdle"))
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: owners of buffers/images destroy them before the context (Renderer's Drop);
        // after waiting for idle, pool → allocator → device → instance is the reverse of creation.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
        }
        let allocator = self.allocator.get_mut().map(|a| a.take()).unwrap_or_else(|p| p.into_inner().take());
        if let Some(a) = &allocator {
            let live = a.generate_report().allocations.len();
            if live > 0 {
                log::error!("{live} GPU allocations leaked at shutdown");
            }
        }
        drop(allocator);
        // SAFETY: every child object of the device is gone.
        unsafe { self.device.destroy_device(None) };
        // `instance` drops after this body: messenger, then instance.
    }
}
