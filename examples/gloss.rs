//! The gloss (specular-exponent) map: the highlight's sharpness from a texture,
//!     α(u, v) = 2^(11 g(u, v)),   I_s = L_s · k_s · max(0, h·n)^α
//! Left: the `gloss` scene (bands from dull to mirror-sharp); right: without the map (one
//! exponent everywhere).
//!
//! `cargo run --release --example gloss -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("gloss")?;
    let off = common::without(&on, &[MapKind::Gloss]);
    common::run("gloss", vec![Panel::new("gloss map", on), Panel::new("no gloss map", off)])
}
