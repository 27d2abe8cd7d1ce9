//! `lamina bake`: simplify a dense mesh and bake its detail into maps for the light one
//! (`--demo`: the lecture's comparison on a dense mesh made in code).

use std::path::{Path, PathBuf};

use lamina::bake::demo::{DemoOptions, DemoReport};
use lamina::bake::dense::DenseShape;
use lamina::bake::{BakeJob, BakeOptions, BakeOutput, Bits, bake_to_dir};
use lamina::scene::Mesh;
use lamina::scene::obj::{ObjOptions, load_obj};
use lamina::{Error, Renderer, RendererConfig};

#[derive(clap::Args)]
pub(crate) struct BakeArgs {
    /// The dense mesh (OBJ; all its meshes together).
    #[arg(long, required_unless_present = "demo")]
    high: Option<PathBuf>,
    /// The light mesh (OBJ); without it, the dense mesh simplified to `--triangles`.
    #[arg(long, conflicts_with = "demo")]
    low: Option<PathBuf>,
    /// Triangles of the simplified mesh.
    #[arg(long, default_value_t = 1000)]
    triangles: usize,
    /// Output folder: light.obj, light.mtl, the maps, bake.json.
    #[arg(long, default_value = "bake")]
    out: PathBuf,
    /// Map width and height, texels.
    #[arg(long, default_value_t = 1024)]
    resolution: u32,
    /// Cage distance (object units); default: 1.5 × the largest distance between the meshes.
    #[arg(long)]
    cage: Option<f64>,
    /// Ambient-occlusion rays per texel (0: no AO).
    #[arg(long, default_value_t = 32)]
    ao_rays: u32,
    /// How far an occluder counts (object units); default: a tenth of the dense mesh's diagonal.
    #[arg(long)]
    ao_distance: Option<f64>,
    /// Texels of padding around the atlas charts.
    #[arg(long, default_value_t = 4)]
    padding: u32,
    /// Bits per channel of the maps: 8 or 16.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(8..=16))]
    bits: u8,
    /// Lay out a new (box-projection) atlas even if the light mesh has uvs.
    #[arg(long)]
    atlas: bool,
    /// The lecture's comparison: a dense mesh made in code, simplified, baked, and rendered
    /// three ways under three lights, with FLIP against the dense render.
    #[arg(long)]
    demo: bool,
    /// `--demo`: cells per cube-face edge of the dense mesh (12·n² triangles; 289 → 1,002,252).
    #[arg(long, default_value_t = 289, value_parser = clap::value_parser!(u32).range(1..=1024))]
    grid: u32,
    /// `--demo`: the dense surface, `sphere` (noise-displaced) or `rock` (ridged).
    #[arg(long, default_value = "sphere", value_parser = ["sphere", "rock"])]
    shape: String,
    /// `--demo`: displacement amplitude (radius units; default 0.04 sphere, 0.12 rock).
    #[arg(long)]
    amplitude: Option<f64>,
    /// `--demo`: width and height of each render.
    #[arg(long, default_value_t = 512)]
    image: u32,
}

pub(crate) fn run(config: &RendererConfig, args: BakeArgs) -> lamina::Result<()> {
    if args.bits != 8 && args.bits != 16 {
        return Err(Error::invalid("--bits", format!("{} bits: the maps are 8- or 16-bit", args.bits)));
    }
    let options = BakeOptions {
        resolution: args.resolution,
        cage: args.cage,
        ao_rays: args.ao_rays,
        ao_distance: args.ao_distance,
        padding: args.padding,
        progress: true,
    };
    let bits = if args.bits == 16 { Bits::Sixteen } else { Bits::Eight };
    if args.demo {
        let shape = match (args.shape.as_str(), args.amplitude) {
            ("rock", a) => DenseShape::Rock { amplitude: a.unwrap_or(0.12) },
            (_, a) => DenseShape::NoisySphere { amplitude: a.unwrap_or(0.04) },
        };
        let opts = DemoOptions {
            shape,
            grid: args.grid,
            triangles: args.triangles,
            bake: options,
            bits,
            image: args.image,
            out: args.out,
        };
        let mut renderer = Renderer::new(config)?;
        let report = lamina::bake::demo::run(&opts, &mut renderer)?;
        print_demo(&report);
        return Ok(());
    }
    let high_path = args.high.as_deref().ok_or_else(|| Error::invalid("--high", "a dense mesh is needed"))?;
    let high = merged(high_path)?;
    let low = args.low.as_deref().map(merged).transpose()?;
    let job = BakeJob {
        high: &high,
        low: low.as_ref(),
        triangles: args.triangles,
        force_atlas: args.atlas,
        options,
        bits,
        out: args.out,
    };
    let out = bake_to_dir(&job)?;
    print_bake(&out);
    println!("render it: lamina render --scene {}", out.obj.display());
    Ok(())
}

/// All meshes of an OBJ file as one mesh (the baker bakes one surface).
fn merged(path: &Path) -> lamina::Result<Mesh> {
    let obj = load_obj(path, &ObjOptions::default())?;
    let mut mesh = Mesh { name: path.display().to_string(), ..Mesh::default() };
    for m in &obj.meshes {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(&m.mesh.positions);
        mesh.normals.extend(&m.mesh.normals);
        mesh.uvs.extend(&m.mesh.uvs);
        mesh.indices.extend(m.mesh.indices.iter().map(|i| i + base));
    }
    mesh.validate().map_err(|e| Error::input(path, e.to_string()))?;
    Ok(mesh)
}

fn print_bake(out: &BakeOutput) {
    let r = &out.report;
    println!("dense mesh          {:>10} triangles", out.high_triangles);
    match out.simplify_error {
        Some(e) => {
            println!("light mesh          {:>10} triangles (simplified; meshoptimizer error {e:.5})", out.low_triangles)
        }
        None => println!("light mesh          {:>10} triangles", out.low_triangles),
    }
    if let Some((charts, coverage)) = out.atlas {
        println!("atlas               box projection, {charts} charts, {:.1} % of the square", coverage * 100.0);
    }
    println!(
        "bake                {} texels, {} misses, {} overlapping; cage {:.5}, height range ±{:.5}, AO {} rays within {:.4}",
        r.texels, r.misses, r.overlapping_texels, r.cage, r.height_range, r.ao_rays, r.ao_distance
    );
    println!(
        "normal map check    decoded by the renderer's frame vs the dense normals: mean {:.3}°, p99 {:.3}°, max {:.3}°",
        out.map_error.mean_deg, out.map_error.p99_deg, out.map_error.max_deg
    );
    let n = &out.map_error_normalized_frame;
    println!(
        "                    decoded in a normalised frame (not MikkTSpace): mean {:.3}°, p99 {:.3}°, max {:.3}°",
        n.mean_deg, n.p99_deg, n.max_deg
    );
    println!(
        "round trip          read back, decoded, encoded again: {} of {} texels changed, by at most {} step(s)",
        out.round_trip.changed_texels, out.round_trip.texels, out.round_trip.max_steps
    );
    let total: f64 = out.timings.iter().map(|(_, ms)| ms).sum();
    let steps: Vec<String> = out.timings.iter().map(|(k, ms)| format!("{k} {:.2} s", ms / 1e3)).collect();
    println!("time                {:.2} s: {}", total / 1e3, steps.join(", "));
}

fn print_demo(d: &DemoReport) {
    println!(
        "dense mesh made in code in {:.2} s (displacement amplitude {} radius units)",
        d.dense_ms / 1e3,
        d.amplitude
    );
    print_bake(&d.bake);
    println!();
    println!("FLIP against the dense mesh's render (mean; lower is closer):");
    println!(
        "| light direction | baked, silhouette excluded | baked, whole image | no map, silhouette excluded | no map, whole image | silhouette px |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for l in &d.lights {
        println!(
            "| ({:.2}, {:.2}, {:.2}) | {:.4} | {:.4} | {:.4} | {:.4} | {} |",
            l.direction[0],
            l.direction[1],
            l.direction[2],
            l.baked_inside,
            l.baked_all,
            l.flat_inside,
            l.flat_all,
            l.silhouette_pixels
        );
    }
    println!(
        "{} (left to right: dense, simplified, simplified + baked normal map); uploading and rendering the nine images took {:.2} s",
        d.picture.display(),
        d.render_ms / 1e3
    );
}
