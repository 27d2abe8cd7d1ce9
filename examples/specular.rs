//! The specular-colour map: k_s from a texture in the highlight term,
//!     I_s = L_s · k_s(u, v) · max(0, r·v)^α      (Phong; Blinn-Phong uses h·n)
//! Left: the `specular` scene (only the texels with k_s > 0 shine); right: without the map
//! (the material's constant k_s everywhere).
//!
//! `cargo run --release --example specular -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("specular")?;
    let off = common::without(&on, &[MapKind::Specular]);
    common::run("specular", vec![Panel::new("specular map", on), Panel::new("no specular map", off)])
}
