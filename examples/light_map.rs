//! The light map: pre-computed incident light on a second uv set, reflected diffusely,
//!     I += k_d · L_map(u₁, v₁)
//! Left: the `lightmap` scene (baked light pools); right: without the map (dynamic light
//! and ambient only).
//!
//! `cargo run --release --example light_map -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("lightmap")?;
    let off = common::without(&on, &[MapKind::LightMap]);
    common::run("light_map", vec![Panel::new("light map", on), Panel::new("no light map", off)])
}
