//! The lecture's tangent-space bump mapping, switched on and off side by side.
//!
//! Renders the `lecture` scene with the lecture's own shader (`Shading::Lecture`: the vertex
//! shader moves l and v into tangent space with the TBN matrix, the fragment shader decodes
//! n = 2·texel − 1) twice — as built (normal maps on) and with every normal map removed (the
//! geometric normal only) — and writes both images plus the FLIP difference, so the bricks'
//! bevels and the sphere's dimples can be seen to come from the normal maps alone.
//!
//! ```text
//! cargo run --example bump_mapping -- [OUT_DIR | --window]
//! ```

mod common;

use std::path::PathBuf;

use lamina::scene::{MapKind, builtin};
use lamina::{RenderOptions, Renderer, RendererConfig, Shading, metrics};

fn main() -> lamina::Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/examples".into()));
    let mut renderer = Renderer::new(&RendererConfig::default())?;
    let opts = RenderOptions::new(640, 480).shading(Shading::Lecture);

    let bumped = builtin::build("lecture")?;
    let mut flat = bumped.clone();
    for m in &mut flat.materials {
        m.set_map(MapKind::Normal, None); // the variant without HAS_NORMAL_MAP: no tangent stream either
    }

    if std::env::args().any(|a| a == "--window") {
        let on = common::Panel { shading: Shading::Lecture, ..common::Panel::new("normal maps", bumped) };
        let off = common::Panel { shading: Shading::Lecture, ..common::Panel::new("no normal maps", flat) };
        drop(renderer);
        return common::run("bump_mapping", vec![on, off]);
    }
    let a = renderer.render_offscreen(&bumped, &opts)?;
    let b = renderer.render_offscreen(&flat, &opts)?;
    metrics::save_png(&out.join("bump-on.png"), a.width, a.height, &a.rgba8)?;
    metrics::save_png(&out.join("bump-off.png"), b.width, b.height, &b.rgba8)?;
    let map = metrics::flip_map(&b.rgba8, &a.rgba8, a.width, a.height)?;
    metrics::save_png(&out.join("bump-flip.png"), a.width, a.height, &metrics::flip_visual(&map, a.width, a.height))?;

    let c = metrics::compare(&b.rgba8, &a.rgba8, a.width, a.height)?;
    println!("variants: {:?} vs {:?}", a.stats.variants, b.stats.variants);
    println!("vertex streams: {:?} vs {:?}", a.stats.vertex_streams, b.stats.vertex_streams);
    println!("gpu_ms: {:.2} (normal maps) vs {:.2} (none)", a.stats.gpu_ms, b.stats.gpu_ms);
    println!("FLIP mean between them: {:.4}; images in {}", c.flip_mean, out.display());
    // With LAMINA_VALIDATION=1 the validation layer checks every Vulkan call: fail on anything it found.
    let v = renderer.validation();
    if v.errors() + v.warnings() > 0 {
        return Err(lamina::Error::invalid("validation", format!("{} errors, {} warnings", v.errors(), v.warnings())));
    }
    Ok(())
}
