//! The lecture's shader itself (`glsl/lecture_bump.vert/.frag`): the vertex shader moves l
//! and v into tangent space with the TBN matrix,  x_ts = (x·T, x·B, x·N),  the fragment shader
//! decodes n = 2·texel − 1 there and lights with Phong. Left: the `lecture` scene through the
//! lecture's shader; right: through lamina's general path (world space, the same equation):
//! the two agree.
//!
//! `cargo run --release --example lecture_shader -- [OUT_DIR | --window]`

mod common;

use common::Panel;
use lamina::Shading;
use lamina::scene::builtin;

fn main() -> lamina::Result<()> {
    let scene = builtin::build("lecture")?;
    let lecture = Panel { shading: Shading::Lecture, ..Panel::new("the lecture's shader", scene.clone()) };
    common::run("lecture_shader", vec![lecture, Panel::new("general path", scene)])
}
