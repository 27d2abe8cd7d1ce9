//! Writes the PNG textures that `examples/scenes/gallery.toml` uses, all made by lamina's own
//! procedural generators, so the scene file example needs no third-party assets:
//!
//! ```text
//! cargo run --example make_scene_assets        # writes examples/scenes/textures/*.png
//! cargo run -- render --scene examples/scenes/gallery.toml --out gallery.png
//! ```

use std::path::{Path, PathBuf};

use lamina::scene::{Texture, procedural};

fn save(dir: &Path, name: &str, t: &Texture) -> lamina::Result<()> {
    lamina::metrics::save_png(&dir.join(name), t.width, t.height, &t.rgba8)
}

/// The sky as a horizontal cross (4 × 3 faces), the layout `image_io::load_cube_cross` reads.
fn sky_cross(dir: &Path, size: u32) -> lamina::Result<()> {
    let cube = procedural::sky_cube(size)?;
    let cells = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)]; // +X −X +Y −Y +Z −Z
    let (w, h) = (size * 4, size * 3);
    let mut out = vec![0u8; (w * h * 4) as usize];
    let face_bytes = (size * size * 4) as usize;
    for (f, (cx, cy)) in cells.iter().enumerate() {
        let face = &cube.rgba8[f * face_bytes..(f + 1) * face_bytes];
        for y in 0..size {
            let src = &face[(y * size * 4) as usize..((y + 1) * size * 4) as usize];
            let start = (((cy * size + y) * w + cx * size) * 4) as usize;
            out[start..start + src.len()].copy_from_slice(src);
        }
    }
    lamina::metrics::save_png(&dir.join("sky_cross.png"), w, h, &out)
}

fn main() -> lamina::Result<()> {
    let dir = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| "examples/scenes/textures".into());
    let n = 128;
    save(&dir, "bricks.png", &procedural::brick_diffuse(n, n)?)?;
    let h = procedural::brick_height(n, n);
    save(&dir, "bricks_normal.png", &procedural::normal_map_from_height("bricks normal", &h, n, n, 3.0)?)?;
    save(&dir, "bricks_height.png", &procedural::height_texture("bricks height", &h, n, n)?)?;
    save(&dir, "tiles.png", &procedural::tile_diffuse(n, n)?)?;
    save(&dir, "tiles_specular.png", &procedural::tile_specular(n, n)?)?;
    save(&dir, "grid.png", &procedural::uv_grid(n)?)?;
    sky_cross(&dir, 64)?;
    println!("wrote textures to {}", dir.display());
    Ok(())
}
