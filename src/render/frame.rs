//! Steps 4 and 5 of a render, once per frame: `update_uniforms` → `record_frame` →
//! `submit_frame`, with [`FRAMES_IN_FLIGHT`] frames overlapping.
//!
//! Each frame in flight has its own [`FrameResources`]: the per-frame uniform buffer, the
//! object-transform buffer, the set 0 that binds them (with the environment) and two
//! timestamps. A frame waits only for the frame that last used its resources — never for the
//! whole device — so the CPU records frame n + 1 while the GPU renders frame n.
//!
//! One frame is: the target's attachments into attachment layouts; one render pass with the
//! opaque batches, the sky (where no object wrote depth) and the blended batches (back to
//! front, no depth writes); timestamps around it all; on the last frame, the readback.

use std::time::Instant;

use ash::vk;

use super::constants::{set0, stream};
use super::draws::{Batch, DrawList};
use super::gpu_scene::{CUBE_SAMPLER, GpuScene, MeshPool};
use super::shadow::{self, ShadowBatch, ShadowMaps, ShadowPlan, ShadowView, SlotUniform};
use super::target::{Aux, OffscreenTarget, Outputs, Readback};
use super::{RenderOptions, Renderer, ms_since, uniforms};
use crate::error::Result;
use crate::metrics::thread_cpu_ms;
use crate::scene::{MAX_LIGHTS, Scene};
use crate::vk::command::{DepthAttachment, Encoder, RenderPass, RenderPassDesc};
use crate::vk::conv::ImageUse;
use crate::vk::descriptor::{DescriptorSet, Resource, SetDesc};
use crate::vk::memory::{Buffer, BufferDesc};
use crate::vk::pipeline::Pipeline;
use crate::vk::query::QueryPool;
use crate::vk::swapchain::Acquired;
use crate::vk::{Context, SubmissionIndex};

/// How many frames the CPU may be ahead of the GPU.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// Timestamps a frame can write: its start, and the end of each pass (the main pass, and up
/// to 6 shadow passes for each light).
const TIMESTAMPS: u32 = 2 + 6 * MAX_LIGHTS as u32;

/// What one frame in flight owns.
pub(crate) struct FrameResources {
    uniforms: Buffer,
    transforms: Buffer,
    set: DescriptorSet,
    timestamps: QueryPool,
    /// The submission that last used these resources, and whether its time is wanted.
    in_flight: Option<(SubmissionIndex, bool)>,
    /// The passes that submission recorded, in order: pass k ends at timestamp k + 1.
    labels: Vec<String>,
    /// The transforms of a frame, staged (kept to reuse its memory).
    scratch: Vec<u8>,
}

/// The frames in flight of one prepared scene.
pub(crate) struct FrameRing {
    frames: Vec<FrameResources>,
    /// Objects the transform buffers have room for.
    capacity: usize,
    /// The slot the next frame uses (kept across renders: presented frames are one per call
    /// and still alternate).
    next: usize,
}

impl FrameRing {
    /// Resources for [`FRAMES_IN_FLIGHT`] frames, with transform buffers for `capacity`
    /// objects.
    pub fn new(r: &Renderer, capacity: usize, gpu: &GpuScene) -> Result<Self> {
        let capacity = capacity.max(1);
        let ubo = BufferDesc::cpu_to_gpu(uniforms::FRAME_UNIFORMS_SIZE as u64, vk::BufferUsageFlags::UNIFORM_BUFFER);
        let slots = (capacity * uniforms::OBJECT_TRANSFORM_SIZE) as u64;
        // Read as a per-instance vertex stream (see `VertexStream`), not as a storage buffer.
        let objects = BufferDesc::cpu_to_gpu(slots, vk::BufferUsageFlags::VERTEX_BUFFER);
        let mut buffers = Vec::with_capacity(FRAMES_IN_FLIGHT);
        for i in 0..FRAMES_IN_FLIGHT {
            let u = r.ctx.create_buffer(&format!("frame {i} uniforms"), &ubo)?;
            let t = r.ctx.create_buffer(&format!("frame {i} object transforms"), &objects)?;
            buffers.push((u, t));
        }
        let env_sampler = &r.samplers[&CUBE_SAMPLER];
        let descs: Vec<SetDesc<'_>> = buffers
            .iter()
            .enumerate()
            .map(|(i, (u, _))| SetDesc {
                name: format!("set 0 (frame {i})"),
                layout: &r.frame_layout,
                writes: vec![
                    (set0::FRAME_UNIFORMS, Resource::Uniform(u)),
                    (set0::ENVIRONMENT, Resource::Texture(&gpu.environment, env_sampler)),
                ],
            })
            .collect();
        let sets = r.ctx.create_sets("frame sets", &descs)?;
        let mut frames = Vec::with_capacity(FRAMES_IN_FLIGHT);
        for (i, ((uniforms, transforms), set)) in buffers.into_iter().zip(sets).enumerate() {
            let timestamps = QueryPool::timestamps(&r.ctx, &format!("frame {i} timestamps"), TIMESTAMPS)?;
            frames.push(FrameResources {
                uniforms,
                transforms,
                set,
                timestamps,
                in_flight: None,
                labels: Vec::new(),
                scratch: Vec::new(),
            });
        }
        Ok(Self { frames, capacity, next: 0 })
    }

    /// The slot the next frame will use.
    pub fn next_slot(&self) -> usize {
        self.next
    }

    /// Waits for the submission that last used slot `slot` (before its acquire semaphore
    /// is reused), keeping its GPU times for the next frame's stats.
    pub fn retire_slot(&mut self, ctx: &Context, slot: usize) -> Result<Option<FrameGpu>> {
        retire_frame(ctx, &mut self.frames[slot])
    }

    /// Objects the transform buffers have room for.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

/// Per timed frame: GPU ms (timestamps), CPU ms (waiting for the frame's resources,
/// updating, recording and submitting) and recording ms.
pub(crate) type FrameTimes = Vec<(f64, f64, f64)>;

/// What the frames produced besides pixels.
pub(crate) struct FramesOut {
    pub times: FrameTimes,
    /// Names of the passes the frames recorded (`shadow`, `main`, `sky`), in order of first
    /// appearance.
    pub passes: Vec<String>,
    /// Per timed frame, the GPU ms of each pass it recorded.
    pub pass_times: Vec<Vec<(String, f64)>>,
    /// Shadow maps rendered and reused (not rendered: unchanged), over all frames.
    pub shadow_maps: (u32, u32),
    /// Casters drawn into the maps when they are rendered, summed over their layers.
    pub shadow_casters: u32,
}

/// A finished frame's GPU time and the time of each of its passes.
pub(crate) type FrameGpu = (f64, Vec<(String, f64)>);

/// Waits for the frame that last used `f`, and returns its GPU times if it was timed.
fn retire_frame(ctx: &Context, f: &mut FrameResources) -> Result<Option<FrameGpu>> {
    let Some((index, timed)) = f.in_flight.take() else { return Ok(None) };
    ctx.wait(index)?;
    if !timed {
        return Ok(None);
    }
    let at = |a: usize, b: usize| -> Result<f64> {
        let ms = f.timestamps.elapsed_ms(a as u32, b as u32)?;
        Ok(ms.unwrap_or_else(|| panic!("timestamps of a finished frame are available")))
    };
    let total = at(0, f.labels.len())?;
    let passes = f.labels.iter().enumerate().map(|(k, l)| Ok((l.clone(), at(k, k + 1)?))).collect::<Result<_>>()?;
    Ok(Some((total, passes)))
}

/// What the frames of one render draw: the scene, its resident part, the draw list, the
/// shadow work, and where the pixels go.
pub(crate) struct FrameInputs<'a> {
    pub scene: &'a Scene,
    pub gpu: &'a GpuScene,
    pub list: &'a DrawList,
    pub plan: &'a ShadowPlan,
    pub target: &'a OffscreenTarget,
    pub destination: Destination<'a>,
}

/// Where the last frame's pixels go.
pub(crate) enum Destination<'a> {
    /// Copied to host memory; every frame is waited for before `run_frames` returns.
    Readback(&'a Readback),
    /// Blitted to an acquired swapchain image (and, with a buffer, copied into it for a
    /// screenshot); the frame is left in flight.
    Present(&'a Acquired, Option<&'a Buffer>),
}

impl Renderer {
    /// Renders `opts.warmup` untimed and `opts.frames` timed frames into `target`, reading
    /// the last one back into `readback`. `maps` holds the shadow maps of `plan` (none when no
    /// light casts shadows); a map is rendered only when its content key changed.
    pub(crate) fn run_frames(
        &mut self,
        inputs: &FrameInputs<'_>,
        ring: &mut FrameRing,
        mut maps: Option<&mut ShadowMaps>,
        opts: &RenderOptions,
    ) -> Result<FramesOut> {
        let total = opts.warmup + opts.frames;
        let mut cpu = Vec::with_capacity(opts.frames as usize);
        let mut gpu_times = Vec::with_capacity(opts.frames as usize);
        let mut passes = Vec::new();
        let mut shadow_maps = (0, 0);
        let slots = shadow::slot_uniforms(&inputs.plan.fits);
        let outputs_of = |aux: Aux| Outputs {
            aux,
            inject_nan: opts.debug_inject_nan,
            parallax_uv: opts.debug_parallax_uv,
            shading_normal: opts.debug_shading_normal,
            samples: inputs.target.samples(),
            sample_shading: opts.sample_shading,
            supersample: inputs.target.supersample(),
        };
        // Each material's pipeline, looked up once per render, not once per frame: for the
        // frames that write the colour target alone and for the one that also writes the
        // second output.
        let read_back = match inputs.destination {
            Destination::Readback(_) => opts.read_back_aux(self.ctx.info()),
            Destination::Present(..) => Aux::None,
        };
        let tables = [Aux::None, read_back].map(|aux| {
            let o = outputs_of(aux);
            inputs.gpu.materials.iter().map(|m| self.pipelines.get(&(m.key, o))).collect::<Vec<_>>()
        });
        let mut first_frame_ms = None;
        for i in 0..total {
            let t0 = Instant::now();
            let slot = ring.next;
            ring.next = (slot + 1) % FRAMES_IN_FLIGHT;
            let f = &mut ring.frames[slot];
            let finished = f.in_flight.is_some();
            gpu_times.extend(retire_frame(&self.ctx, f)?);
            if finished {
                first_frame_ms.get_or_insert_with(|| ms_since(self.created_at()));
            }
            // The viewport's size in drawn pixels (tessellation levels are set in them).
            update_uniforms(f, inputs.scene, inputs.list, inputs.target.drawn_extent(), &slots)?;
            // Which maps this frame renders: those not already holding what the plan wants.
            let mut render = vec![false; inputs.plan.fits.len()];
            if let Some(m) = maps.as_deref_mut() {
                for (k, key) in inputs.plan.keys.iter().enumerate() {
                    render[k] = !opts.draw.reuse_shadow_maps || m.contents[k] != Some(*key);
                    m.contents[k] = Some(*key);
                    if render[k] { shadow_maps.0 += 1 } else { shadow_maps.1 += 1 }
                }
            }
            let t_record = thread_cpu_ms();
            let last = i + 1 == total;
            // The second output only where it is read back.
            let outputs = outputs_of(if last { read_back } else { Aux::None });
            let mut enc = Encoder::new(&self.ctx, "frame")?;
            let pipelines = &tables[usize::from(last)];
            let labels = self.record_frame(&mut enc, f, inputs, maps.as_deref(), &render, (outputs, pipelines));
            let mut waits = Vec::new();
            let mut signals = Vec::new();
            if last {
                // Step 6: readback or presentation, recorded after the timed work.
                match inputs.destination {
                    Destination::Readback(readback) => readback.record(&mut enc, inputs.target),
                    Destination::Present(acquired, screenshot) => {
                        enc.present_blit(inputs.target.color(), acquired.image, acquired.extent, screenshot);
                        waits.push((acquired.ready, vk::PipelineStageFlags2::ALL_TRANSFER));
                        signals.push(acquired.rendered);
                    }
                }
            }
            let record_ms = thread_cpu_ms() - t_record;
            // submit_frame
            f.in_flight = Some((enc.submit_with(&waits, &signals)?, i >= opts.warmup));
            // The passes of every frame, in order of first appearance.
            let mut names: Vec<String> =
                labels.iter().map(|l| if l.starts_with("shadow") { "shadow".into() } else { l.clone() }).collect();
            if Renderer::sky_pass(inputs.scene) {
                names.push("sky".into());
            }
            for n in names {
                if !passes.contains(&n) {
                    passes.push(n);
                }
            }
            f.labels = labels;
            if i >= opts.warmup {
                cpu.push((ms_since(t0), record_ms));
            }
        }
        if let Destination::Readback(_) = inputs.destination {
            for k in 0..FRAMES_IN_FLIGHT {
                // Oldest first: the frame after the last one submitted is the oldest.
                let f = &mut ring.frames[(ring.next + k) % FRAMES_IN_FLIGHT];
                let finished = f.in_flight.is_some();
                gpu_times.extend(retire_frame(&self.ctx, f)?);
                if finished {
                    first_frame_ms.get_or_insert_with(|| ms_since(self.created_at()));
                }
            }
        }
        // The end of the renderer's first frame, as the host sees it: when the wait for it
        // returned (a presented frame's wait comes when its slot is reused).
        if self.first_frame_ms.is_none() {
            self.first_frame_ms = first_frame_ms;
        }
        let (gpu_ms, pass_times): (Vec<f64>, Vec<_>) = gpu_times.into_iter().unzip();
        let times = gpu_ms.into_iter().zip(cpu).map(|(g, (c, r))| (g, c, r)).collect();
        Ok(FramesOut { times, passes, pass_times, shadow_maps, shadow_casters: 0 })
    }

    /// Records one frame: the shadow passes of the maps in `render`, then the target's main
    /// pass, each followed by a timestamp. Returns the labels of the passes recorded.
    fn record_frame<'a>(
        &'a self,
        enc: &mut Encoder<'a>,
        f: &'a FrameResources,
        inputs: &FrameInputs<'a>,
        maps: Option<&'a ShadowMaps>,
        render: &[bool],
        (outputs, pipelines): (Outputs, &[Option<&'a Pipeline>]),
    ) -> Vec<String> {
        let (scene, gpu, list, target) = (inputs.scene, inputs.gpu, inputs.list, inputs.target);
        enc.reset_queries(&f.timestamps, 0, TIMESTAMPS);
        enc.write_timestamp(&f.timestamps, 0, vk::PipelineStageFlags2::TOP_OF_PIPE);
        let mut labels = Vec::new();
        if let Some(maps) = maps {
            for (k, fit) in inputs.plan.fits.iter().enumerate().filter(|(k, _)| render[*k]) {
                let image = &maps.images[k];
                // After the last frame's lookups (or from nothing, the first time).
                enc.discard_into(image, &[ImageUse::Sampled], ImageUse::DepthTarget);
                for (view, batches) in fit.views.iter().zip(&inputs.plan.batches[k]) {
                    self.record_shadow_view(enc, f, gpu, image, view, batches);
                    labels.push(view.label.clone());
                    enc.write_timestamp(&f.timestamps, labels.len() as u32, vk::PipelineStageFlags2::BOTTOM_OF_PIPE);
                }
                enc.transition(image, ImageUse::DepthTarget, ImageUse::Sampled);
            }
        }
        target.begin(enc, outputs);
        let bg = scene.background;
        let mut colors = Vec::new();
        {
            let mut pass = enc.render_pass(&target.pass(outputs, [bg.x, bg.y, bg.z, 1.0], &mut colors));
            let shadow_set = maps.map(|m| &m.set);
            self.record_batches(&mut pass, f, gpu, shadow_set, &list.opaque, pipelines);
            if let (Some(sky), true) = (self.sky.get(&outputs), Renderer::sky_pass(scene)) {
                pass.set_pipeline(sky);
                pass.bind_set(0, &f.set);
                pass.draw(3, 0..1);
            }
            self.record_batches(&mut pass, f, gpu, shadow_set, &list.blended, pipelines);
        }
        target.end(enc, outputs);
        labels.push("main".into());
        enc.write_timestamp(&f.timestamps, labels.len() as u32, vk::PipelineStageFlags2::BOTTOM_OF_PIPE);
        labels
    }

    /// Records one shadow pass: `view`'s layer of `image` cleared to the far plane, then its
    /// caster draws.
    fn record_shadow_view<'a>(
        &'a self,
        enc: &mut Encoder<'a>,
        f: &'a FrameResources,
        gpu: &'a GpuScene,
        image: &'a crate::vk::memory::Image,
        view: &ShadowView,
        batches: &[ShadowBatch],
    ) {
        let desc = RenderPassDesc {
            label: "shadow pass",
            colors: &[],
            depth: Some(DepthAttachment { image, layer: view.layer, clear: Some(1.0), store: true }),
        };
        let mut pass = enc.render_pass(&desc);
        let matrix: Vec<u8> = view.view_proj.to_cols_array().iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut bound: (Option<*const Pipeline>, Option<usize>, Option<usize>) = (None, None, None);
        for b in batches {
            let key = b.masked.map(|m| gpu.materials[m].key);
            let pipeline = self.shadow_pipelines.get(&key).unwrap_or_else(|| panic!("no shadow pipeline for {key:?}"));
            if bound.0 != Some(pipeline as *const Pipeline) {
                pass.set_pipeline(pipeline);
                pass.bind_set(0, &f.set);
                pass.push_constants(&matrix);
                if bound.0.is_none() {
                    pass.bind_vertex_buffers(stream::OBJECT, &[&f.transforms]);
                }
                bound = (Some(pipeline as *const Pipeline), None, bound.2);
            }
            if let Some(m) = b.masked.filter(|m| bound.1 != Some(*m)) {
                pass.bind_set(1, &gpu.materials[m].set);
                bound.1 = Some(m);
            }
            let mesh = &gpu.meshes[b.mesh];
            if bound.2 != Some(mesh.pool) {
                bind_pool(&mut pass, &gpu.pools[mesh.pool]);
                bound.2 = Some(mesh.pool);
            }
            pass.draw_indexed(mesh.part, b.first..b.first + b.count);
        }
    }

    /// Records `batches`, binding pipeline, sets and streams only when they change.
    fn record_batches<'a>(
        &'a self,
        pass: &mut RenderPass<'_, 'a>,
        f: &'a FrameResources,
        gpu: &'a GpuScene,
        shadow_set: Option<&'a DescriptorSet>,
        batches: &[Batch],
        pipelines: &[Option<&'a Pipeline>],
    ) {
        let mut bound: (Option<*const Pipeline>, Option<usize>, Option<usize>) = (None, None, None);
        let mut mirrored = false;
        pass.set_front_face(vk::FrontFace::COUNTER_CLOCKWISE);
        for b in batches {
            let material = &gpu.materials[b.material];
            let pipeline =
                pipelines[b.material].unwrap_or_else(|| panic!("no pipeline was prepared for {}", material.key.name()));
            if bound.0 != Some(pipeline as *const Pipeline) {
                pass.set_pipeline(pipeline);
                if bound.0.is_none() {
                    // Every pipeline shares the set-0 layout, so set 0 stays bound across
                    // pipeline changes (Vulkan's pipeline-layout compatibility); vertex
                    // buffers do not depend on the pipeline at all.
                    pass.bind_set(0, &f.set);
                    pass.bind_vertex_buffers(stream::OBJECT, &[&f.transforms]);
                }
                // The bound pool stays: it binds every stream it has, whatever the pipeline
                // reads, and vertex buffers are not pipeline state.
                bound = (Some(pipeline as *const Pipeline), None, bound.2);
            }
            if bound.1 != Some(b.material) {
                if material.key.has_shadows() {
                    // Set 2 follows set 1's layout in compatibility, so it is bound again
                    // whenever set 1 is: both in one command.
                    pass.bind_sets(1, &[&material.set, shadow_set.expect("a variant with shadows and no shadow maps")]);
                } else {
                    pass.bind_set(1, &material.set);
                }
                bound.1 = Some(b.material);
            }
            let mesh = &gpu.meshes[b.mesh];
            if bound.2 != Some(mesh.pool) {
                bind_pool(pass, &gpu.pools[mesh.pool]);
                bound.2 = Some(mesh.pool);
            }
            if b.mirrored != mirrored {
                let face = if b.mirrored { vk::FrontFace::CLOCKWISE } else { vk::FrontFace::COUNTER_CLOCKWISE };
                pass.set_front_face(face);
                mirrored = b.mirrored;
            }
            pass.draw_indexed(mesh.part, b.first..b.first + b.count);
        }
    }
}

/// Binds every stream `pool` has — runs of consecutive locations in one command each — and
/// its indices: whatever a pipeline reads of them, a pool is bound once for all its meshes.
/// (The per-instance object stream is the frame's, bound once.)
fn bind_pool<'a>(pass: &mut RenderPass<'_, 'a>, pool: &'a MeshPool) {
    let positions = pool.streams[stream::POSITION as usize].as_ref().expect("a pool has positions");
    // A run of consecutive locations, on the stack: no allocation per bind.
    let mut run = [positions; 5];
    let (mut first, mut len) = (0u32, 0usize);
    for (location, buffer) in pool.streams.iter().enumerate() {
        if let Some(b) = buffer {
            if len == 0 {
                first = location as u32;
            }
            run[len] = b;
            len += 1;
        } else if len > 0 {
            pass.bind_vertex_buffers(first, &run[..len]);
            len = 0;
        }
    }
    if len > 0 {
        pass.bind_vertex_buffers(first, &run[..len]);
    }
    pass.bind_index_buffer(&pool.indices);
}

/// Step 4: camera and lights into the frame's uniform buffer, the drawn objects' transforms
/// into its object buffer (slot order = draw-list order, so instanced draws read runs).
fn update_uniforms(
    f: &mut FrameResources,
    scene: &Scene,
    list: &DrawList,
    extent: [u32; 2],
    shadows: &[SlotUniform; MAX_LIGHTS],
) -> Result<()> {
    f.uniforms.write(0, &uniforms::frame_uniforms(scene, extent, shadows))?;
    let eye = uniforms::eye(scene);
    // Staged in a buffer the frame keeps, so a frame allocates nothing here.
    f.scratch.clear();
    for &i in &list.order {
        let o = &scene.objects[i];
        uniforms::push_object_transform(&mut f.scratch, &o.transform, eye, o.receives_shadows);
    }
    assert!(f.scratch.len() as u64 <= f.transforms.size(), "draw list larger than the object buffer");
    if !f.scratch.is_empty() {
        f.transforms.write(0, &f.scratch)?;
    }
    Ok(())
}
