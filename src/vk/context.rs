//! The device and everything whose lifetime is the device's: the queue, the allocator, the
//! command-buffer pool, the timeline semaphore that counts finished submissions, and the
//! queue of objects waiting to be destroyed.
//!
//! # Deferred destruction
//!
//! A Vulkan object may only be destroyed once no pending command buffer uses it, and only the
//! GPU knows when that is. lamina counts submissions: the n-th one signals value n of one
//! timeline semaphore. Every resource type of this layer (buffers, images, samplers, sets,
//! pipelines, query pools) holds the shared device and, when dropped, hands its handles to
//! [`Shared::retire`] tagged with the newest submission so far. [`Context::maintain`] (called
//! after each submission and wait) destroys what the counter shows finished; the device's own
//! teardown waits for idle and destroys the rest. So dropping is always safe — a resource
//! cannot outlive the device (it holds it), and the GPU never sees a destroyed handle (a
//! command list borrows what it records until it is submitted).

use std::collections::VecDeque;
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocation, Allocator, AllocatorCreateDesc};

use super::device::{self, DeviceInfo};
use super::instance::{Instance, ValidationCounters};
use crate::error::{Error, Result, vk_err};

/// How to create a [`Context`].
#[derive(Clone, Debug, Default)]
pub(crate) struct ContextDesc {
    /// Enable the Khronos validation layer. `None`: `LAMINA_VALIDATION` decides, else on in
    /// debug builds and off in release builds.
    pub validation: Option<bool>,
    /// Substring of the device name to pick; `None`: `LAMINA_DEVICE`, else the best device.
    pub device: Option<String>,
    /// Enable the surface and swapchain extensions, so windows can be presented to.
    pub presentation: bool,
    /// Capabilities not to use, as if the device lacked them.
    pub restrictions: super::device::DeviceRestrictions,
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

/// A Vulkan object waiting for the GPU to finish with it.
pub(super) enum Garbage {
    Buffer(vk::Buffer, Allocation),
    Image(vk::Image, Vec<vk::ImageView>, Allocation),
    Sampler(vk::Sampler),
    SetLayout(vk::DescriptorSetLayout),
    DescriptorPool(vk::DescriptorPool),
    PipelineLayout(vk::PipelineLayout),
    Pipeline(vk::Pipeline),
    QueryPool(vk::QueryPool),
}

/// Command buffers of the one pool: free ones, and those a submission still uses. The pool
/// must be externally synchronised for allocation *and* recording, so an encoder holds this
/// lock from its first command to its submission.
pub(super) struct CommandBuffers {
    pool: vk::CommandPool,
    free: Vec<vk::CommandBuffer>,
    pending: VecDeque<(u64, vk::CommandBuffer)>,
}

/// What every object of this layer holds on to (through an `Arc`), so the device outlives
/// them all.
pub(super) struct Shared {
    // Field order is irrelevant: Drop destroys explicitly, in dependency order; `instance`
    // is dropped (messenger, then instance) after Drop::drop returns.
    pub(super) device: ash::Device,
    pub(super) instance: Instance,
    pub(super) physical: vk::PhysicalDevice,
    /// The graphics queue's family (presentation support is checked per surface).
    pub(super) queue_family: u32,
    queue: Mutex<vk::Queue>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    timeline: vk::Semaphore,
    /// The value the newest submission signals.
    submitted: AtomicU64,
    garbage: Mutex<VecDeque<(u64, Garbage)>>,
    commands: Mutex<CommandBuffers>,
    pub(super) info: DeviceInfo,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared {
    /// Queues `g` for destruction once every submission made so far has finished.
    pub(super) fn retire(&self, g: Garbage) {
        let after = self.submitted.load(Ordering::SeqCst);
        lock(&self.garbage).push_back((after, g));
    }

    /// The value of the newest submission the GPU has finished.
    fn completed(&self) -> Result<u64> {
        // SAFETY: the semaphore is a live timeline semaphore of this device.
        unsafe { self.device.get_semaphore_counter_value(self.timeline) }.map_err(vk_err("vkGetSemaphoreCounterValue"))
    }

    /// Destroys `g` now; the caller knows the GPU is done with it.
    fn destroy(&self, g: Garbage) {
        let d = &self.device;
        // SAFETY: `g` came through `retire`, and the submissions that could use it finished
        // (or the device is idle).
        unsafe {
            match g {
                Garbage::Buffer(b, a) => {
                    d.destroy_buffer(b, None);
                    self.free(a);
                }
                Garbage::Image(i, views, a) => {
                    for v in views {
                        d.destroy_image_view(v, None);
                    }
                    d.destroy_image(i, None);
                    self.free(a);
                }
                Garbage::Sampler(s) => d.destroy_sampler(s, None),
                Garbage::SetLayout(l) => d.destroy_descriptor_set_layout(l, None),
                Garbage::DescriptorPool(p) => d.destroy_descriptor_pool(p, None),
                Garbage::PipelineLayout(l) => d.destroy_pipeline_layout(l, None),
                Garbage::Pipeline(p) => d.destroy_pipeline(p, None),
                Garbage::QueryPool(q) => d.destroy_query_pool(q, None),
            }
        }
    }

    pub(super) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        lock(&self.allocator)
    }

    fn free(&self, a: Allocation) {
        if let Err(e) = self.allocator().free(a) {
            log::error!("freeing GPU memory failed: {e}");
        }
    }

    /// Gives `handle` a debug name, so validation messages name the object.
    pub(super) fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(cname) = std::ffi::CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&cname);
        // SAFETY: `handle` is a live object of this device; naming failure is harmless.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }
}

impl Drop for Shared {
    fn drop(&mut self) {
        // SAFETY: every object of this device is either retired (destroyed below once the
        // device is idle) or owned by the objects being torn down here; the order is the
        // reverse of creation: garbage, command pool, semaphore, allocator, device.
        unsafe {
            let _ = self.device.device_wait_idle();
            for (_, g) in std::mem::take(&mut *lock(&self.garbage)) {
                self.destroy(g);
            }
            let commands = lock(&self.commands);
            self.device.destroy_command_pool(commands.pool, None);
            drop(commands);
            self.device.destroy_semaphore(self.timeline, None);
        }
        let live = self.allocator().generate_report().allocations.len();
        if live > 0 {
            log::error!("{live} GPU allocations leaked at shutdown");
        }
        // SAFETY: dropped exactly once, here, before the device it allocates from.
        unsafe { ManuallyDrop::drop(&mut self.allocator) };
        // SAFETY: every child object of the device is gone.
        unsafe { self.device.destroy_device(None) };
    }
}

/// A finished submission's number: [`Context::wait`] blocks until the GPU has done it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct SubmissionIndex(pub(super) u64);

/// The device-level state every other `vk` object is created from. Cheap to clone.
#[derive(Clone)]
pub(crate) struct Context {
    pub(super) shared: Arc<Shared>,
}

impl Context {
    /// Creates the instance, picks a device and creates it with the allocator, the command
    /// pool and the timeline semaphore.
    pub fn new(desc: &ContextDesc) -> Result<Self> {
        let instance = Instance::new(desc.resolve_validation(), desc.presentation)?;
        let wanted = desc.device.clone().or_else(|| std::env::var("LAMINA_DEVICE").ok());
        let chosen = device::restrict(&instance, device::choose(&instance, wanted.as_deref())?, desc.restrictions);
        let (device, queue) = device::create_device(&instance, &chosen, desc.presentation)?;
        let debug_utils = instance.debug_utils().then(|| ash::ext::debug_utils::Device::new(&instance.raw, &device));
        let parts = Self::create_parts(&instance, &device, &chosen);
        let (allocator, pool, timeline) = match parts {
            Ok(p) => p,
            Err(e) => {
                // SAFETY: `create_parts` destroyed whatever it had created.
                unsafe { device.destroy_device(None) };
                return Err(e);
            }
        };
        let shared = Shared {
            device,
            instance,
            physical: chosen.physical,
            queue_family: chosen.queue_family,
            queue: Mutex::new(queue),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug_utils,
            timeline,
            submitted: AtomicU64::new(0),
            garbage: Mutex::new(VecDeque::new()),
            commands: Mutex::new(CommandBuffers { pool, free: Vec::new(), pending: VecDeque::new() }),
            info: chosen.info,
        };
        shared.set_name(pool, "lamina command pool");
        shared.set_name(queue, "lamina graphics queue");
        shared.set_name(timeline, "lamina submissions (timeline)");
        Ok(Self { shared: Arc::new(shared) })
    }

    /// The allocator, the command pool and the timeline semaphore; on failure destroys what
    /// it made.
    fn create_parts(
        instance: &Instance,
        device: &ash::Device,
        chosen: &device::Chosen,
    ) -> Result<(Allocator, vk::CommandPool, vk::Semaphore)> {
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: device.clone(),
            physical_device: chosen.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| Error::Alloc { name: "allocator".into(), source: e })?;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(chosen.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and family.
        let pool = unsafe { device.create_command_pool(&pool_info, None) }.map_err(vk_err("vkCreateCommandPool"))?;
        let mut timeline_info =
            vk::SemaphoreTypeCreateInfo::default().semaphore_type(vk::SemaphoreType::TIMELINE).initial_value(0);
        let info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline_info);
        // SAFETY: timeline semaphores were checked and enabled at device creation.
        match unsafe { device.create_semaphore(&info, None) } {
            Ok(timeline) => Ok((allocator, pool, timeline)),
            Err(r) => {
                // SAFETY: the pool has no command buffers yet.
                unsafe { device.destroy_command_pool(pool, None) };
                Err(Error::Vk { call: "vkCreateSemaphore", result: r })
            }
        }
    }

    /// Whether the surface and swapchain extensions are enabled.
    pub fn presentation_enabled(&self) -> bool {
        self.shared.instance.presentation_enabled()
    }

    /// Presents through the graphics queue (under its lock).
    pub(super) fn queue_present(
        &self,
        loader: &ash::khr::swapchain::Device,
        info: &vk::PresentInfoKHR<'_>,
    ) -> ash::prelude::VkResult<bool> {
        let queue = lock(&self.shared.queue);
        // SAFETY: the queue is externally synchronised by its lock; the caller's info points at
        // live semaphores and swapchains.
        unsafe { loader.queue_present(*queue, info) }
    }

    /// A number identifying this device among the live ones.
    pub fn id(&self) -> usize {
        Arc::as_ptr(&self.shared) as usize
    }

    /// The chosen device's description.
    pub fn info(&self) -> &DeviceInfo {
        &self.shared.info
    }

    /// Validation message counters (all zero when validation is off); they outlive the
    /// context.
    pub fn validation(&self) -> &Arc<ValidationCounters> {
        self.shared.instance.counters()
    }

    /// Whether the validation layer is on.
    pub fn validation_enabled(&self) -> bool {
        self.shared.instance.validation_enabled()
    }

    /// Bytes currently allocated through gpu-allocator, and the number of live allocations.
    /// Once a render's resources are dropped and [`Context::wait_idle`] has run, this must be
    /// `(0, 0)`: the leak check for memory.
    pub fn allocation_report(&self) -> (u64, usize) {
        let r = self.shared.allocator().generate_report();
        (r.total_allocated_bytes, r.allocations.len())
    }

    /// Whether `format` supports `features` with optimal tiling.
    pub fn format_supports(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        let s = &self.shared;
        // SAFETY: query on a physical device of this instance.
        let props = unsafe { s.instance.raw.get_physical_device_format_properties(s.physical, format) };
        props.optimal_tiling_features.contains(features)
    }

    /// Destroys what finished submissions no longer use and recycles their command buffers.
    pub fn maintain(&self) -> Result<()> {
        let done = self.shared.completed()?;
        let ready: Vec<Garbage> = {
            let mut garbage = lock(&self.shared.garbage);
            let n = garbage.iter().take_while(|(after, _)| *after <= done).count();
            garbage.drain(..n).map(|(_, g)| g).collect()
        };
        for g in ready {
            self.shared.destroy(g);
        }
        // Recycling can wait if an encoder is recording right now (it holds the pool).
        if let Ok(mut commands) = self.shared.commands.try_lock() {
            while commands.pending.front().is_some_and(|(s, _)| *s <= done) {
                if let Some((_, cmd)) = commands.pending.pop_front() {
                    commands.free.push(cmd);
                }
            }
        }
        Ok(())
    }

    /// Blocks until submission `index` has finished, then [`maintain`](Self::maintain)s.
    pub fn wait(&self, index: SubmissionIndex) -> Result<()> {
        let semaphores = [self.shared.timeline];
        let values = [index.0];
        let info = vk::SemaphoreWaitInfo::default().semaphores(&semaphores).values(&values);
        // SAFETY: the value was signalled by a successful submission (see `submit`).
        unsafe { self.shared.device.wait_semaphores(&info, u64::MAX) }.map_err(vk_err("vkWaitSemaphores"))?;
        self.maintain()
    }

    /// `vkDeviceWaitIdle` (under the queue's lock): unlike [`wait_idle`](Self::wait_idle),
    /// which waits for lamina's own submissions, this also covers presentation's semaphore
    /// waits — what a swapchain must be sure of before destroying its semaphores.
    pub fn device_wait_idle(&self) -> Result<()> {
        {
            let _queue = lock(&self.shared.queue);
            // SAFETY: every queue of the device (there is one) is held by the lock above.
            unsafe { self.shared.device.device_wait_idle() }.map_err(vk_err("vkDeviceWaitIdle"))?;
        }
        self.maintain()
    }

    /// Blocks until the GPU has finished everything submitted, then destroys all garbage.
    pub fn wait_idle(&self) -> Result<()> {
        let last = SubmissionIndex(self.shared.submitted.load(Ordering::SeqCst));
        self.wait(last)
    }

    /// Locks the command pool and begins a primary command buffer (a recycled one or a new
    /// one). The lock is the pool's external synchronisation and is held, by the encoder,
    /// until the buffer is submitted or released.
    ///
    /// # Panics
    /// If an encoder is already recording on this context: a second one would deadlock.
    pub(super) fn begin_commands(&self, name: &str) -> Result<(MutexGuard<'_, CommandBuffers>, vk::CommandBuffer)> {
        let mut commands = match self.shared.commands.try_lock() {
            Ok(g) => g,
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => {
                panic!("a command encoder is already recording on this context; record one at a time")
            }
        };
        let cmd = match commands.free.pop() {
            Some(c) => c,
            None => {
                let info = vk::CommandBufferAllocateInfo::default()
                    .command_pool(commands.pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1);
                // SAFETY: the pool is owned by this device and guarded by the lock.
                unsafe { self.shared.device.allocate_command_buffers(&info) }
                    .map_err(vk_err("vkAllocateCommandBuffers"))?[0]
            }
        };
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: `cmd` is free (never submitted, or its submission finished) and the pool
        // lock is held.
        let begun = unsafe {
            self.shared
                .device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .and_then(|_| self.shared.device.begin_command_buffer(cmd, &begin))
        };
        if let Err(r) = begun {
            commands.free.push(cmd);
            return Err(Error::Vk { call: "vkBeginCommandBuffer", result: r });
        }
        self.shared.set_name(cmd, name);
        Ok((commands, cmd))
    }

    /// Returns an unsubmitted command buffer to the free list (a recording that was dropped
    /// or failed).
    pub(super) fn release_commands(&self, mut commands: MutexGuard<'_, CommandBuffers>, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording and was never submitted; ending it makes it resettable.
        let _ = unsafe { self.shared.device.end_command_buffer(cmd) };
        commands.free.push(cmd);
    }

    /// Ends `cmd` and submits it, waiting on and signalling the given binary semaphores (a
    /// swapchain's acquire and present), and signalling the timeline with the next
    /// submission index.
    pub(super) fn submit_commands(
        &self,
        mut commands: MutexGuard<'_, CommandBuffers>,
        cmd: vk::CommandBuffer,
        waits: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signals: &[vk::Semaphore],
    ) -> Result<SubmissionIndex> {
        let s = &self.shared;
        // SAFETY: `cmd` is recording (begun by `begin_commands`).
        if let Err(r) = unsafe { s.device.end_command_buffer(cmd) } {
            commands.free.push(cmd);
            return Err(Error::Vk { call: "vkEndCommandBuffer", result: r });
        }
        let queue = lock(&s.queue);
        let value = s.submitted.load(Ordering::SeqCst) + 1;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let wait_infos: Vec<_> = waits
            .iter()
            .map(|&(sem, stage)| vk::SemaphoreSubmitInfo::default().semaphore(sem).stage_mask(stage))
            .collect();
        let mut signal_infos: Vec<_> = signals
            .iter()
            .map(|&sem| {
                vk::SemaphoreSubmitInfo::default().semaphore(sem).stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
            })
            .collect();
        signal_infos.push(
            vk::SemaphoreSubmitInfo::default()
                .semaphore(s.timeline)
                .value(value)
                .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
        );
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&cmds)
            .wait_semaphore_infos(&wait_infos)
            .signal_semaphore_infos(&signal_infos)];
        // SAFETY: the queue is externally synchronised by its lock; everything `cmd` records
        // is alive (the command list borrowed it until now, and dropping it later retires it
        // behind this submission).
        let result = unsafe { s.device.queue_submit2(*queue, &submit, vk::Fence::null()) };
        match result {
            Ok(()) => {
                s.submitted.store(value, Ordering::SeqCst);
                commands.pending.push_back((value, cmd));
                Ok(SubmissionIndex(value))
            }
            Err(r) => {
                // A failed submission leaves nothing pending: the buffer can be reused.
                commands.free.push(cmd);
                Err(Error::Vk { call: "vkQueueSubmit2", result: r })
            }
        }
    }

    /// Opens a debug label region in `cmd` (shown by RenderDoc; no-op without debug utils).
    pub(super) fn begin_label(&self, cmd: vk::CommandBuffer, label: &str) {
        let (Some(du), Ok(name)) = (&self.shared.debug_utils, std::ffi::CString::new(label)) else { return };
        let info = vk::DebugUtilsLabelEXT::default().label_name(&name);
        // SAFETY: `cmd` is recording.
        unsafe { du.cmd_begin_debug_utils_label(cmd, &info) };
    }

    /// Closes the region [`begin_label`](Self::begin_label) opened.
    pub(super) fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(du) = &self.shared.debug_utils {
            // SAFETY: `cmd` is recording and a label is open (labels come in pairs).
            unsafe { du.cmd_end_debug_utils_label(cmd) };
        }
    }

    /// Gives `handle` a debug name.
    pub(super) fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        self.shared.set_name(handle, name);
    }

    /// The raw device, for the other modules of this layer only.
    pub(super) fn device(&self) -> &ash::Device {
        &self.shared.device
    }

    /// The queue, locked, for presentation.
    #[allow(dead_code)]
    pub(super) fn queue(&self) -> MutexGuard<'_, vk::Queue> {
        lock(&self.shared.queue)
    }
}
