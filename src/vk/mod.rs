//! The Vulkan layer: thin wrappers over `ash` that own their lifetime and record through
//! typed encoders. Nothing here knows what a material is.
//!
//! One module per lifetime or concept, after wgpu-hal's Vulkan backend:
//!
//! | module | holds |
//! | --- | --- |
//! | [`instance`] | the instance, the validation layer and the messenger that counts its messages |
//! | [`device`] | physical-device choice and the logical device's features |
//! | [`context`] | the device's lifetime: queue, allocator, command pool, the submission counter, deferred destruction |
//! | [`memory`] | buffers, index buffers and images with their memory |
//! | [`descriptor`] | samplers, set layouts, immutable descriptor sets |
//! | [`pipeline`] | pipeline layouts, graphics pipelines, the on-disk pipeline cache |
//! | [`command`] | the encoder and the render pass: every command `render/` records |
//! | [`upload`] | staging uploads in one submission, mip chains by blits |
//! | [`query`] | timestamp queries |
//! | [`shader`] | GLSL → SPIR-V with shaderc, cached in memory and on disk |
//! | [`swapchain`] | a surface for a caller's window, its swapchain, acquire and present |
//! | [`conv`] | translations to Vulkan enums and flags |
//!
//! The raw `ash::Device` and command buffers never leave this module: `render/` creates
//! resources through [`Context`] and records through [`command::Encoder`]. Everything that
//! can be misused from there is either prevented by lifetimes and ownership or checked before
//! the driver sees it (see [`command`] for the list).

pub(crate) mod command;
pub(crate) mod context;
pub(crate) mod conv;
pub(crate) mod descriptor;
pub(crate) mod device;
pub(crate) mod instance;
pub(crate) mod memory;
pub(crate) mod pipeline;
pub(crate) mod query;
pub(crate) mod reflect;
pub(crate) mod shader;
pub(crate) mod swapchain;
pub(crate) mod upload;

pub(crate) use context::{Context, ContextDesc, SubmissionIndex};
pub use device::{DeviceInfo, DeviceRestrictions};
pub use instance::ValidationCounters;
pub use swapchain::{PresentMode, PresentWindow};

#[cfg(test)]
mod tests {
    use super::*;

    /// The leak check for Vulkan objects works: an object created and never destroyed is
    /// reported by the validation layer's object tracker when the device is destroyed, and the
    /// counters (shared) can still be read afterwards.
    #[test]
    fn a_leaked_vulkan_object_is_reported_at_teardown() {
        let desc =
            ContextDesc { validation: Some(true), device: None, presentation: false, restrictions: Default::default() };
        let ctx = match Context::new(&desc) {
            Ok(c) => c,
            Err(e @ (crate::Error::NoDevice(_) | crate::Error::Loader(_) | crate::Error::ValidationLayerMissing))
                if std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1") =>
            {
                eprintln!("SKIPPED a_leaked_vulkan_object_is_reported_at_teardown: {e}");
                return;
            }
            Err(e) => panic!("{e}"),
        };
        let counters = ctx.validation().clone();
        let info = ash::vk::SamplerCreateInfo::default();
        // SAFETY: a valid sampler, deliberately never destroyed.
        let leaked = unsafe { ctx.device().create_sampler(&info, None) }.unwrap();
        ctx.set_name(leaked, "deliberately leaked sampler");
        assert_eq!(counters.errors(), 0);
        drop(ctx);
        assert!(counters.errors() > 0, "the object tracker did not report the leaked sampler");
        assert!(
            counters.messages().iter().any(|m| m.contains("deliberately leaked sampler")),
            "{:?}",
            counters.messages()
        );
    }
}
