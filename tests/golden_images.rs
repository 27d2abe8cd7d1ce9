//! Golden-image tests: one test per built-in scene (`golden::NAME`), generated from the
//! scene table, each comparing a 320×240 render with `tests/golden/NAME.png` by FLIP at the
//! scene's own threshold. A missing golden fails (`LAMINA_BLESS=1` writes it).

mod common;

use libtest_mimic::{Arguments, Failed, Trial};
use std::sync::Mutex;

/// One renderer for all the goldens (device creation dominates a small render), behind a
/// lock because libtest-mimic runs trials on several threads.
static RENDERER: Mutex<Option<Option<common::Checked>>> = Mutex::new(None);

fn golden(name: &'static str, threshold: f32) -> Result<(), Failed> {
    let mut guard = RENDERER.lock().unwrap_or_else(|p| p.into_inner());
    let renderer = guard.get_or_insert_with(|| common::renderer("golden"));
    let Some(r) = renderer.as_mut() else { return Ok(()) };
    let scene = lamina::scene::builtin::build(name).map_err(|e| e.to_string())?;
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let frame = common::render_checked(r, &scene, 320, 240);
        common::check_golden(name, &frame, threshold);
    }));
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
    let conclusion = libtest_mimic::run(&args, trials);
    // Tear the renderer down here, so its leak check (the object tracker) runs.
    drop(RENDERER.lock().unwrap_or_else(|p| p.into_inner()).take());
    conclusion.exit();
}
