//! The ambient map: the lecture's ambient term with k_a from a texture (an occlusion map),
//!     I_a = L_a · k_a(u, v)
//! Left: the `ambient` scene (the occluded corner darkens); right: without the map
//! (k_a = the diffuse colour everywhere).
//!
//! `cargo run --release --example ambient -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("ambient")?;
    let off = common::without(&on, &[MapKind::Ambient]);
    common::run("ambient", vec![Panel::new("ambient map", on), Panel::new("no ambient map", off)])
}
