//! Three ways to show a height field: a normal map, parallax occlusion mapping, displacement.
//!
//! A normal map changes only the normal n in the shading equation: the surface stays flat.
//! Parallax occlusion mapping marches the view ray into the height field (depth
//! `D(uv) = scale · (1 − h(uv))` below the surface) and shades where it hits: the bricks hide
//! the mortar behind them, but the outline is still the flat quad's. Displacement tessellates
//! the mesh and moves every vertex by the same depth: only it changes the silhouette.
//!
//! This renders the `displacement` scene's wall three ways side by side, at a grazing angle,
//! and prints what each costs.
//!
//! ```text
//! cargo run --release --example relief -- [OUT_DIR | --window]
//! ```

mod common;

use std::path::PathBuf;

use lamina::scene::{Displacement, MapKind, Parallax, builtin};
use lamina::{RenderOptions, Renderer, RendererConfig, metrics};

fn main() -> lamina::Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/examples".into()));
    let mut renderer = Renderer::new(&RendererConfig::default())?;
    let opts = RenderOptions::new(320, 360).frames(3);
    let base = builtin::build("displacement")?;
    let depth = 0.06;
    let techniques = ["normal map", "parallax occlusion", "displacement"];
    let scene_for = |technique: &str| {
        let mut s = base.clone();
        for m in s.materials.iter_mut() {
            let height = base.materials.iter().find_map(|b| b.map(MapKind::Bump).cloned());
            m.set_map(MapKind::Bump, if technique == "normal map" { None } else { height });
            m.parallax = (technique == "parallax occlusion").then(|| Parallax { scale: depth, ..Parallax::default() });
            m.displacement =
                (technique == "displacement").then(|| Displacement { scale: depth, ..Displacement::default() });
        }
        s
    };
    if std::env::args().any(|a| a == "--window") {
        drop(renderer);
        return common::run("relief", techniques.iter().map(|t| common::Panel::new(t, scene_for(t))).collect());
    }
    let mut images = Vec::new();
    for technique in techniques {
        let s = scene_for(technique);
        let f = renderer.render_offscreen(&s, &opts)?;
        println!("{technique:>18}: main pass {:.2} ms ({:?})", f.stats.pass_ms["main"], f.stats.variants);
        images.push(f);
    }
    let (h, w) = (images[0].height, images.iter().map(|f| f.width).sum::<u32>());
    let mut row = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h as usize {
        for f in &images {
            let n = f.width as usize * 4;
            row.extend_from_slice(&f.rgba8[y * n..(y + 1) * n]);
        }
    }
    metrics::save_png(&out.join("relief.png"), w, h, &row)?;
    println!("relief.png in {}: normal map | parallax occlusion | displacement", out.display());
    // With LAMINA_VALIDATION=1 the validation layer checks every Vulkan call: fail on anything it found.
    let v = renderer.validation();
    if v.errors() + v.warnings() > 0 {
        return Err(lamina::Error::invalid("validation", format!("{} errors, {} warnings", v.errors(), v.warnings())));
    }
    Ok(())
}
