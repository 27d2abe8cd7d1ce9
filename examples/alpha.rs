//! The alpha map: opacity from a texture; masked (alpha test against a cutoff) here,
//!     discard if  α_factor · α_diffuse · α(u, v) < cutoff
//! Left: the `alpha-mask` scene (a fence you can see through); right: without the map.
//!
//! `cargo run --release --example alpha -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("alpha-mask")?;
    let off = common::without(&on, &[MapKind::Alpha]);
    common::run("alpha", vec![Panel::new("alpha map", on), Panel::new("no alpha map", off)])
}
