//! Shared helpers for GPU tests: a validated renderer, the no-device policy, golden images.
#![allow(dead_code)]

use std::path::PathBuf;

use lamina::{Frame, RenderOptions, Renderer, RendererConfig, scene::Scene};

/// A renderer with validation forced on and a per-test shader cache folder, or `None` when
/// no Vulkan device (or no validation layer) exists and `LAMINA_REQUIRE_GPU` is not `1`
/// (then the test says so).
///
/// The renderer is wrapped in [`Checked`]: when the test drops it, the validation layer's
/// object tracker reports every Vulkan object still alive, and the drop asserts there were
/// none — the leak check for Vulkan objects, beside the allocation report for memory.
pub fn renderer(test: &str) -> Option<Checked> {
    renderer_sharing_cache(test, test)
}

/// [`renderer`] with the shader and pipeline caches of `cache` (tests of one family share
/// warm caches).
pub fn renderer_sharing_cache(test: &str, cache: &str) -> Option<Checked> {
    renderer_restricted(test, cache, lamina::DeviceRestrictions::default())
}

/// [`renderer_sharing_cache`] on a device used without the capabilities `restrictions`
/// withholds: a lesser device's fallbacks, on this one.
pub fn renderer_restricted(test: &str, cache: &str, restrictions: lamina::DeviceRestrictions) -> Option<Checked> {
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cache").join(cache);
    let config = RendererConfig { validation: Some(true), cache_dir: Some(cache), restrictions, ..Default::default() };
    match Renderer::new(&config) {
        Ok(r) => Some(Checked { renderer: Some(r), test: test.to_string() }),
        Err(e @ (lamina::Error::NoDevice(_) | lamina::Error::Loader(_) | lamina::Error::ValidationLayerMissing))
            if std::env::var("LAMINA_REQUIRE_GPU").as_deref() != Ok("1") =>
        {
            eprintln!("SKIPPED {test}: {e} (set LAMINA_REQUIRE_GPU=1 to make this a failure)");
            None
        }
        Err(e) => panic!("{test}: cannot create a renderer: {e}"),
    }
}

/// A renderer whose teardown is checked by the validation layer (see [`renderer`]).
pub struct Checked {
    renderer: Option<Renderer>,
    test: String,
}

impl std::ops::Deref for Checked {
    type Target = Renderer;
    fn deref(&self) -> &Renderer {
        self.renderer.as_ref().expect("alive until dropped")
    }
}

impl std::ops::DerefMut for Checked {
    fn deref_mut(&mut self) -> &mut Renderer {
        self.renderer.as_mut().expect("alive until dropped")
    }
}

impl Drop for Checked {
    fn drop(&mut self) {
        let Some(r) = self.renderer.take() else { return };
        let counters = r.validation().clone();
        let before = (counters.errors(), counters.warnings());
        drop(r);
        let after = (counters.errors(), counters.warnings());
        if after != before && !std::thread::panicking() {
            panic!("{}: Vulkan objects alive at teardown (object tracker): {:#?}", self.test, counters.messages());
        }
    }
}

/// Renders and asserts the contracts every GPU test checks: zero validation messages, no
/// non-finite pixels, and no GPU allocation left behind once the render returns.
pub fn render_checked(r: &mut Renderer, scene: &Scene, w: u32, h: u32) -> Frame {
    render_checked_with(r, scene, &RenderOptions::new(w, h))
}

/// [`render_checked`] that also reads the float image back (`Frame::linear`).
pub fn render_linear(r: &mut Renderer, scene: &Scene, w: u32, h: u32) -> Frame {
    let frame = render_checked_with(r, scene, &RenderOptions::new(w, h).float_output(true));
    assert_eq!(frame.linear.len(), (4 * w * h) as usize, "the float image is read back");
    frame
}

/// [`render_checked`] with any options (shading, frames, draw switches).
pub fn render_checked_with(r: &mut Renderer, scene: &Scene, opts: &RenderOptions) -> Frame {
    let frame = r.render_offscreen(scene, opts).unwrap_or_else(|e| panic!("render failed: {e}"));
    assert_clean(r);
    assert_eq!(frame.stats.nonfinite_pixels, 0, "non-finite pixels in {}", scene.name);
    assert_eq!(r.allocation_report(), (0, 0), "GPU allocations leaked by the render of {}", scene.name);
    frame
}

/// Asserts the validation canary is silent.
pub fn assert_clean(r: &Renderer) {
    let v = r.validation();
    assert!(r.validation_enabled(), "tests must run with the validation layer on");
    assert_eq!((v.errors(), v.warnings()), (0, 0), "validation messages: {:#?}", v.messages());
}

/// The RGB bytes of pixel (x, y).
pub fn pixel(frame: &Frame, x: u32, y: u32) -> [u8; 3] {
    let i = ((y * frame.width + x) * 4) as usize;
    [frame.rgba8[i], frame.rgba8[i + 1], frame.rgba8[i + 2]]
}

/// Compares `frame` with `tests/golden/NAME.png` by FLIP mean. A missing golden fails
/// (unless `LAMINA_BLESS=1`, which writes it); on failure `NAME-actual.png` and
/// `NAME-diff.png` are written under `target/golden-out/`.
pub fn check_golden(name: &str, frame: &Frame, max_flip_mean: f32) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let golden = root.join("tests/golden").join(format!("{name}.png"));
    let (w, h) = (frame.width, frame.height);
    if std::env::var("LAMINA_BLESS").as_deref() == Ok("1") {
        lamina::metrics::save_png(&golden, w, h, &frame.rgba8).unwrap();
        eprintln!("blessed {}", golden.display());
        return;
    }
    let out = root.join("target/golden-out");
    let save_actual = || {
        let p = out.join(format!("{name}-actual.png"));
        lamina::metrics::save_png(&p, w, h, &frame.rgba8).unwrap();
        p
    };
    if !golden.exists() {
        let p = save_actual();
        panic!(
            "missing golden {} (actual written to {}; run with LAMINA_BLESS=1 to accept it)",
            golden.display(),
            p.display()
        );
    }
    let (gw, gh, g) = lamina::metrics::load_png(&golden).unwrap();
    assert_eq!((gw, gh), (w, h), "golden {name} is {gw}x{gh}, render is {w}x{h}");
    let c = lamina::metrics::compare(&g, &frame.rgba8, w, h).unwrap();
    if c.flip_mean > max_flip_mean {
        let actual = save_actual();
        let map = lamina::metrics::flip_map(&g, &frame.rgba8, w, h).unwrap();
        let diff = out.join(format!("{name}-diff.png"));
        lamina::metrics::save_png(&diff, w, h, &lamina::metrics::flip_visual(&map, w, h)).unwrap();
        panic!(
            "{name}: FLIP mean {:.5} > {max_flip_mean} (p99 {:.4}, PSNR {:.1} dB); see {} and {}",
            c.flip_mean,
            c.flip_p99,
            c.psnr_db,
            actual.display(),
            diff.display()
        );
    }
}

/// A `size`² height map of `h(u, v)` sampled at texel centres, read at level 0 with bilinear
/// filtering (the surface the reference intersects is exactly the one the GPU samples).
pub fn height_map(size: u32, h: impl Fn(f64, f64) -> f64) -> lamina::scene::TextureMap {
    let n = size as usize;
    let mut texels = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            texels.push(h((x as f64 + 0.5) / n as f64, (y as f64 + 0.5) / n as f64) as f32);
        }
    }
    let texture = lamina::scene::procedural::height_texture("height", &texels, size, size).unwrap();
    lamina::scene::TextureMap::new(std::sync::Arc::new(texture)).filter(lamina::scene::Filter::Linear)
}
