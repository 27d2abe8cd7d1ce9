//! `lamina view`: the scene in a window (winit), presented through the library's
//! `WindowTarget` exactly as an engine would use it: the viewer owns the window and the event
//! loop, lamina owns the surface and the swapchain.
//!
//! Mouse: left drag orbits around the camera's target, right (or middle) drag pans, the
//! wheel zooms. Keys: the number keys switch one map of every material off and on (1
//! diffuse, 2 ambient, 3 specular, 4 gloss, 5 emission, 6 normal — tangent and object
//! space, 7 bump — with parallax and displacement, 8 alpha, 9 light map, 0 environment),
//! `S` the shadows, so a student sees exactly what each map adds; `T` texel anti-aliasing
//! (`wrap-modes` shows it: plain nearest texels crawl as the view moves); `M` cycles the
//! shading (specialised, uber, lecture); `A` the anti-aliasing; `P` writes a screenshot PNG
//! of the presented frame;
//! `Escape` quits. The title shows the frame time, the shading, the variants in use and
//! what is switched off. With `LAMINA_GLSL_DIR` set, saving a shader file recompiles the
//! pipelines live; a compile error is shown in the title and the window stays open.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::DVec3;
use lamina::scene::{MapKind, Scene};
use lamina::{Error, PreparedScene, PresentMode, Presented, Renderer, RendererConfig, Shading, WindowTarget};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::SceneArgs;

/// `lamina view` options.
#[derive(clap::Args)]
pub(crate) struct ViewArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Window width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Present this many frames, then exit (for tests and measurements).
    #[arg(long)]
    frames: Option<u64>,
    /// Write frame statistics (and validation counts) as JSON here on exit.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Write the last presented frame as PNG here on exit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Present mode: fifo (default), mailbox or immediate (FIFO where not offered).
    #[arg(long, default_value = "fifo", value_parser = ["fifo", "mailbox", "immediate"])]
    present_mode: String,
    /// Shading: specialized, uber or lecture.
    #[arg(long, default_value = "specialized")]
    shading: String,
    /// Start with these techniques switched off (comma-separated: diffuse, ambient, specular,
    /// gloss, emission, normal, bump, alpha, light map, environment, shadows); the keys
    /// switch them back.
    #[arg(long, value_delimiter = ',')]
    off: Vec<String>,
    /// Samples per pixel (MSAA) to start with: 1, or a count the device offers (the `A` key
    /// cycles off, 4x, 4x supersampled, 4x supersampled drawn at 2x).
    #[arg(long, default_value_t = 1)]
    msaa: u32,
    /// Start with every sample shaded (supersampling, with --msaa > 1).
    #[arg(long)]
    sample_shading: bool,
    /// Supersampling by render scale: draw at 2 or 4 times the window's size and average
    /// each block down to one pixel.
    #[arg(long, default_value_t = 1)]
    supersample: u32,
    /// Test hook: at the middle frame of `--frames`, ask the window for this size (WxH;
    /// 0x0 minimises it).
    #[arg(long, hide = true)]
    resize_to: Option<String>,
}

/// Orbit-camera state around the scene camera's target.
struct Orbit {
    target: DVec3,
    distance: f64,
    yaw: f64,
    pitch: f64,
}

impl Orbit {
    fn from_camera(eye: DVec3, target: DVec3) -> Self {
        let d = eye - target;
        let distance = d.length().max(1e-6);
        Self { target, distance, yaw: d.x.atan2(d.z), pitch: (d.y / distance).clamp(-1.0, 1.0).asin() }
    }

    fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * DVec3::new(sy * cp, sp, cy * cp)
    }

    /// Moves the target in the view plane by (dx, dy) pixels of a `height`-pixel view.
    fn pan(&mut self, dx: f64, dy: f64, height: f64, fov_y: f64) {
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(DVec3::Y).normalize_or(DVec3::X);
        let up = right.cross(forward);
        let per_pixel = 2.0 * self.distance * (fov_y * 0.5).tan() / height.max(1.0);
        self.target += (-dx * right + dy * up) * per_pixel;
    }
}

/// What a number key switches: its label and the maps it removes.
const TOGGLES: [(&str, &[MapKind]); 10] = [
    ("environment", &[]),
    ("diffuse", &[MapKind::Diffuse]),
    ("ambient", &[MapKind::Ambient]),
    ("specular", &[MapKind::Specular]),
    ("gloss", &[MapKind::Gloss]),
    ("emission", &[MapKind::Emission]),
    ("normal", &[MapKind::Normal, MapKind::ObjectNormal]),
    ("bump", &[MapKind::Bump]),
    ("alpha", &[MapKind::Alpha]),
    ("light map", &[MapKind::LightMap]),
];

/// The scene with the switched-off techniques removed (`off[k]` for key k; `shadows` off
/// removes every light's shadow map).
fn with_toggles(original: &Scene, off: &[bool; 10], shadows: bool) -> Scene {
    let mut scene = original.clone();
    for m in &mut scene.materials {
        for (k, (_, kinds)) in TOGGLES.iter().enumerate() {
            if !off[k] {
                continue;
            }
            for kind in *kinds {
                m.set_map(*kind, None);
            }
        }
        if off[7] {
            // Parallax and displacement read the height map: off with it.
            m.parallax = None;
            m.displacement = None;
        }
        if off[0] {
            m.environment = None;
        }
    }
    if !shadows {
        scene.lights = scene.lights.iter().map(|l| l.with_shadow(None)).collect();
    }
    scene
}

struct App {
    args: ViewArgs,
    /// The scene as loaded; the prepared one is it minus what is switched off.
    original: Scene,
    off: [bool; 10],
    shadows: bool,
    renderer: Option<Renderer>,
    prepared: Option<PreparedScene>,
    target: Option<WindowTarget>,
    window: Option<Arc<Window>>,
    orbit: Orbit,
    drag: Option<(MouseButton, f64, f64)>,
    cursor: (f64, f64),
    shading: Shading,
    frames: Vec<(f64, Option<f64>)>,
    skipped: u64,
    started: Instant,
    title_at: Instant,
    status: String,
    screenshots: u32,
    /// With `LAMINA_GLSL_DIR`: the folder and the newest modification time seen in it.
    glsl: Option<(PathBuf, Option<std::time::SystemTime>)>,
    glsl_checked: Instant,
    error: Option<Error>,
}

/// The newest modification time of the files in `dir`.
fn newest(dir: &std::path::Path) -> Option<std::time::SystemTime> {
    std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok()?.metadata().ok()?.modified().ok()).max()
}

fn present_mode(s: &str) -> PresentMode {
    match s {
        "mailbox" => PresentMode::Mailbox,
        "immediate" => PresentMode::Immediate,
        _ => PresentMode::Fifo,
    }
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error.get_or_insert(e);
        event_loop.exit();
    }

    fn start(&mut self, event_loop: &ActiveEventLoop) -> lamina::Result<()> {
        let attrs = Window::default_attributes()
            .with_title("lamina view")
            .with_inner_size(PhysicalSize::new(self.args.width, self.args.height));
        let window = Arc::new(
            event_loop.create_window(attrs).map_err(|e| Error::invalid("window", format!("cannot open one: {e}")))?,
        );
        let (Some(renderer), Some(_)) = (self.renderer.as_mut(), self.prepared.as_ref()) else {
            return Err(Error::invalid("view", "no renderer"));
        };
        let size = window.inner_size();
        let mut target = renderer.create_window_target(
            window.clone(),
            [size.width, size.height],
            present_mode(&self.args.present_mode),
        )?;
        renderer.set_msaa(&mut target, self.args.msaa)?;
        renderer.set_sample_shading(&mut target, self.args.sample_shading)?;
        renderer.set_supersample(&mut target, self.args.supersample)?;
        self.target = Some(target);
        self.window = Some(window.clone());
        window.request_redraw();
        Ok(())
    }

    /// With `LAMINA_GLSL_DIR` set: twice a second, if a shader file changed, recompile the
    /// pipelines in use; a compile error goes to the title and the old pipelines stay.
    fn watch_shaders(&mut self) {
        if self.glsl_checked.elapsed().as_secs_f64() < 0.5 {
            return;
        }
        self.glsl_checked = Instant::now();
        let Some((dir, seen)) = &mut self.glsl else { return };
        let now = newest(dir);
        if now == *seen {
            return;
        }
        *seen = now;
        let (Some(renderer), Some(prepared)) = (self.renderer.as_mut(), self.prepared.as_mut()) else { return };
        self.status = match renderer.reload_shaders(prepared) {
            Ok(()) => "shaders reloaded".into(),
            Err(e) => format!("shader error: {}", e.to_string().lines().take(2).collect::<Vec<_>>().join(" ")),
        };
        self.title_at = Instant::now() - std::time::Duration::from_secs(1);
    }

    fn redraw(&mut self) -> lamina::Result<bool> {
        self.watch_shaders();
        let (Some(renderer), Some(prepared), Some(target)) =
            (self.renderer.as_mut(), self.prepared.as_mut(), self.target.as_mut())
        else {
            return Ok(true);
        };
        let mut camera = prepared.scene().camera;
        camera.eye = self.orbit.eye();
        camera.target = self.orbit.target;
        prepared.set_camera(camera)?;
        let last = self.args.frames.is_some_and(|n| target.frames_presented() + 1 >= n);
        if last && self.args.screenshot.is_some() {
            target.request_screenshot();
        }
        match renderer.present(prepared, target)? {
            Presented::Frame { cpu_ms, gpu_ms, .. } => self.frames.push((cpu_ms, gpu_ms)),
            Presented::Skipped => {
                // Minimised: nothing to draw; do not spin.
                self.skipped += 1;
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
        }
        if let Some(shot) = target.take_screenshot() {
            let path = match &self.args.screenshot {
                Some(p) if last => p.clone(),
                _ => {
                    self.screenshots += 1;
                    PathBuf::from(format!("lamina-view-{}.png", self.screenshots))
                }
            };
            lamina::metrics::save_png(&path, shot.width, shot.height, &shot.rgba8)?;
            self.status = format!("wrote {}", path.display());
        }
        let presented = target.frames_presented();
        if let (Some(n), Some(size)) = (self.args.frames, self.args.resize_to.as_deref()) {
            let done = presented + self.skipped;
            if size == "0x0" && done == n * 3 / 4 {
                // Restored: the window's own size again.
                if let Some(window) = &self.window {
                    window.set_minimized(false);
                    let s = window.inner_size();
                    target.resize(s.width, s.height);
                }
            }
            if done == n / 2 {
                let (w, h) = size.split_once('x').ok_or_else(|| Error::invalid("--resize-to", "expected WxH"))?;
                let parse = |v: &str| v.parse::<u32>().map_err(|_| Error::invalid("--resize-to", "expected WxH"));
                let (w, h) = (parse(w)?, parse(h)?);
                if let Some(window) = &self.window {
                    if w == 0 || h == 0 {
                        // Minimised: what a window system reports as a zero size (an X
                        // window keeps its geometry, so the size is passed on as well).
                        window.set_minimized(true);
                        target.resize(0, 0);
                    } else {
                        let _ = window.request_inner_size(PhysicalSize::new(w, h));
                    }
                }
            }
        }
        if self.title_at.elapsed().as_secs_f64() > 0.25 {
            self.title_at = Instant::now();
            self.update_title();
        }
        // Done after `--frames` presented frames (a minimised window presents none: count
        // its skipped frames too, so a test of a zero-size window ends).
        Ok(self.args.frames.is_some_and(|n| presented + self.skipped >= n))
    }

    fn update_title(&self) {
        let (Some(window), Some(prepared), Some(target)) = (&self.window, &self.prepared, &self.target) else { return };
        let recent: Vec<f64> = self.frames.iter().rev().take(30).map(|f| f.0).collect();
        let cpu = recent.iter().sum::<f64>() / recent.len().max(1) as f64;
        let gpu = self.frames.iter().rev().take(30).filter_map(|f| f.1).fold((0.0, 0), |(s, n), g| (s + g, n + 1));
        let gpu = if gpu.1 > 0 { format!(", GPU {:.1} ms", gpu.0 / gpu.1 as f64) } else { String::new() };
        let [w, h] = target.extent();
        let variants = prepared.variants().join(" ");
        let mut off: Vec<&str> = TOGGLES.iter().zip(&self.off).filter(|(_, o)| **o).map(|(t, _)| t.0).collect();
        if !self.shadows {
            off.push("shadows");
        }
        if !self.original.texel_aa {
            off.push("texel AA");
        }
        let off = if off.is_empty() { String::new() } else { format!(" | off: {}", off.join(", ")) };
        let aa = match (target.msaa(), target.sample_shading()) {
            (1, _) => String::new(),
            (n, false) => format!(" | {n}x MSAA"),
            (n, true) => format!(" | {n}x supersampled"),
        };
        let aa = match target.supersample() {
            1 => aa,
            k => format!("{aa} | drawn at {k}x"),
        };
        window.set_title(&format!(
            "lamina view: {} | {:.1} ms/frame{gpu} | {:?}: {variants}{off} | {w}x{h}{aa} | 0-9 maps, S shadows, T texel AA, M shading, A anti-aliasing, P screenshot {}",
            prepared.scene().name,
            cpu,
            self.shading,
            self.status
        ));
    }

    /// Re-prepares the scene for `shading` with the current switches (textures come from the
    /// disk caches, pipelines from the pipeline cache: a short hitch). `false` (with the
    /// reason in the title) where the scene cannot be drawn that way — the lecture shader
    /// refuses what it cannot draw.
    fn rebuild(&mut self, shading: Shading) -> bool {
        let Some(renderer) = self.renderer.as_mut() else { return false };
        let mut scene = with_toggles(&self.original, &self.off, self.shadows);
        if let Some(p) = &self.prepared {
            scene.camera = p.scene().camera;
        }
        match renderer.prepare(scene, shading) {
            Ok(p) => {
                self.prepared = Some(p);
                self.shading = shading;
                self.status.clear();
                true
            }
            Err(e) => {
                self.status = format!("{shading:?} refused: {e}");
                false
            }
        }
    }

    /// `M`: the next shading family the scene can use.
    fn cycle_shading(&mut self) {
        let order = [Shading::Specialized, Shading::Uber, Shading::Lecture];
        let at = order.iter().position(|s| *s == self.shading).unwrap_or(0);
        for k in 1..order.len() {
            if self.rebuild(order[(at + k) % order.len()]) {
                return;
            }
        }
    }

    /// `A`: anti-aliasing off, 4 samples a pixel (or the device's largest count), then those
    /// samples each shaded (supersampling, where the device can), then the same drawn at
    /// twice the size (4 times the samples), then off again.
    fn cycle_antialiasing(&mut self) {
        let (Some(renderer), Some(target)) = (self.renderer.as_ref(), self.target.as_mut()) else { return };
        let info = renderer.device_info();
        let most = info.msaa_samples.iter().copied().filter(|&n| n <= 4).max().unwrap_or(1);
        let now = (target.msaa(), target.sample_shading(), target.supersample());
        let next = next_antialiasing(now, most, info.sample_rate_shading, info.supersample_blits);
        let mut set = |(msaa, shading, scale): (u32, bool, u32)| {
            renderer
                .set_msaa(target, msaa)
                .and_then(|()| renderer.set_sample_shading(target, shading))
                .and_then(|()| renderer.set_supersample(target, scale))
        };
        if let Err(e) = set(next) {
            // (Say the window drawn at 2x is wider than the device draws.) Back to off, so
            // the next press starts the cycle again rather than failing the same way.
            self.status = format!("anti-aliasing: {e}");
            if let Err(e) = set((1, false, 1)) {
                self.status = format!("anti-aliasing: {e}");
            }
        }
        self.title_at = Instant::now() - std::time::Duration::from_secs(1);
    }

    /// `T`: texel anti-aliasing of nearest maps (`Scene::texel_aa`) off or on again.
    fn toggle_texel_aa(&mut self) {
        self.original.texel_aa = !self.original.texel_aa;
        if !self.rebuild(self.shading) {
            self.original.texel_aa = !self.original.texel_aa;
        }
    }

    /// A number key or `S`: one technique off or on again.
    fn toggle(&mut self, key: Option<usize>) {
        match key {
            Some(k) => self.off[k] = !self.off[k],
            None => self.shadows = !self.shadows,
        }
        if !self.rebuild(self.shading) {
            // Not drawable this way (the lecture shader needs its maps): undo.
            match key {
                Some(k) => self.off[k] = !self.off[k],
                None => self.shadows = !self.shadows,
            }
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            if let Err(e) = self.start(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(t) = self.target.as_mut() {
                    t.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => match self.redraw() {
                Ok(true) => event_loop.exit(),
                Ok(false) => {
                    if let Some(w) = &self.window {
                        w.request_redraw();
                    }
                }
                Err(e) => self.fail(event_loop, e),
            },
            WindowEvent::MouseInput { state, button, .. } => {
                self.drag = (state == ElementState::Pressed).then_some((button, self.cursor.0, self.cursor.1));
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((button, x0, y0)) = self.drag {
                    let (dx, dy) = (position.x - x0, position.y - y0);
                    let height = self.target.as_ref().map_or(1.0, |t| f64::from(t.extent()[1]));
                    let fov = self.prepared.as_ref().map_or(0.8, |p| f64::from(p.scene().camera.fov_y));
                    if button == MouseButton::Left {
                        self.orbit.yaw -= dx * 0.01;
                        self.orbit.pitch = (self.orbit.pitch + dy * 0.01).clamp(-1.5, 1.5);
                    } else {
                        self.orbit.pan(dx, dy, height, fov);
                    }
                    self.drag = Some((button, position.x, position.y));
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.orbit.distance = (self.orbit.distance * 0.9f64.powf(lines)).max(1e-4);
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.physical_key {
                    PhysicalKey::Code(KeyCode::Escape) => event_loop.exit(),
                    PhysicalKey::Code(KeyCode::KeyP) => {
                        if let Some(t) = self.target.as_mut() {
                            t.request_screenshot();
                        }
                    }
                    PhysicalKey::Code(KeyCode::KeyM) => self.cycle_shading(),
                    PhysicalKey::Code(KeyCode::KeyA) => self.cycle_antialiasing(),
                    PhysicalKey::Code(KeyCode::KeyS) => self.toggle(None),
                    PhysicalKey::Code(KeyCode::KeyT) => self.toggle_texel_aa(),
                    PhysicalKey::Code(code) => {
                        let digits = [
                            KeyCode::Digit0,
                            KeyCode::Digit1,
                            KeyCode::Digit2,
                            KeyCode::Digit3,
                            KeyCode::Digit4,
                            KeyCode::Digit5,
                            KeyCode::Digit6,
                            KeyCode::Digit7,
                            KeyCode::Digit8,
                            KeyCode::Digit9,
                        ];
                        if let Some(k) = digits.iter().position(|d| *d == code) {
                            self.toggle(Some(k));
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

/// Runs the viewer until the window closes (or `--frames` frames were presented).
pub(crate) fn run(config: &RendererConfig, args: ViewArgs) -> lamina::Result<()> {
    let shading = Shading::parse(&args.shading)?;
    let scene = args.scene.load()?;
    let config = RendererConfig { presentation: true, ..config.clone() };
    let mut renderer = Renderer::new(&config)?;
    let mut off = [false; 10];
    let mut shadows = true;
    for name in &args.off {
        match TOGGLES.iter().position(|(t, _)| t == name) {
            Some(k) => off[k] = true,
            None if name == "shadows" => shadows = false,
            None => {
                let known: Vec<&str> = TOGGLES.iter().map(|t| t.0).chain(["shadows"]).collect();
                return Err(Error::invalid("--off", format!("unknown `{name}`; one of {}", known.join(", "))));
            }
        }
    }
    let original = scene.clone();
    let prepared = renderer.prepare(with_toggles(&original, &off, shadows), shading)?;
    let camera = prepared.scene().camera;
    let orbit = Orbit::from_camera(camera.eye, camera.target);
    let event_loop = EventLoop::new().map_err(|e| Error::invalid("window", format!("no window system: {e}")))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        args,
        original,
        off,
        shadows,
        renderer: Some(renderer),
        prepared: Some(prepared),
        target: None,
        window: None,
        orbit,
        drag: None,
        cursor: (0.0, 0.0),
        shading,
        frames: Vec::new(),
        skipped: 0,
        started: Instant::now(),
        title_at: Instant::now(),
        status: String::new(),
        screenshots: 0,
        glsl: std::env::var_os("LAMINA_GLSL_DIR").map(|d| {
            let d = PathBuf::from(d);
            let t = newest(&d);
            (d, t)
        }),
        glsl_checked: Instant::now(),
        error: None,
    };
    let run = event_loop.run_app(&mut app).map_err(|e| Error::invalid("window", format!("event loop: {e}")));
    let wall_s = app.started.elapsed().as_secs_f64();
    // Teardown in dependency order: the swapchain and surface, the scene, then the device
    // (whose validation counters are read after, so teardown messages count too).
    let generation = app.target.as_ref().map_or(0, WindowTarget::swapchain_generation);
    let extent = app.target.as_ref().map_or([0, 0], WindowTarget::extent);
    let mode = app.target.as_ref().map(WindowTarget::present_mode);
    let format = app.target.as_ref().map(WindowTarget::format_name);
    let presented = app.target.as_ref().map_or(0, WindowTarget::frames_presented);
    drop(app.target.take());
    drop(app.prepared.take());
    let Some(renderer) = app.renderer.take() else { return Err(Error::invalid("view", "no renderer")) };
    let counters = renderer.validation().clone();
    let enabled = renderer.validation_enabled();
    let device = renderer.device_info().name.clone();
    drop(renderer);
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    run?;
    let cpu: Vec<f64> = app.frames.iter().map(|f| f.0).collect();
    let gpu: Vec<f64> = app.frames.iter().filter_map(|f| f.1).collect();
    let median = |v: &[f64]| lamina::metrics::median(v);
    let fps = if wall_s > 0.0 { presented as f64 / wall_s } else { 0.0 };
    let stats = serde_json::json!({
        "device": device,
        "frames_presented": presented,
        "frames_skipped": app.skipped,
        "wall_s": wall_s,
        "presented_fps": fps,
        "cpu_ms_median": median(&cpu),
        "gpu_ms_median": median(&gpu),
        "extent": extent,
        "swapchain_generation": generation,
        "present_mode": mode.map(|m| format!("{m:?}")),
        "format": format,
        "validation_enabled": enabled,
        "validation_errors": counters.errors(),
        "validation_warnings": counters.warnings(),
    });
    println!(
        "presented {presented} frames ({} skipped) in {wall_s:.2} s: {fps:.1} frames/s, CPU {:.2} ms, GPU {:.2} ms (medians); validation_errors: {}, validation_enabled: {enabled}",
        app.skipped,
        median(&cpu),
        median(&gpu),
        counters.errors()
    );
    if let Some(path) = &app.args.stats {
        crate::write_json(path, &stats)?;
    }
    if counters.errors() > 0 || counters.warnings() > 0 {
        let first = counters.messages().into_iter().next().unwrap_or_default();
        return Err(Error::invalid(
            "view",
            format!("{} validation errors and {} warnings; first: {first}", counters.errors(), counters.warnings()),
        ));
    }
    Ok(())
}

/// The `A` key's step from `(samples, every sample shaded, render scale)`: off, `most`
/// samples a pixel, those samples each shaded where the device can (`shading`), that drawn
/// at twice the size where it can halve by blits (`blits`), then off again. A setting the
/// cycle does not hold (say `--msaa 2 --supersample 4` from the command line) goes to the
/// step it would reach next, or off; so every press lands on a setting the device offers.
fn next_antialiasing(now: (u32, bool, u32), most: u32, shading: bool, blits: bool) -> (u32, bool, u32) {
    match now {
        (1, _, 1) if most > 1 => (most, false, 1),
        (n, false, _) if n > 1 && shading => (n, true, 1),
        (n, true, 1) if n > 1 && blits => (n, true, 2),
        _ => (1, false, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::next_antialiasing;

    /// Presses `A` from off until the cycle comes back, and returns the settings it passed.
    fn cycle(most: u32, shading: bool, blits: bool) -> Vec<(u32, bool, u32)> {
        let mut at = (1, false, 1);
        let mut seen = vec![at];
        for _ in 0..8 {
            at = next_antialiasing(at, most, shading, blits);
            if at == (1, false, 1) {
                return seen;
            }
            seen.push(at);
        }
        panic!("the A key never comes back to off: {seen:?}");
    }

    #[test]
    fn the_a_key_steps_through_what_the_device_offers_and_back_to_off() {
        // lavapipe: 4 samples, sample shading and halving blits.
        assert_eq!(cycle(4, true, true), [(1, false, 1), (4, false, 1), (4, true, 1), (4, true, 2)]);
        // Without halving blits the 2x step is left out; without sample shading both are.
        assert_eq!(cycle(4, true, false), [(1, false, 1), (4, false, 1), (4, true, 1)]);
        assert_eq!(cycle(4, false, true), [(1, false, 1), (4, false, 1)]);
        // One sample a pixel only: the key has nothing to switch to.
        assert_eq!(cycle(1, true, true), [(1, false, 1)]);
        // A device whose most is 2 cycles with 2.
        assert_eq!(cycle(2, true, true), [(1, false, 1), (2, false, 1), (2, true, 1), (2, true, 2)]);
    }

    #[test]
    fn settings_from_the_command_line_join_the_cycle() {
        // --msaa 4 --supersample 2 without shading: shade the samples at the scale 1 step.
        assert_eq!(next_antialiasing((4, false, 2), 4, true, true), (4, true, 1));
        // --msaa 4 --sample-shading --supersample 4: past the last step, so off.
        assert_eq!(next_antialiasing((4, true, 4), 4, true, true), (1, false, 1));
        // --supersample 2 alone: off (scale 1) first.
        assert_eq!(next_antialiasing((1, false, 2), 4, true, true), (1, false, 1));
    }
}
