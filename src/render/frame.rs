//! Steps 5 and 6 of a render: record and submit the frames, then read the target back.
//!
//! One frame is: attachments into attachment layouts; one dynamic-rendering scope with the
//! opaque batches, the sky (where no object wrote depth) and the blended batches (back to
//! front, no depth writes); timestamps around it all.

use std::time::Instant;

use ash::vk;

use super::draws::{Batch, DrawList};
use super::gpu_scene::GpuScene;
use super::target::{OffscreenTarget, Readback};
use super::variant::VariantKey;
use super::{RenderOptions, Renderer, ms_since};
use crate::error::Result;
use crate::scene::Scene;
use crate::vk::command::Timestamps;

/// What the frames produced.
pub(crate) struct FramesOut {
    /// (gpu_ms, cpu_ms, record_ms) per timed frame.
    pub times: Vec<(f64, f64, f64)>,
    pub rgba8: Vec<u8>,
    pub linear: Vec<f32>,
    /// GPU memory allocated while the frames ran.
    pub gpu_bytes: u64,
}

impl Renderer {
    pub(crate) fn run_frames(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        opts: &RenderOptions,
    ) -> Result<FramesOut> {
        let extent = [opts.width, opts.height];
        let target = OffscreenTarget::new(&self.ctx, extent)?;
        let resources = Readback::new(&self.ctx, extent).and_then(|rb| {
            match Timestamps::new(&self.ctx, opts.frames + opts.warmup) {
                Ok(ts) => Ok((rb, ts)),
                Err(e) => {
                    rb.destroy(&self.ctx);
                    Err(e)
                }
            }
        });
        let (readback, timestamps) = match resources {
            Ok(r) => r,
            Err(e) => {
                target.destroy(&self.ctx);
                return Err(e);
            }
        };
        let gpu_bytes = self.ctx.allocation_report().0;
        let result = self.submit_frames(scene, gpu, list, &target, &readback, &timestamps, opts);
        let pixels = result.and_then(|times| readback.read().map(|p| (p, times)));
        let _ = self.ctx.wait_idle();
        timestamps.destroy(&self.ctx);
        readback.destroy(&self.ctx);
        target.destroy(&self.ctx);
        let ((rgba8, linear), times) = pixels?;
        Ok(FramesOut { times, rgba8, linear, gpu_bytes })
    }

    /// Per frame: record_frame → submit_frame; returns (gpu_ms, cpu_ms, record_ms) of the
    /// timed frames: GPU time from timestamps, CPU time for record + submit + wait, and the
    /// recording alone.
    #[allow(clippy::too_many_arguments)]
    fn submit_frames(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        target: &OffscreenTarget,
        readback: &Readback,
        timestamps: &Timestamps,
        opts: &RenderOptions,
    ) -> Result<Vec<(f64, f64, f64)>> {
        let cmd = self.ctx.allocate_command_buffer("frame")?;
        let total = opts.warmup + opts.frames;
        let mut times = Vec::with_capacity(opts.frames as usize);
        let mut result = Ok(());
        for i in 0..total {
            let t0 = Instant::now();
            let mut record_ms = 0.0;
            result = self.ctx.begin(cmd).and_then(|_| {
                timestamps.begin(&self.ctx, cmd, i);
                self.record_frame(cmd, scene, gpu, list, target);
                timestamps.end(&self.ctx, cmd, i);
                record_ms = ms_since(t0);
                if i + 1 == total {
                    // Step 6: readback, recorded after the timed work.
                    readback.record(&self.ctx, cmd, target);
                }
                self.ctx.end_submit_wait(cmd)
            });
            let cpu_ms = ms_since(t0);
            if result.is_err() {
                break;
            }
            let created = self.created_at();
            self.first_frame_ms.get_or_insert_with(|| ms_since(created));
            match timestamps.read_ms(&self.ctx, i) {
                Ok(gpu_ms) if i >= opts.warmup => times.push((gpu_ms, cpu_ms, record_ms)),
                Ok(_) => {}
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        if result.is_err() {
            let _ = self.ctx.wait_idle();
        }
        self.ctx.free_command_buffer(cmd);
        result.map(|_| times)
    }

    /// Records the main pass: clear; opaque batches; sky; blended batches.
    fn record_frame(
        &self,
        cmd: vk::CommandBuffer,
        scene: &Scene,
        gpu: &GpuScene,
        list: &DrawList,
        target: &OffscreenTarget,
    ) {
        let d = &self.ctx.device;
        target.begin(&self.ctx, cmd);
        let [w, h] = target.extent;
        let bg = scene.background;
        let (colors, depth) = target.attachments([bg.x, bg.y, bg.z, 1.0]);
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width: w, height: h } };
        let info = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth);
        // Negative viewport height flips Y so +Y is up on screen, as in the lecture's GL
        // convention, keeping counter-clockwise front faces.
        let viewport =
            vk::Viewport { x: 0.0, y: h as f32, width: w as f32, height: -(h as f32), min_depth: 0.0, max_depth: 1.0 };
        // SAFETY: `cmd` is recording; attachments are in attachment layouts (target.begin).
        unsafe {
            d.cmd_begin_rendering(cmd, &info);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[area]);
            d.cmd_set_front_face(cmd, vk::FrontFace::COUNTER_CLOCKWISE);
        }
        self.record_batches(cmd, gpu, &list.opaque);
        if let (Some(sky), true) = (&self.sky, Renderer::sky_pass(scene)) {
            // SAFETY: the sky pipeline's layout is set 0 only; set 0 holds the environment.
            unsafe {
                d.cmd_set_front_face(cmd, vk::FrontFace::COUNTER_CLOCKWISE);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, sky.pipeline);
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, sky.layout, 0, &[gpu.frame_set], &[]);
                d.cmd_draw(cmd, 3, 1, 0, 0);
            }
        }
        // SAFETY: `cmd` is recording inside the rendering scope; record_batches assumes every
        // list starts counter-clockwise.
        unsafe { d.cmd_set_front_face(cmd, vk::FrontFace::COUNTER_CLOCKWISE) };
        self.record_batches(cmd, gpu, &list.blended);
        // SAFETY: matches cmd_begin_rendering above.
        unsafe { d.cmd_end_rendering(cmd) };
    }

    /// Records `batches`, binding pipeline, sets and streams only when they change.
    fn record_batches(&self, cmd: vk::CommandBuffer, gpu: &GpuScene, batches: &[Batch]) {
        let d = &self.ctx.device;
        let mut bound: (Option<VariantKey>, Option<usize>, Option<usize>) = (None, None, None);
        let mut mirrored = false;
        for b in batches {
            let material = &gpu.materials[b.material];
            let vp = &self.pipelines[&material.key];
            // SAFETY: all handles are live; sets match the pipeline layout; the mesh holds
            // every stream the variant reads (gpu_scene uploads them by the same keys).
            unsafe {
                if bound.0 != Some(material.key) {
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, vp.pipeline);
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        vp.layout,
                        0,
                        &[gpu.frame_set],
                        &[],
                    );
                    bound = (Some(material.key), None, None);
                }
                if bound.1 != Some(b.material) {
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        vp.layout,
                        1,
                        &[material.set],
                        &[],
                    );
                    bound.1 = Some(b.material);
                }
                let mesh = &gpu.meshes[b.mesh];
                if bound.2 != Some(b.mesh) {
                    for s in material.key.streams() {
                        let buf = mesh.streams[s.location as usize]
                            .as_ref()
                            .unwrap_or_else(|| panic!("mesh lacks stream {} for {}", s.location, material.key.name()));
                        d.cmd_bind_vertex_buffers(cmd, s.location, &[buf.raw], &[0]);
                    }
                    d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                    bound.2 = Some(b.mesh);
                }
                if b.mirrored != mirrored {
                    let face = if b.mirrored { vk::FrontFace::CLOCKWISE } else { vk::FrontFace::COUNTER_CLOCKWISE };
                    d.cmd_set_front_face(cmd, face);
                    mirrored = b.mirrored;
                }
                d.cmd_draw_indexed(cmd, mesh.index_count, b.count, 0, 0, b.first);
            }
        }
    }
}
