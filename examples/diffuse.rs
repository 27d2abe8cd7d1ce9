//! The diffuse map: the lecture's diffuse term with k_d read from a texture,
//!     I_d = L_d · k_d(u, v) · max(0, n·l)
//! Left: the `diffuse` scene as built (brick texels give k_d per pixel); right: the same
//! scene without the map (k_d = the material's constant colour).
//!
//! `cargo run --release --example diffuse -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("diffuse")?;
    let off = common::without(&on, &[MapKind::Diffuse]);
    common::run("diffuse", vec![Panel::new("diffuse map", on), Panel::new("no diffuse map", off)])
}
