//! Wrap modes (the corresponder function): where uv leaves [0, 1]², the sampler decides,
//!     repeat u − ⌊u⌋;  mirrored repeat;  clamp to edge;  clamp to border (black)
//! Left: the `wrap-modes` scene as built (one quad per mode, uv over [−1, 2]²); right:
//! every map set to repeat.
//!
//! `cargo run --release --example wrap_modes -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::{Wrap, builtin};

fn main() -> lamina::Result<()> {
    let on = builtin::build("wrap-modes")?;
    let mut all_repeat = on.clone();
    for m in &mut all_repeat.materials {
        for map in m.maps.iter_mut().flatten() {
            map.wrap = Wrap::Repeat;
        }
    }
    common::run("wrap_modes", vec![Panel::new("each its own mode", on), Panel::new("all repeat", all_repeat)])
}
