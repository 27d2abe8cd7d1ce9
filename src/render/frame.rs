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
use super::gpu_scene::{CUBE_SAMPLER, GpuMesh, GpuScene};
use super::target::{OffscreenTarget, Outputs, Readback};
use super::variant::VariantKey;
use super::{RenderOptions, Renderer, ms_since, uniforms};
use crate::error::Result;
use crate::metrics::thread_cpu_ms;
use crate::scene::Scene;
use crate::vk::command::{Encoder, RenderPass};
use crate::vk::descriptor::{DescriptorSet, Resource, SetDesc};
use crate::vk::memory::{Buffer, BufferDesc};
use crate::vk::pipeline::Pipeline;
use crate::vk::query::QueryPool;
use crate::vk::{Context, SubmissionIndex};

/// How many frames the CPU may be ahead of the GPU.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// What one frame in flight owns.
pub(crate) struct FrameResources {
    uniforms: Buffer,
    transforms: Buffer,
    set: DescriptorSet,
    timestamps: QueryPool,
    /// The submission that last used these resources, and whether its time is wanted.
    in_flight: Option<(SubmissionIndex, bool)>,
    /// The transforms of a frame, staged (kept to reuse its memory).
    scratch: Vec<u8>,
}

/// The frames in flight of one prepared scene.
pub(crate) struct FrameRing {
    frames: Vec<FrameResources>,
    /// Objects the transform buffers have room for.
    capacity: usize,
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
            let timestamps = QueryPool::timestamps(&r.ctx, &format!("frame {i} timestamps"), 2)?;
            frames.push(FrameResources { uniforms, transforms, set, timestamps, in_flight: None, scratch: Vec::new() });
        }
        Ok(Self { frames, capacity })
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
    /// Names of the passes the frames recorded, in order.
    pub passes: Vec<&'static str>,
}

/// Waits for the frame that last used `f`, and returns its GPU time if it was timed.
fn retire_frame(ctx: &Context, f: &mut FrameResources) -> Result<Option<f64>> {
    let Some((index, timed)) = f.in_flight.take() else { return Ok(None) };
    ctx.wait(index)?;
    if !timed {
        return Ok(None);
    }
    Ok(Some(f.timestamps.elapsed_ms(0, 1)?.unwrap_or_else(|| panic!("timestamps of a finished frame are available"))))
}

impl Renderer {
    /// Renders `opts.warmup` untimed and `opts.frames` timed frames into `target`, reading
    /// the last one back into `readback`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_frames(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        ring: &mut FrameRing,
        target: &OffscreenTarget,
        readback: &Readback,
        opts: &RenderOptions,
    ) -> Result<FramesOut> {
        let total = opts.warmup + opts.frames;
        let mut cpu = Vec::with_capacity(opts.frames as usize);
        let mut gpu_ms = Vec::with_capacity(opts.frames as usize);
        let mut passes = Vec::new();
        let aspect = opts.width as f32 / opts.height as f32;
        for i in 0..total {
            let t0 = Instant::now();
            let f = &mut ring.frames[i as usize % FRAMES_IN_FLIGHT];
            gpu_ms.extend(retire_frame(&self.ctx, f)?);
            update_uniforms(f, scene, list, aspect)?;
            let t_record = thread_cpu_ms();
            let last = i + 1 == total;
            let outputs = Outputs { linear: last, inject_nan: opts.debug_inject_nan };
            let mut enc = Encoder::new(&self.ctx, "frame")?;
            passes = self.record_frame(&mut enc, f, scene, gpu, list, target, outputs);
            if last {
                // Step 6: readback, recorded after the timed work.
                readback.record(&mut enc, target);
            }
            let record_ms = thread_cpu_ms() - t_record;
            // submit_frame
            f.in_flight = Some((enc.submit()?, i >= opts.warmup));
            if i >= opts.warmup {
                cpu.push((ms_since(t0), record_ms));
            }
            let created = self.created_at();
            self.first_frame_ms.get_or_insert_with(|| ms_since(created));
        }
        for f in &mut ring.frames {
            gpu_ms.extend(retire_frame(&self.ctx, f)?);
        }
        let times = gpu_ms.into_iter().zip(cpu).map(|(g, (c, r))| (g, c, r)).collect();
        Ok(FramesOut { times, passes })
    }

    /// Records one frame: timestamps around the target's main pass. Returns the names of the
    /// passes recorded.
    #[allow(clippy::too_many_arguments)]
    fn record_frame<'a>(
        &'a self,
        enc: &mut Encoder<'a>,
        f: &'a FrameResources,
        scene: &Scene,
        gpu: &'a GpuScene,
        list: &'a DrawList,
        target: &'a OffscreenTarget,
        outputs: Outputs,
    ) -> Vec<&'static str> {
        enc.reset_queries(&f.timestamps, 0, 2);
        enc.write_timestamp(&f.timestamps, 0, vk::PipelineStageFlags2::TOP_OF_PIPE);
        target.begin(enc, outputs);
        let bg = scene.background;
        let mut colors = Vec::new();
        let mut passes = vec!["main"];
        {
            let mut pass = enc.render_pass(&target.pass(outputs, [bg.x, bg.y, bg.z, 1.0], &mut colors));
            self.record_batches(&mut pass, f, gpu, &list.opaque, outputs);
            if let (Some(sky), true) = (self.sky.get(&outputs), Renderer::sky_pass(scene)) {
                pass.set_pipeline(sky);
                pass.bind_set(0, &f.set);
                pass.draw(3, 0..1);
                passes.push("sky");
            }
            self.record_batches(&mut pass, f, gpu, &list.blended, outputs);
        }
        enc.write_timestamp(&f.timestamps, 1, vk::PipelineStageFlags2::BOTTOM_OF_PIPE);
        passes
    }

    /// Records `batches`, binding pipeline, sets and streams only when they change.
    fn record_batches<'a>(
        &'a self,
        pass: &mut RenderPass<'_, 'a>,
        f: &'a FrameResources,
        gpu: &'a GpuScene,
        batches: &[Batch],
        outputs: Outputs,
    ) {
        // One pipeline lookup per material, not per draw.
        let pipelines: Vec<Option<&'a Pipeline>> =
            gpu.materials.iter().map(|m| self.pipelines.get(&(m.key, outputs))).collect();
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
                // A new pipeline may read more streams than the last: bind the mesh again.
                bound = (Some(pipeline as *const Pipeline), None, None);
            }
            if bound.1 != Some(b.material) {
                pass.bind_set(1, &material.set);
                bound.1 = Some(b.material);
            }
            let mesh = &gpu.meshes[b.mesh];
            if bound.2 != Some(b.mesh) {
                bind_mesh(pass, pipeline, mesh, material.key);
                bound.2 = Some(b.mesh);
            }
            if b.mirrored != mirrored {
                let face = if b.mirrored { vk::FrontFace::CLOCKWISE } else { vk::FrontFace::COUNTER_CLOCKWISE };
                pass.set_front_face(face);
                mirrored = b.mirrored;
            }
            pass.draw_indexed(0..mesh.indices.count(), b.first..b.first + b.count);
        }
    }
}

/// Binds the per-vertex streams `pipeline` reads from `mesh` — consecutive bindings in one
/// command — and its indices. (The per-instance object stream is the frame's, bound once.)
fn bind_mesh<'a>(pass: &mut RenderPass<'_, 'a>, pipeline: &Pipeline, mesh: &'a GpuMesh, key: VariantKey) {
    let stream = |location: u32| {
        mesh.streams[location as usize]
            .as_ref()
            .unwrap_or_else(|| panic!("mesh lacks stream {location} for {}", key.name()))
    };
    // A run of consecutive locations, on the stack: no allocation per draw.
    let mut run = [stream(pipeline.streams()[0].binding); 8];
    let (mut first, mut len) = (0u32, 0usize);
    for s in pipeline.streams().iter().filter(|s| s.rate == vk::VertexInputRate::VERTEX) {
        if len > 0 && s.binding != first + len as u32 {
            pass.bind_vertex_buffers(first, &run[..len]);
            len = 0;
        }
        if len == 0 {
            first = s.binding;
        }
        run[len] = stream(s.binding);
        len += 1;
    }
    if len > 0 {
        pass.bind_vertex_buffers(first, &run[..len]);
    }
    pass.bind_index_buffer(&mesh.indices);
}

/// Step 4: camera and lights into the frame's uniform buffer, the drawn objects' transforms
/// into its object buffer (slot order = draw-list order, so instanced draws read runs).
fn update_uniforms(f: &mut FrameResources, scene: &Scene, list: &DrawList, aspect: f32) -> Result<()> {
    f.uniforms.write(0, &uniforms::frame_uniforms(scene, aspect))?;
    let eye = uniforms::eye(scene);
    // Staged in a buffer the frame keeps, so a frame allocates nothing here.
    f.scratch.clear();
    for &i in &list.order {
        uniforms::push_object_transform(&mut f.scratch, &scene.objects[i].transform, eye);
    }
    assert!(f.scratch.len() as u64 <= f.transforms.size(), "draw list larger than the object buffer");
    if !f.scratch.is_empty() {
        f.transforms.write(0, &f.scratch)?;
    }
    Ok(())
}
