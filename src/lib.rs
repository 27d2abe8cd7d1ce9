//! lamina: a low-level Vulkan rendering backend for texture-driven surface detail.
#![warn(unsafe_op_in_unsafe_fn, missing_docs)]

pub mod error;
pub mod scene;

pub use error::{Error, Result};
