//! The lecture's picture: a dense mesh, its simplification, and the simplification with the
//! dense mesh's detail baked into a tangent-space normal map, side by side.
//!
//! A noise-displaced sphere of 12·grid² triangles (default grid 96: 110,592 triangles) is
//! simplified to 500 triangles (the lecture's count) by meshoptimizer, given a box-projection
//! atlas, and baked at 512² (normals, height, 16-ray ambient occlusion). All three are
//! rendered by lamina under one light; the triangle counts and FLIP against the dense render
//! are printed. `lamina bake --demo` runs the same comparison at a million triangles.
//!
//! ```text
//! cargo run --release --example baking -- [OUT_DIR] [--grid N] [--triangles N]
//! ```

use std::path::PathBuf;

use lamina::bake::BakeOptions;
use lamina::bake::demo::{DemoOptions, run};
use lamina::{Error, Renderer, RendererConfig};

fn main() -> lamina::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)?.parse::<usize>().ok());
    let out = PathBuf::from(
        args.iter()
            .enumerate()
            .find(|(i, a)| !a.starts_with("--") && (*i == 0 || !args[i - 1].starts_with("--")))
            .map_or("target/examples", |(_, a)| a.as_str()),
    );
    let opts = DemoOptions {
        grid: value("--grid").unwrap_or(96) as u32,
        triangles: value("--triangles").unwrap_or(500),
        bake: BakeOptions { resolution: 512, ao_rays: 16, progress: false, ..BakeOptions::default() },
        image: 400,
        out: out.join("baking-demo"),
        ..DemoOptions::default()
    };
    let mut renderer = Renderer::new(&RendererConfig::default())?;
    let report = run(&opts, &mut renderer)?;
    let b = &report.bake;
    println!(
        "dense {} triangles | simplified {} triangles | simplified + baked normal map ({}² texels, {} charts)",
        b.high_triangles,
        b.low_triangles,
        opts.bake.resolution,
        b.atlas.map_or(0, |a| a.0)
    );
    for l in &report.lights {
        println!(
            "light ({:5.2}, {:5.2}, {:5.2}): FLIP against the dense render, silhouettes excluded: {:.4} without the map, {:.4} with it",
            l.direction[0], l.direction[1], l.direction[2], l.flat_inside, l.baked_inside
        );
    }
    let picture = out.join("baking.png");
    std::fs::copy(&report.picture, &picture).map_err(|e| Error::io(&picture, e))?;
    println!("{} (left to right: dense, simplified, simplified + baked normal map)", picture.display());
    Ok(())
}
