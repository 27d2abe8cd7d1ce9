//! Shadow mapping, switched on and off side by side, and the cost of each filter.
//!
//! The visibility term v_i of the shading equation
//!
//! ```text
//! I = k_e + Σ_i g_i v_i [L_d k_d max(0, n·l_i) + L_s k_s spec_i^α] + k_a L_a
//! ```
//!
//! is 1 without shadows. With a shadow map, a depth-only pass renders the casters from the
//! light first, and v_i is the share of filtered lookups in which the surface point is no
//! farther from the light than the map's depth. This renders `shadow-directional` with its
//! sun's map and without it, side by side, then once per filter, and prints the GPU time of
//! each pass.
//!
//! ```text
//! cargo run --release --example shadows -- [OUT_DIR | --window]
//! ```

mod common;

use std::path::PathBuf;

use lamina::scene::{ShadowFilter, builtin};
use lamina::{Frame, RenderOptions, Renderer, RendererConfig, metrics};

/// Frames of equal height, left to right, as one RGBA8 image.
fn side_by_side(frames: &[&Frame]) -> (u32, u32, Vec<u8>) {
    let h = frames[0].height;
    let w: u32 = frames.iter().map(|f| f.width).sum();
    let mut out = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h as usize {
        for f in frames {
            let row = f.width as usize * 4;
            out.extend_from_slice(&f.rgba8[y * row..(y + 1) * row]);
        }
    }
    (w, h, out)
}

fn main() -> lamina::Result<()> {
    if std::env::args().any(|a| a == "--window") {
        // The window shows the two scenes; Space switches between them.
        let on = builtin::build("shadow-directional")?;
        let mut off = on.clone();
        off.lights = off.lights.iter().map(|l| l.with_shadow(None)).collect();
        return common::run(
            "shadows",
            vec![common::Panel::new("shadow map", on), common::Panel::new("no shadows", off)],
        );
    }
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/examples".into()));
    let mut renderer = Renderer::new(&RendererConfig::default())?;
    let opts = RenderOptions::new(480, 360).frames(3);

    let shadowed = builtin::build("shadow-directional")?;
    let mut unshadowed = shadowed.clone();
    unshadowed.lights = unshadowed.lights.iter().map(|l| l.with_shadow(None)).collect();
    let on = renderer.render_offscreen(&shadowed, &opts)?;
    let off = renderer.render_offscreen(&unshadowed, &opts)?;
    let (w, h, pair) = side_by_side(&[&on, &off]);
    metrics::save_png(&out.join("shadows-on-off.png"), w, h, &pair)?;
    println!("passes with the map: {:?}; without: {:?}", on.stats.passes, off.stats.passes);
    println!(
        "maps rendered {} and reused {} over {} frames (nothing moved)",
        on.stats.shadow_maps_rendered,
        on.stats.shadow_maps_reused,
        opts.frames + opts.warmup
    );

    // One image per filter: the hardware 2×2 compare, N×N PCF, the rotated Poisson disk.
    let mut frames = Vec::new();
    for (filter, name) in ShadowFilter::ALL {
        let mut s = shadowed.clone();
        s.lights = s
            .lights
            .iter()
            .map(|l| l.with_shadow(l.shadow().map(|sh| lamina::scene::Shadow { filter, ..*sh })))
            .collect();
        // Timed after two warm-up frames (the first frame pays the driver's shader JIT), with
        // the map re-rendered every frame so its pass is timed too.
        let mut timing = RenderOptions::new(240, 180).frames(5).warmup(2);
        timing.draw.reuse_shadow_maps = false;
        let f = renderer.render_offscreen(&s, &timing)?;
        println!("{name:>8}: main pass {:.2} ms, shadow pass {:.2} ms", f.stats.pass_ms["main"], shadow_ms(&f));
        frames.push(f);
    }
    let refs: Vec<&Frame> = frames.iter().collect();
    let (w, h, row) = side_by_side(&refs);
    metrics::save_png(&out.join("shadow-filters.png"), w, h, &row)?;
    println!("images in {}", out.display());
    // With LAMINA_VALIDATION=1 the validation layer checks every Vulkan call: fail on anything it found.
    let v = renderer.validation();
    if v.errors() + v.warnings() > 0 {
        return Err(lamina::Error::invalid("validation", format!("{} errors, {} warnings", v.errors(), v.warnings())));
    }
    Ok(())
}

/// The GPU time of a frame's shadow passes (one per layer).
fn shadow_ms(f: &Frame) -> f64 {
    f.stats.pass_ms.iter().filter(|(k, _)| k.starts_with("shadow")).map(|(_, v)| v).sum::<f64>() + 0.0
}
