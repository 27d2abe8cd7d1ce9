//! Normal maps, tangent space and object space: the shading normal from a texture,
//!     tangent space:  n = normalize(x·T + y·B + z·N),  (x, y, z) = 2·texel − 1,  B = w·(N × T)
//!     object space:   n = normalize(M_normal · (2·texel − 1))
//! Left to right: `normal-tangent` with its map, without it; `normal-object` with its map,
//! without it. The geometry is the same in each pair: every bevel comes from the map.
//!
//! `cargo run --release --example normal_maps -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{MapKind, builtin};

fn main() -> lamina::Result<()> {
    let tangent = builtin::build("normal-tangent")?;
    let object = builtin::build("normal-object")?;
    common::run(
        "normal_maps",
        vec![
            Panel::new("tangent-space map", tangent.clone()),
            Panel::new("none", common::without(&tangent, &[MapKind::Normal])),
            Panel::new("object-space map", object.clone()),
            Panel::new("none", common::without(&object, &[MapKind::ObjectNormal])),
        ],
    )
}
