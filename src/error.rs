//! The crate's one error type.
//!
//! Every variant names what was at fault — the Vulkan call, the file, the value — so the CLI
//! can print a single actionable `error: …` line. Bad input is an [`Error`]; a broken internal
//! invariant is a panic with a message.

use std::path::PathBuf;

use ash::vk;

/// Everything that can go wrong in lamina, for a caller to report or act on.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan loader (`libvulkan.so.1`) could not be opened.
    #[error(
        "could not load the Vulkan loader ({0}); on Debian install `libvulkan1` and, for a CPU driver, `mesa-vulkan-drivers` (lavapipe)"
    )]
    Loader(String),
    /// No physical device satisfies lamina's needs (or none matched the requested name).
    #[error("{0}")]
    NoDevice(String),
    /// Validation was asked for but the Khronos validation layer is not installed.
    #[error(
        "validation requested but VK_LAYER_KHRONOS_validation is not installed; on Debian install `vulkan-validationlayers` (or set LAMINA_VALIDATION=0)"
    )]
    ValidationLayerMissing,
    /// A Vulkan call returned an error code.
    #[error("Vulkan call {call} failed: {result}")]
    Vk {
        /// The entry point, e.g. `vkCreateImage`.
        call: &'static str,
        /// The code it returned.
        result: vk::Result,
    },
    /// gpu-allocator could not satisfy an allocation.
    #[error("GPU memory allocation for `{name}` failed: {source}")]
    Alloc {
        /// Debug name of the resource.
        name: String,
        /// The allocator's reason.
        source: gpu_allocator::AllocationError,
    },
    /// A GLSL file failed to compile; the message carries file and line from shaderc.
    #[error("shader compile error in {file}: {message}")]
    Shader {
        /// The stage file that was being compiled.
        file: String,
        /// shaderc's diagnostic, which names `file:line`.
        message: String,
    },
    /// An input file could not be read or parsed.
    #[error("{path}: {message}")]
    Input {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A value given by the caller is out of range or inconsistent.
    #[error("invalid {what}: {message}")]
    Invalid {
        /// Which parameter.
        what: &'static str,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file at fault.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Builds a `map_err` closure for a Vulkan call, so each call site names its entry point:
/// `unsafe { device.create_image(&info, None) }.map_err(vk_err("vkCreateImage"))?`.
pub(crate) fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> Error {
    move |result| Error::Vk { call, result }
}

impl Error {
    /// An [`Error::Input`] for `path`.
    pub fn input(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Input { path: path.into(), message: message.into() }
    }

    /// An [`Error::Invalid`] for parameter `what`.
    pub fn invalid(what: &'static str, message: impl Into<String>) -> Self {
        Error::Invalid { what, message: message.into() }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}
