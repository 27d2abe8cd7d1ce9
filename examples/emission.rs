//! The emission map: light the surface gives off itself, independent of lights and normals,
//!     I = k_e(u, v) + (the lit terms)
//! Left: the `emission` scene (the glowing pattern); right: without the map.
//!
//! `cargo run --release --example emission -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("emission")?;
    let off = common::without(&on, &[MapKind::Emission]);
    common::run("emission", vec![Panel::new("emission map", on), Panel::new("no emission map", off)])
}
