//! Projector functions: uv coordinates made from positions for meshes that have none,
//!     planar (u, v) = (x, y) · scale;  spherical (θ/2π, φ/π);  cylindrical (θ/2π, h);
//!     box: the planar projection of the face the normal points at most
//! Left to right: the `uv-planar`, `uv-spherical`, `uv-cylindrical` and `uv-box` scenes
//! (the same checker on the same meshes: only the projector differs).
//!
//! `cargo run --release --example uv_projectors -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::builtin;

fn main() -> lamina::Result<()> {
    let panels = ["planar", "spherical", "cylindrical", "box"]
        .into_iter()
        .map(|p| Ok(Panel::new(p, builtin::build(&format!("uv-{p}"))?)))
        .collect::<lamina::Result<Vec<_>>>()?;
    common::run("uv_projectors", panels)
}
