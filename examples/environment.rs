//! The environment map: the surroundings seen in the surface, from a cube map,
//!     reflection:  I += s · F · env(reflect(−v, n)),   F = F₀ + (1 − F₀)(1 − n·v)⁵ (Schlick)
//!     refraction:  I = (1 − s) I + s (F env(r) + (1 − F) env(refract(−v, n, 1/η)))
//! Left to right: `envmap-reflect`, the same without the environment, `envmap-refract`.
//!
//! `cargo run --release --example environment -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::scene::builtin;

fn main() -> lamina::Result<()> {
    let reflect = builtin::build("envmap-reflect")?;
    let mut plain = reflect.clone();
    for m in &mut plain.materials {
        m.environment = None;
    }
    let refract = builtin::build("envmap-refract")?;
    common::run(
        "environment",
        vec![Panel::new("reflection", reflect), Panel::new("no environment", plain), Panel::new("refraction", refract)],
    )
}
