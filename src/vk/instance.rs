//! The Vulkan instance, the validation layer and the debug messenger that counts its messages.
//!
//! The messenger is lamina's validation canary (as in wgpu-hal): every error or warning the
//! Khronos layer reports increments a counter that tests read, so "zero validation messages"
//! is an assertion, not a hope. The messenger is also chained into `vkCreateInstance`, so
//! messages about instance creation and destruction are counted too.

use std::ffi::{CStr, c_void};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use ash::vk;

use crate::error::{Error, Result, vk_err};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Counts of validation-layer messages since the instance was created.
///
/// Shared (`Arc`) so a caller can keep reading it after the renderer is gone: the layer's
/// object tracker reports every Vulkan object still alive when the device and the instance
/// are destroyed, so "zero messages after teardown" is the leak check for Vulkan objects.
#[derive(Default, Debug)]
pub struct ValidationCounters {
    errors: AtomicU32,
    warnings: AtomicU32,
    /// The first few messages, kept so a failing test can print what went wrong.
    messages: Mutex<Vec<String>>,
}

impl ValidationCounters {
    /// Errors reported so far.
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::Relaxed)
    }

    /// Warnings reported so far.
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::Relaxed)
    }

    /// The first messages received (at most 32), for diagnostics.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, text: String) {
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::Relaxed);
        } else {
            self.warnings.fetch_add(1, Ordering::Relaxed);
        }
        if let Ok(mut m) = self.messages.lock() {
            if m.len() < 32 {
                m.push(text);
            }
        }
    }
}

/// Called by the layer on its own thread; must not unwind into C.
unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data pointer for the duration of the call,
    // and `user` points into the `ValidationCounters` Arc the instance holds until after
    // vkDestroyInstance (see Drop), so it outlives both messengers.
    let (text, counters) = unsafe {
        let msg = (*data).message_as_c_str().map(|s| s.to_string_lossy().into_owned());
        (msg.unwrap_or_default(), &*(user as *const ValidationCounters))
    };
    let line = format!("[{kind:?}] {text}");
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        log::error!("{line}");
    } else {
        log::warn!("{line}");
    }
    counters.record(severity, line);
    vk::FALSE
}

/// Owns the loader entry, the instance and (when validation is on) the messenger.
pub(crate) struct Instance {
    /// Owning it keeps `libvulkan.so.1` loaded for the instance's lifetime; surfaces are
    /// created through it.
    pub(super) entry: ash::Entry,
    pub(super) raw: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    counters: Arc<ValidationCounters>,
    validation: bool,
    presentation: bool,
}

fn messenger_info(counters: &Arc<ValidationCounters>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(counters) as *mut c_void)
}

impl Instance {
    /// Creates a Vulkan 1.3 instance. With `validation`, the Khronos layer is enabled with
    /// synchronization validation, and its absence is an error naming the Debian package.
    /// With `presentation`, VK_KHR_surface and every platform surface extension the loader
    /// offers (Xlib, XCB, Wayland, Win32, Metal) are enabled, so a surface can be made for
    /// whatever window the caller brings.
    pub(super) fn new(validation: bool, presentation: bool) -> Result<Self> {
        // SAFETY: loading the system loader library; no Vulkan calls happen before it succeeds.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::Loader(e.to_string()))?;
        if validation && !layer_present(&entry)? {
            return Err(Error::ValidationLayerMissing);
        }
        let counters = Arc::<ValidationCounters>::default();
        let app = vk::ApplicationInfo::default()
            .application_name(c"lamina")
            .engine_name(c"lamina")
            .api_version(vk::API_VERSION_1_3);
        let mut extensions: Vec<*const std::ffi::c_char> = Vec::new();
        if presentation {
            extensions.extend(surface_extensions(&entry)?.iter().map(|e| e.as_ptr()));
        }
        let mut layers = Vec::new();
        if validation {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
            extensions.push(ash::ext::validation_features::NAME.as_ptr());
            layers.push(VALIDATION_LAYER.as_ptr());
        }
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut chained = messenger_info(&counters);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_extension_names(&extensions)
            .enabled_layer_names(&layers);
        if validation {
            info = info.push_next(&mut chained).push_next(&mut features);
        }
        // SAFETY: every pointer in `info` refers to locals that live across the call.
        let raw = unsafe { entry.create_instance(&info, None) }.map_err(|r| match r {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice(no_driver_message()),
            r => Error::Vk { call: "vkCreateInstance", result: r },
        })?;
        let debug = if validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the create info points at `counters`, which the instance owns and drops
            // only after destroying the messenger.
            let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info(&counters), None) };
            match messenger {
                Ok(m) => Some((loader, m)),
                Err(r) => {
                    // SAFETY: no child objects exist yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(Error::Vk { call: "vkCreateDebugUtilsMessengerEXT", result: r });
                }
            }
        } else {
            None
        };
        Ok(Self { entry, raw, debug, counters, validation, presentation })
    }

    /// Whether the validation layer is active.
    pub(super) fn validation_enabled(&self) -> bool {
        self.validation
    }

    /// The live message counters.
    pub(super) fn counters(&self) -> &Arc<ValidationCounters> {
        &self.counters
    }

    /// Whether the surface extensions are enabled.
    pub(super) fn presentation_enabled(&self) -> bool {
        self.presentation
    }

    /// Whether debug-utils (object names) is available.
    pub(super) fn debug_utils(&self) -> bool {
        self.debug.is_some()
    }
}

/// VK_KHR_surface and the platform surface extensions the loader offers; an error when it
/// offers no VK_KHR_surface at all.
fn surface_extensions(entry: &ash::Entry) -> Result<Vec<&'static CStr>> {
    // SAFETY: plain enumeration call on a loaded entry.
    let available = unsafe { entry.enumerate_instance_extension_properties(None) }
        .map_err(vk_err("vkEnumerateInstanceExtensionProperties"))?;
    let offered = |name: &CStr| available.iter().any(|e| e.extension_name_as_c_str().is_ok_and(|n| n == name));
    if !offered(ash::khr::surface::NAME) {
        return Err(Error::invalid("presentation", "the Vulkan loader offers no VK_KHR_surface"));
    }
    let platforms = [
        ash::khr::xlib_surface::NAME,
        ash::khr::xcb_surface::NAME,
        ash::khr::wayland_surface::NAME,
        ash::khr::win32_surface::NAME,
        ash::ext::metal_surface::NAME,
    ];
    let mut out = vec![ash::khr::surface::NAME];
    out.extend(platforms.into_iter().filter(|n| offered(n)));
    Ok(out)
}

/// The message for a machine with a loader but no driver at all.
pub(super) fn no_driver_message() -> String {
    "no Vulkan driver found; on Debian install `mesa-vulkan-drivers` for lavapipe (Mesa's CPU Vulkan driver)".into()
}

fn layer_present(entry: &ash::Entry) -> Result<bool> {
    // SAFETY: plain enumeration call on a loaded entry.
    let layers =
        unsafe { entry.enumerate_instance_layer_properties() }.map_err(vk_err("vkEnumerateInstanceLayerProperties"))?;
    Ok(layers.iter().any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER)))
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the device and every child object were destroyed by `Context` before this
        // runs; the messenger goes before the instance, and `counters` after both.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}
