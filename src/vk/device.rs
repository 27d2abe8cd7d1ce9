//! Physical-device selection and the logical device.
//!
//! lamina needs Vulkan 1.3 with dynamic rendering and synchronization2 (so there are no
//! render-pass or framebuffer objects to keep in sync with attachments), timeline semaphores
//! (one counter tells which submissions finished, so resources are destroyed exactly when the
//! GPU is done with them) and a graphics queue with timestamps. Among the devices that qualify it prefers discrete, then integrated, then
//! virtual, then CPU (lavapipe); a name substring from `--device` / `LAMINA_DEVICE` overrides.

use std::ffi::CStr;

use ash::vk;

use super::instance::{Instance, no_driver_message};
use crate::error::{Error, Result, vk_err};

/// What was chosen, for `lamina info` and the stats JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DeviceInfo {
    /// `deviceName`.
    pub name: String,
    /// discrete / integrated / virtual / cpu / other.
    pub kind: String,
    /// `driverName` and `driverInfo`, e.g. "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)".
    pub driver: String,
    /// Vulkan API version the device reports, e.g. "1.3.230".
    pub api_version: String,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f32,
    /// Maximum 2D image size.
    pub max_image_dimension_2d: u32,
    /// `maxFramebufferWidth` and `maxFramebufferHeight`: the largest area a pass renders,
    /// which may be smaller than the largest image ([`DeviceInfo::max_render_extent`]).
    pub max_framebuffer: [u32; 2],
    /// Maximum sampler anisotropy (1 when unsupported).
    pub max_sampler_anisotropy: f32,
    /// Largest sampler level-of-detail bias either way (`maxSamplerLodBias`, at least 2).
    pub max_sampler_lod_bias: f32,
    /// Required alignment of `bufferRowLength`-derived row pitch for copies.
    pub optimal_row_pitch_alignment: u64,
    /// Tessellation shaders are available (displacement mapping needs them).
    pub tessellation: bool,
    /// The largest tessellation level (0 without tessellation).
    pub max_tessellation_level: u32,
    /// Depth clamping is available (directional shadow passes clamp casters in front of the
    /// map's near plane instead of clipping them).
    pub depth_clamp: bool,
    /// The device shares the host's memory (an integrated GPU, or a CPU device such as
    /// lavapipe): buffers the host fills once are written in place, without a staging copy.
    pub unified_memory: bool,
    /// Sample counts a render target with lamina's colour and depth formats may have, in
    /// ascending order (always starting with 1; lavapipe offers 1 and 4).
    pub msaa_samples: Vec<u32>,
    /// The format multisampled colour is drawn and resolved in before its one rounding to
    /// sRGB8: `R32G32B32A32_SFLOAT` where the device blends into it, blits from it and
    /// offers every count of `msaa_samples` for it, else `R16G16B16A16_SFLOAT` (whose
    /// rounding puts flat areas a step off now and then).
    #[serde(serialize_with = "format_name")]
    pub resolve_format: vk::Format,
    /// Supersampling's halving blits are available (`RenderOptions::supersample`): the
    /// supersampled colour's format (`supersample_format`) and the non-finite flag's
    /// `R8_UNORM` blit with linear filtering, and the sRGB8 colour may be blitted into.
    pub supersample_blits: bool,
    /// The format a supersampled colour is drawn and halved in: `resolve_format` where the
    /// device filters its blits linearly, else `R16G16B16A16_SFLOAT` (filtering 32-bit
    /// floats is optional in Vulkan, and many mobile GPUs lack it; half floats' is required).
    #[serde(serialize_with = "format_name")]
    pub supersample_format: vk::Format,
    /// The float copy's `R32G32B32A32_SFLOAT` blits filter linearly: a supersampled render
    /// may read its float copy back (`RenderOptions::float_output`; also the frame read back
    /// on a device without `independent_blend`, whose float copy counts the non-finite values).
    pub float_copy_blits: bool,
    /// `R16G16B16A16_UNORM` can be sampled and filtered linearly (optional in Vulkan): 16-bit
    /// maps are held in it (`Texture::unorm16`), and sRGB maps may be stored 16-bit linear.
    pub unorm16_textures: bool,
    /// What [`DeviceRestrictions`] withheld (all `false` on a device used in full).
    pub restricted: DeviceRestrictions,
    /// `alphaToOne` is available: alpha-to-coverage then stores alpha 1, so a masked edge
    /// is antialiased by coverage alone and the stored image stays opaque.
    pub alpha_to_one: bool,
    /// `sampleRateShading` is available: a multisampled pipeline may run its fragment
    /// shader once per sample (supersampling, `RenderOptions::sample_shading`).
    pub sample_rate_shading: bool,
    /// `independentBlend` is available: colour attachments of one pipeline may blend
    /// differently (the non-finite flag blends by MAX under "over"-blended colour). Without
    /// it the frame that is read back writes the float copy instead of the flag.
    pub independent_blend: bool,
    /// Four-component locations a vertex shader may write and a fragment shader read
    /// (`maxVertexOutputComponents`, `maxFragmentInputComponents`, the smaller, over 4):
    /// the flat light slots fit below it.
    pub max_varying_locations: u32,
}

impl DeviceInfo {
    /// The largest width and height a pass draws: an image the device can make and a
    /// framebuffer it can render (a supersampled pass draws at the factor times the size).
    pub fn max_render_extent(&self) -> [u32; 2] {
        self.max_framebuffer.map(|f| f.min(self.max_image_dimension_2d))
    }

    /// A CPU device (lavapipe): its texture decode and vertex cache are shader and driver
    /// code, which is what `SrgbStorage::Auto` and the vertex renumbering adapt to.
    pub fn is_cpu(&self) -> bool {
        self.kind == "cpu"
    }
}

/// Optional capabilities lamina is asked not to use, as if the device lacked them (each
/// `true` withholds one): what a lesser device does, reproduced on this one — its fallbacks
/// tested, or a render compared with what that device would draw. The device is not misled:
/// lamina simply leaves the feature or format unused (a withheld feature is not enabled).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct DeviceRestrictions {
    /// Blending into `R32G32B32A32_SFLOAT`: multisampled colour resolves in
    /// `R16G16B16A16_SFLOAT` ([`DeviceInfo::resolve_format`]).
    pub float32_resolve: bool,
    /// Filtering `R16G16B16A16_UNORM`: 16-bit maps take RGBA32F, and sRGB maps 8-bit sRGB
    /// where `auto` would store them 16-bit linear ([`DeviceInfo::unorm16_textures`]).
    pub unorm16_textures: bool,
    /// Supersampling's halving blits: no supersampling ([`DeviceInfo::supersample_blits`]).
    pub supersample_blits: bool,
    /// Linear filtering of `R32G32B32A32_SFLOAT`, as on GPUs that filter 32-bit floats not
    /// at all: supersampled colour is drawn in half floats
    /// ([`DeviceInfo::supersample_format`]) and a supersampled render cannot read the float
    /// copy back ([`DeviceInfo::float_copy_blits`]).
    pub float32_filter: bool,
    /// `independentBlend`: the frame read back writes the float copy in place of the
    /// non-finite flag ([`DeviceInfo::independent_blend`]).
    pub independent_blend: bool,
    /// `sampleRateShading`: no sample shading ([`DeviceInfo::sample_rate_shading`]).
    pub sample_rate_shading: bool,
}

/// A chosen physical device with its graphics queue family.
pub(super) struct Chosen {
    pub physical: vk::PhysicalDevice,
    /// Preference rank of the device type (0 = discrete … 4 = other).
    pub rank: u32,
    pub queue_family: u32,
    pub info: DeviceInfo,
    pub anisotropy: bool,
    /// maintenance4 (core in 1.3, optional): lets a vertex shader write outputs a fragment
    /// shader ignores — the benchmark floor reuses the full vertex shader on purpose.
    pub maintenance4: bool,
}

fn kind_rank(t: vk::PhysicalDeviceType) -> (u32, &'static str) {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => (0, "discrete"),
        vk::PhysicalDeviceType::INTEGRATED_GPU => (1, "integrated"),
        vk::PhysicalDeviceType::VIRTUAL_GPU => (2, "virtual"),
        vk::PhysicalDeviceType::CPU => (3, "cpu"),
        _ => (4, "other"),
    }
}

fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

/// A format as JSON: its Vulkan name.
fn format_name<S: serde::Serializer>(f: &vk::Format, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{f:?}"))
}

/// [`DeviceInfo::resolve_format`] of `pd`, whose colour attachments offer `counts` samples.
fn resolve_format(raw: &ash::Instance, pd: vk::PhysicalDevice, counts: vk::SampleCountFlags) -> vk::Format {
    use vk::FormatFeatureFlags as F;
    let exact = vk::Format::R32G32B32A32_SFLOAT;
    let needs = F::COLOR_ATTACHMENT | F::COLOR_ATTACHMENT_BLEND | F::BLIT_SRC;
    // SAFETY: queries on a physical device of this instance.
    let features = unsafe { raw.get_physical_device_format_properties(pd, exact) }.optimal_tiling_features;
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT;
    // SAFETY: as above.
    let props = unsafe {
        raw.get_physical_device_image_format_properties(
            pd,
            exact,
            vk::ImageType::TYPE_2D,
            vk::ImageTiling::OPTIMAL,
            usage,
            vk::ImageCreateFlags::empty(),
        )
    };
    match props {
        Ok(p) if features.contains(needs) && p.sample_counts.contains(counts) => exact,
        _ => vk::Format::R16G16B16A16_SFLOAT,
    }
}

/// What supersampling may use on `pd`, whose multisampled colour is `resolve`:
/// [`DeviceInfo::supersample_blits`], [`DeviceInfo::supersample_format`] and
/// [`DeviceInfo::float_copy_blits`]; without `filter_f32`, as if the device did not filter
/// `R32G32B32A32_SFLOAT` ([`DeviceRestrictions::float32_filter`]).
fn supersampling(
    raw: &ash::Instance,
    pd: vk::PhysicalDevice,
    resolve: vk::Format,
    filter_f32: bool,
) -> (bool, vk::Format, bool) {
    use vk::FormatFeatureFlags as F;
    let features = |format| {
        // SAFETY: a query on a physical device of this instance.
        let mut has = unsafe { raw.get_physical_device_format_properties(pd, format) }.optimal_tiling_features;
        if format == vk::Format::R32G32B32A32_SFLOAT && !filter_f32 {
            has &= !F::SAMPLED_IMAGE_FILTER_LINEAR;
        }
        has
    };
    let halves = |format| features(format).contains(F::BLIT_SRC | F::BLIT_DST | F::SAMPLED_IMAGE_FILTER_LINEAR);
    let half = vk::Format::R16G16B16A16_SFLOAT;
    let format = [resolve, half].into_iter().find(|&f| halves(f));
    let blits =
        format.is_some() && halves(vk::Format::R8_UNORM) && features(vk::Format::R8G8B8A8_SRGB).contains(F::BLIT_DST);
    (blits, format.unwrap_or(half), halves(vk::Format::R32G32B32A32_SFLOAT))
}

/// Describes one physical device, or says why it does not qualify.
fn describe(instance: &Instance, pd: vk::PhysicalDevice) -> std::result::Result<Chosen, String> {
    let raw = &instance.raw;
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13).push_next(&mut f12);
    // SAFETY: `pd` came from this instance; the out structs are valid for writing.
    let families = unsafe {
        raw.get_physical_device_properties2(pd, &mut props2);
        raw.get_physical_device_features2(pd, &mut f2);
        raw.get_physical_device_queue_family_properties(pd)
    };
    let p = props2.properties;
    let core = f2.features;
    let anisotropy = core.sampler_anisotropy == vk::TRUE;
    let name = p.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if p.api_version < vk::API_VERSION_1_3 {
        return Err(format!("{name}: Vulkan {} < 1.3", version_string(p.api_version)));
    }
    if f13.dynamic_rendering == vk::FALSE || f13.synchronization2 == vk::FALSE {
        return Err(format!("{name}: lacks dynamicRendering or synchronization2"));
    }
    if f12.timeline_semaphore == vk::FALSE {
        return Err(format!("{name}: lacks timelineSemaphore"));
    }
    let queue_family = families
        .iter()
        .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS) && q.timestamp_valid_bits > 0)
        .ok_or_else(|| format!("{name}: no graphics queue with timestamps"))? as u32;
    let cstr = |s: &[std::ffi::c_char]| {
        // SAFETY: the driver fills these fixed arrays with NUL-terminated strings.
        unsafe { CStr::from_ptr(s.as_ptr()) }.to_string_lossy().into_owned()
    };
    let resolve_format = resolve_format(raw, pd, p.limits.framebuffer_color_sample_counts);
    let (supersample_blits, supersample_format, float_copy_blits) = supersampling(raw, pd, resolve_format, true);
    let info = DeviceInfo {
        name,
        kind: kind_rank(p.device_type).1.into(),
        driver: format!("{} {}", cstr(&driver.driver_name), cstr(&driver.driver_info)),
        api_version: version_string(p.api_version),
        timestamp_period_ns: p.limits.timestamp_period,
        max_image_dimension_2d: p.limits.max_image_dimension2_d,
        max_framebuffer: [p.limits.max_framebuffer_width, p.limits.max_framebuffer_height],
        max_sampler_anisotropy: if anisotropy { p.limits.max_sampler_anisotropy } else { 1.0 },
        max_sampler_lod_bias: p.limits.max_sampler_lod_bias,
        optimal_row_pitch_alignment: p.limits.optimal_buffer_copy_row_pitch_alignment.max(1),
        tessellation: core.tessellation_shader == vk::TRUE,
        max_tessellation_level: if core.tessellation_shader == vk::TRUE {
            p.limits.max_tessellation_generation_level
        } else {
            0
        },
        depth_clamp: core.depth_clamp == vk::TRUE,
        unified_memory: matches!(p.device_type, vk::PhysicalDeviceType::INTEGRATED_GPU | vk::PhysicalDeviceType::CPU),
        msaa_samples: {
            let counts = p.limits.framebuffer_color_sample_counts & p.limits.framebuffer_depth_sample_counts;
            (0..7).map(|b| 1u32 << b).filter(|&n| counts.contains(vk::SampleCountFlags::from_raw(n))).collect()
        },
        resolve_format,
        supersample_blits,
        supersample_format,
        float_copy_blits,
        unorm16_textures: {
            let filtered = vk::FormatFeatureFlags::SAMPLED_IMAGE | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
            // SAFETY: a query on a physical device of this instance.
            unsafe { raw.get_physical_device_format_properties(pd, vk::Format::R16G16B16A16_UNORM) }
                .optimal_tiling_features
                .contains(filtered)
        },
        restricted: DeviceRestrictions::default(),
        alpha_to_one: core.alpha_to_one == vk::TRUE,
        sample_rate_shading: core.sample_rate_shading == vk::TRUE,
        independent_blend: core.independent_blend == vk::TRUE,
        max_varying_locations: p.limits.max_vertex_output_components.min(p.limits.max_fragment_input_components) / 4,
    };
    Ok(Chosen {
        physical: pd,
        rank: kind_rank(p.device_type).0,
        queue_family,
        info,
        anisotropy,
        maintenance4: f13.maintenance4 == vk::TRUE,
    })
}

/// Picks the best qualifying device, or the first whose name contains `wanted`
/// (case-insensitive).
pub(super) fn choose(instance: &Instance, wanted: Option<&str>) -> Result<Chosen> {
    // SAFETY: enumeration on a live instance.
    let devices = unsafe { instance.raw.enumerate_physical_devices() }.map_err(vk_err("vkEnumeratePhysicalDevices"))?;
    if devices.is_empty() {
        return Err(Error::NoDevice(no_driver_message()));
    }
    let mut ok = Vec::new();
    let mut rejected = Vec::new();
    for pd in devices {
        match describe(instance, pd) {
            Ok(c) => ok.push(c),
            Err(why) => rejected.push(why),
        }
    }
    if let Some(w) = wanted {
        let w = w.to_lowercase();
        let names: Vec<String> = ok.iter().map(|c| c.info.name.clone()).collect();
        return ok.into_iter().find(|c| c.info.name.to_lowercase().contains(&w)).ok_or_else(|| {
            Error::NoDevice(format!("no Vulkan device matches `{w}`; available: {}", names.join(", ")))
        });
    }
    ok.sort_by_key(|c| c.rank);
    ok.into_iter()
        .next()
        .ok_or_else(|| Error::NoDevice(format!("no Vulkan 1.3 device qualifies: {}", rejected.join("; "))))
}

/// `chosen` with the capabilities `r` withholds taken away (before its device is created, so
/// a withheld feature is not enabled either).
pub(super) fn restrict(instance: &Instance, mut chosen: Chosen, r: DeviceRestrictions) -> Chosen {
    let info = &mut chosen.info;
    if r.float32_resolve && info.resolve_format == vk::Format::R32G32B32A32_SFLOAT {
        info.resolve_format = vk::Format::R16G16B16A16_SFLOAT;
    }
    (info.supersample_blits, info.supersample_format, info.float_copy_blits) =
        supersampling(&instance.raw, chosen.physical, info.resolve_format, !r.float32_filter);
    info.unorm16_textures &= !r.unorm16_textures;
    info.supersample_blits &= !r.supersample_blits;
    info.independent_blend &= !r.independent_blend;
    info.sample_rate_shading &= !r.sample_rate_shading;
    info.restricted = r;
    chosen
}

/// Creates the logical device with one graphics queue and the features lamina uses.
/// With `swapchain`, VK_KHR_swapchain is enabled (an error naming the device if it lacks it).
pub(super) fn create_device(instance: &Instance, chosen: &Chosen, swapchain: bool) -> Result<(ash::Device, vk::Queue)> {
    let priorities = [1.0];
    let queues =
        [vk::DeviceQueueCreateInfo::default().queue_family_index(chosen.queue_family).queue_priorities(&priorities)];
    let features = vk::PhysicalDeviceFeatures::default()
        .sampler_anisotropy(chosen.anisotropy)
        .tessellation_shader(chosen.info.tessellation)
        .depth_clamp(chosen.info.depth_clamp)
        .alpha_to_one(chosen.info.alpha_to_one)
        .sample_rate_shading(chosen.info.sample_rate_shading)
        .independent_blend(chosen.info.independent_blend);
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true)
        .maintenance4(chosen.maintenance4);
    let mut f12 = vk::PhysicalDeviceVulkan12Features::default().timeline_semaphore(true);
    let mut extensions = Vec::new();
    if swapchain {
        // SAFETY: plain enumeration on a physical device of this instance.
        let available = unsafe { instance.raw.enumerate_device_extension_properties(chosen.physical) }
            .map_err(vk_err("vkEnumerateDeviceExtensionProperties"))?;
        let name = ash::khr::swapchain::NAME;
        if !available.iter().any(|e| e.extension_name_as_c_str().is_ok_and(|n| n == name)) {
            return Err(Error::invalid("presentation", format!("{} offers no VK_KHR_swapchain", chosen.info.name)));
        }
        extensions.push(name.as_ptr());
    }
    let info = vk::DeviceCreateInfo::default()
        .enabled_extension_names(&extensions)
        .queue_create_infos(&queues)
        .enabled_features(&features)
        .push_next(&mut f13)
        .push_next(&mut f12);
    // SAFETY: the physical device belongs to this instance; features were checked in `describe`.
    let device =
        unsafe { instance.raw.create_device(chosen.physical, &info, None) }.map_err(vk_err("vkCreateDevice"))?;
    // SAFETY: family and index exist as requested above.
    let queue = unsafe { device.get_device_queue(chosen.queue_family, 0) };
    Ok((device, queue))
}
