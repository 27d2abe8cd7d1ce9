//! Translations from this layer's vocabulary to Vulkan's, and nothing else.

use ash::vk;

/// What an image is being used for, which decides its layout and the pipeline stages and
/// accesses a barrier must order (synchronization2 terms).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ImageUse {
    /// Written by a copy or blit.
    TransferDst,
    /// Read by a copy or blit.
    TransferSrc,
    /// Sampled by fragment shaders.
    Sampled,
    /// A colour attachment, written (and blended: read) by the colour output stage.
    ColorTarget,
    /// A depth attachment, tested and written by the fragment tests.
    DepthTarget,
    /// Handed to the presentation engine.
    #[allow(dead_code)]
    Present,
}

/// `(layout, stages, accesses)` of a use.
pub(super) fn image_use(u: ImageUse) -> (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2) {
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    match u {
        ImageUse::TransferDst => (L::TRANSFER_DST_OPTIMAL, S::ALL_TRANSFER, A::TRANSFER_WRITE),
        ImageUse::TransferSrc => (L::TRANSFER_SRC_OPTIMAL, S::ALL_TRANSFER, A::TRANSFER_READ),
        ImageUse::Sampled => (L::SHADER_READ_ONLY_OPTIMAL, S::FRAGMENT_SHADER, A::SHADER_SAMPLED_READ),
        ImageUse::ColorTarget => (
            L::COLOR_ATTACHMENT_OPTIMAL,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
        ),
        ImageUse::DepthTarget => (
            L::DEPTH_ATTACHMENT_OPTIMAL,
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
        ),
        ImageUse::Present => (L::PRESENT_SRC_KHR, S::NONE, A::NONE),
    }
}

/// The writes among `access`: only they need to be made available by a barrier.
pub(super) fn writes(access: vk::AccessFlags2) -> vk::AccessFlags2 {
    access
        & (vk::AccessFlags2::TRANSFER_WRITE
            | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE
            | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
            | vk::AccessFlags2::SHADER_WRITE
            | vk::AccessFlags2::HOST_WRITE)
}

/// The attachment load operation for an optional clear.
pub(super) fn load_op(clear: bool) -> vk::AttachmentLoadOp {
    if clear { vk::AttachmentLoadOp::CLEAR } else { vk::AttachmentLoadOp::LOAD }
}

/// The attachment store operation: keep the result, or let the driver drop it.
pub(super) fn store_op(store: bool) -> vk::AttachmentStoreOp {
    if store { vk::AttachmentStoreOp::STORE } else { vk::AttachmentStoreOp::DONT_CARE }
}

/// Bytes of one texel of `format` (one sample): the formats lamina makes images in, and 16
/// (the largest) for any other, so a size estimate made from it is never short.
pub(super) fn texel_bytes(format: vk::Format) -> u64 {
    use vk::Format as F;
    match format {
        F::R8_UNORM | F::R8_SRGB => 1,
        F::R8G8_UNORM | F::R16_UNORM | F::R16_SFLOAT | F::D16_UNORM => 2,
        F::R8G8B8A8_UNORM
        | F::R8G8B8A8_SRGB
        | F::B8G8R8A8_UNORM
        | F::B8G8R8A8_SRGB
        | F::R16G16_UNORM
        | F::R16G16_SFLOAT
        | F::R32_SFLOAT
        | F::D32_SFLOAT => 4,
        F::R16G16B16A16_UNORM | F::R16G16B16A16_SFLOAT | F::R32G32_SFLOAT => 8,
        _ => 16,
    }
}
