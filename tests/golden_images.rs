//! Golden-image tests: one test per built-in scene (`golden::NAME`), generated from the
//! scene table, each comparing a 320×240 render with `tests/golden/NAME.png` by FLIP at the
//! scene's own threshold. A missing golden fails (`LAMINA_BLESS=1` writes it).

mod common;

use libtest_mimic::{Arguments, Failed, Trial};

/// Each golden has its own renderer, so one golden's validation message cannot fail another;
/// they share warm shader and pipeline caches.
fn golden(name: &'static str, threshold: f32) -> Result<(), Failed> {
    let scene = lamina::scene::builtin::build(name).map_err(|e| e.to_string())?;
    let outcome = std::panic::catch_unwind(|| {
        let Some(mut r) = common::renderer_sharing_cache(&format!("golden::{name}"), "golden") else { return };
        let frame = common::render_checked(&mut r, &scene, 320, 240);
        common::check_golden(name, &frame, threshold);
    });
    outcome.map_err(|p| {
        let msg = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
        Failed::from(msg.unwrap_or_else(|| format!("{name}: golden test panicked")))
    })
}

fn main() {
    let args = Arguments::from_args();
    let trials = lamina::scene::builtin::list()
        .iter()
        .map(|b| {
            let (name, threshold) = (b.name, b.golden_flip);
            Trial::test(format!("golden::{name}"), move || golden(name, threshold))
        })
        .collect();
    libtest_mimic::run(&args, trials).exit();
}
