//! lamina as an engine's backend module: the engine owns the window and the event loop
//! (winit here), lamina owns the surface, the swapchain and the frames.
//!
//! The whole contract is four calls:
//!   1. `Renderer::new` with `presentation: true` (surface and swapchain extensions);
//!   2. `renderer.prepare(scene, shading)`: upload once, keep resident;
//!   3. `renderer.create_window_target(window, size, mode)` with an `Arc` of the window;
//!   4. per frame: update what moved (`prepared.set_camera`, `set_transform`, ...), then
//!      `renderer.present(&mut prepared, &mut target)`; on a resize, `target.resize(w, h)`.
//!
//! Here the `normal-tangent` scene's tiled cube turns under a sun. `cargo run --release --example
//! engine_window` opens a window until it is closed; `-- --frames N` presents N frames and
//! exits (the test suite runs it that way under Xvfb).

use std::sync::Arc;

use glam::DMat4;
use lamina::scene::builtin;
use lamina::{PreparedScene, PresentMode, Renderer, RendererConfig, Shading, WindowTarget};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

/// The engine's side: its window, and lamina's objects next to it.
struct Engine {
    renderer: Renderer,
    prepared: PreparedScene,
    window: Option<Arc<Window>>,
    target: Option<WindowTarget>,
    frames_left: Option<u64>,
    frame: u64,
    /// The cube's transform as the scene placed it.
    base: DMat4,
    error: Option<lamina::Error>,
}

impl ApplicationHandler for Engine {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes().with_title("lamina: engine window example");
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => {
                self.error = Some(lamina::Error::invalid("window", e.to_string()));
                return event_loop.exit();
            }
        };
        let size = window.inner_size();
        // lamina keeps an Arc of the window, so its surface can never outlive it.
        match self.renderer.create_window_target(window.clone(), [size.width, size.height], PresentMode::Fifo) {
            Ok(t) => self.target = Some(t),
            Err(e) => {
                self.error = Some(e);
                return event_loop.exit();
            }
        }
        window.request_redraw();
        self.window = Some(window);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            // The engine tells lamina the new size; the swapchain follows before the next frame.
            WindowEvent::Resized(size) => {
                if let Some(t) = &mut self.target {
                    t.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => {
                let Some(target) = &mut self.target else { return };
                // The engine's update: turn the cube (object 0) about its own axis.
                self.frame += 1;
                let spin = self.base * DMat4::from_rotation_y(self.frame as f64 * 0.02);
                let step = self.prepared.set_transform_f64(0, spin);
                if let Err(e) = step.and_then(|_| self.renderer.present(&mut self.prepared, target)) {
                    self.error = Some(e);
                    return event_loop.exit();
                }
                if let Some(n) = &mut self.frames_left {
                    *n -= 1;
                    if *n == 0 {
                        return event_loop.exit();
                    }
                }
                if let Some(w) = &self.window {
                    w.request_redraw();
                }
            }
            _ => {}
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let frames = match args.iter().position(|a| a == "--frames") {
        Some(i) => Some(args.get(i + 1).ok_or("--frames needs a count")?.parse::<u64>()?),
        None => None,
    };
    let renderer = Renderer::new(&RendererConfig { presentation: true, ..Default::default() })?;
    let mut scene = builtin::build("normal-tangent")?;
    scene.name = "engine window".into();
    let mut renderer = renderer;
    let base = scene.objects[0].transform;
    let prepared = renderer.prepare(scene, Shading::Specialized)?;
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut engine = Engine {
        renderer,
        prepared,
        window: None,
        target: None,
        frames_left: frames.filter(|n| *n > 0),
        frame: 0,
        base,
        error: None,
    };
    event_loop.run_app(&mut engine)?;
    // The window target goes before the renderer (it holds the surface).
    drop(engine.target.take());
    let counters = engine.renderer.validation().clone();
    if let Some(e) = engine.error {
        return Err(e.into());
    }
    println!(
        "presented {} frames; validation errors {}, warnings {}",
        engine.frame,
        counters.errors(),
        counters.warnings()
    );
    if counters.errors() + counters.warnings() > 0 {
        return Err("validation messages".into());
    }
    Ok(())
}
