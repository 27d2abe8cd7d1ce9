//! What every technique example shares: its panels (the technique on, off, or several ways)
//! rendered offscreen side by side into one PNG — or, with `--window`, shown in a window
//! where Space (or the arrow keys) switches between them.
//!
//! ```text
//! cargo run --release --example NAME -- [OUT_DIR]        # writes OUT_DIR/NAME.png
//! cargo run --release --example NAME -- --window         # a window; Space switches panels
//! ```
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use lamina::scene::{MapKind, Scene};
use lamina::{Error, PreparedScene, PresentMode, RenderOptions, Renderer, RendererConfig, Shading, WindowTarget};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// One picture of an example: what it shows, the scene and the shader family.
pub struct Panel {
    pub label: String,
    pub scene: Scene,
    pub shading: Shading,
}

impl Panel {
    pub fn new(label: &str, scene: Scene) -> Self {
        Self { label: label.into(), scene, shading: Shading::Specialized }
    }
}

/// `scene` with map `kind` removed from every material: the technique switched off.
pub fn without(scene: &Scene, kinds: &[MapKind]) -> Scene {
    let mut s = scene.clone();
    for m in &mut s.materials {
        for k in kinds {
            m.set_map(*k, None);
        }
    }
    s
}

/// Panel size offscreen.
const W: u32 = 400;
const H: u32 = 300;
/// The gap between panels, pixels.
const GAP: u32 = 6;

/// Runs an example: the panels side by side into `OUT_DIR/name.png` (default
/// `target/examples`), or in a window with `--window` (`--frames N` closes it after N).
pub fn run(name: &str, panels: Vec<Panel>) -> lamina::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--window") {
        let frames = args.iter().position(|a| a == "--frames").and_then(|i| args.get(i + 1)?.parse().ok());
        return window(name, panels, frames);
    }
    let out = PathBuf::from(args.iter().find(|a| !a.starts_with("--")).cloned().unwrap_or("target/examples".into()));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let mut renderer = Renderer::new(&RendererConfig::default())?;
    let n = panels.len() as u32;
    let width = n * W + (n - 1) * GAP;
    let mut sheet = vec![0u8; (width * H * 4) as usize];
    let mut frames = Vec::new();
    for (i, p) in panels.iter().enumerate() {
        let f = renderer.render_offscreen(&p.scene, &RenderOptions::new(W, H).shading(p.shading))?;
        let x0 = i as u32 * (W + GAP);
        for y in 0..H {
            let src = &f.rgba8[(y * W * 4) as usize..((y + 1) * W * 4) as usize];
            let at = ((y * width + x0) * 4) as usize;
            sheet[at..at + src.len()].copy_from_slice(src);
        }
        frames.push(f);
    }
    for (i, p) in panels.iter().enumerate() {
        let vs_first = if i == 0 {
            String::new()
        } else {
            let c = lamina::metrics::compare(&frames[0].rgba8, &frames[i].rgba8, W, H)?;
            format!(", FLIP {:.4} against `{}`", c.flip_mean, panels[0].label)
        };
        println!("{:<28} {:>7.2} GPU ms{vs_first}", p.label, frames[i].stats.gpu_ms);
    }
    let path = out.join(format!("{name}.png"));
    lamina::metrics::save_png(&path, width, H, &sheet)?;
    println!(
        "{} (left to right: {})",
        path.display(),
        panels.iter().map(|p| p.label.as_str()).collect::<Vec<_>>().join(", ")
    );
    check_validation(&renderer)
}

/// With `LAMINA_VALIDATION=1` the layer checks every Vulkan call: fail on anything it found.
fn check_validation(r: &Renderer) -> lamina::Result<()> {
    let v = r.validation();
    if v.errors() + v.warnings() > 0 {
        return Err(Error::invalid("validation", format!("{} errors, {} warnings", v.errors(), v.warnings())));
    }
    Ok(())
}

struct Viewer {
    name: String,
    renderer: Renderer,
    panels: Vec<(String, PreparedScene)>,
    current: usize,
    window: Option<Arc<Window>>,
    target: Option<WindowTarget>,
    frames_left: Option<u64>,
    error: Option<Error>,
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes().with_inner_size(winit::dpi::PhysicalSize::new(800, 600));
        let made = event_loop.create_window(attrs).map_err(|e| Error::invalid("window", e.to_string()));
        let made = made.and_then(|w| {
            let w = Arc::new(w);
            let s = w.inner_size();
            let t = self.renderer.create_window_target(w.clone(), [s.width, s.height], PresentMode::Fifo)?;
            Ok((w, t))
        });
        match made {
            Ok((w, t)) => {
                w.request_redraw();
                self.window = Some(w);
                self.target = Some(t);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(s) => {
                if let Some(t) = &mut self.target {
                    t.resize(s.width, s.height);
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.physical_key {
                    PhysicalKey::Code(KeyCode::Space | KeyCode::ArrowRight) => {
                        self.current = (self.current + 1) % self.panels.len();
                    }
                    PhysicalKey::Code(KeyCode::ArrowLeft) => {
                        self.current = (self.current + self.panels.len() - 1) % self.panels.len();
                    }
                    PhysicalKey::Code(KeyCode::Escape) => event_loop.exit(),
                    _ => {}
                }
            }
            WindowEvent::RedrawRequested => {
                let (Some(target), Some(window)) = (&mut self.target, &self.window) else { return };
                let (label, prepared) = &mut self.panels[self.current];
                window.set_title(&format!("{}: {label} (Space: next)", self.name));
                if let Err(e) = self.renderer.present(prepared, target) {
                    self.error = Some(e);
                    return event_loop.exit();
                }
                if let Some(n) = &mut self.frames_left {
                    *n = n.saturating_sub(1);
                    if *n == 0 {
                        return event_loop.exit();
                    }
                    // A test run shows every panel.
                    self.current = (self.current + 1) % self.panels.len();
                }
                window.request_redraw();
            }
            _ => {}
        }
    }
}

fn window(name: &str, panels: Vec<Panel>, frames: Option<u64>) -> lamina::Result<()> {
    let mut renderer = Renderer::new(&RendererConfig { presentation: true, ..Default::default() })?;
    let mut prepared = Vec::new();
    for p in panels {
        prepared.push((p.label, renderer.prepare(p.scene, p.shading)?));
    }
    let event_loop = EventLoop::new().map_err(|e| Error::invalid("window", e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut v = Viewer {
        name: name.into(),
        renderer,
        panels: prepared,
        current: 0,
        window: None,
        target: None,
        frames_left: frames,
        error: None,
    };
    event_loop.run_app(&mut v).map_err(|e| Error::invalid("window", e.to_string()))?;
    drop(v.target.take());
    if let Some(e) = v.error {
        return Err(e);
    }
    check_validation(&v.renderer)
}
