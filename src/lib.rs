//! # lamina
//!
//! A low-level Vulkan rendering backend, written with raw `ash`, for texture-driven surface
//! detail: the lecture's tangent-space bump shader and the maps around it, rendered fast and
//! checked against closed-form answers and an f64 CPU reference. It runs anywhere Vulkan 1.3
//! runs, including lavapipe (Mesa's CPU driver), so it needs no GPU to test.
//!
//! Data flows one way: [`scene`] (what to draw) → `render` (what is needed: the
//! [`Renderer`]) → `vk` (creates, records and submits) → readback → [`metrics`].
//! [`reference`](mod@reference) reads `scene` only. `docs/ARCHITECTURE.md` describes the
//! layers, the frame, the descriptor-set convention and the shading equation.
//!
//! ```
//! use lamina::{RenderOptions, Renderer, RendererConfig};
//!
//! # fn main() -> lamina::Result<()> {
//! let mut renderer = Renderer::new(&RendererConfig::default())?;
//! let scene = lamina::scene::builtin::build("showcase")?;
//! let frame = renderer.render_offscreen(&scene, &RenderOptions::new(64, 48))?;
//! assert_eq!(frame.rgba8.len(), 64 * 48 * 4);
//! assert_eq!(frame.stats.nonfinite_pixels, 0);
//! assert_eq!(frame.stats.validation_errors, 0);
//! assert_eq!(renderer.allocation_report(), (0, 0));
//! # Ok(())
//! # }
//! ```
#![warn(unsafe_op_in_unsafe_fn, missing_docs)]

pub mod accuracy;
pub mod bake;
pub(crate) mod cache;
pub mod error;
pub mod metrics;
pub mod reference;
mod render;
pub mod scene;
pub mod stress;
pub(crate) mod vk;

pub use cache::default_cache_dir;
pub use error::{Error, Result};
pub use render::stats::Phases;
pub use render::{
    DrawOptions, FRAMES_IN_FLIGHT, Frame, MAX_FRAMES, PreparedScene, Presented, RenderOptions, RenderStats, Renderer,
    RendererConfig, Screenshot, Shading, WindowTarget,
};
pub use vk::{DeviceInfo, DeviceRestrictions, PresentMode, PresentWindow, ValidationCounters};
