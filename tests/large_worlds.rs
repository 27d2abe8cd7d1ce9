//! Camera-relative rendering: a scene moved far from the origin (camera, light and objects
//! together, in f64) renders like the same scene at the origin — the GPU only ever sees
//! positions relative to the eye. The scene is `lamina stress`'s large-world row.

mod common;

use glam::DVec3;
use lamina::metrics;
use lamina::stress::scenes::{LARGE_WORLD_FLIP, large_world};

#[test]
fn a_scene_far_from_the_origin_renders_like_the_one_at_it() {
    let Some(mut r) = common::renderer("large-worlds") else { return };
    let (w, h) = (256, 192);
    let origin = common::render_checked(&mut r, &large_world(DVec3::ZERO).unwrap(), w, h);
    for offset in [DVec3::splat(1e5), DVec3::splat(1e6), DVec3::new(1e6 + 0.3, -1e6 - 0.3, 1e6 + 0.3)] {
        let far = common::render_checked(&mut r, &large_world(offset).unwrap(), w, h);
        let c = metrics::compare(&origin.rgba8, &far.rgba8, w, h).unwrap();
        eprintln!("offset {offset}: FLIP {:.5}, PSNR {:.1} dB", c.flip_mean, c.psnr_db);
        assert!(f64::from(c.flip_mean) <= LARGE_WORLD_FLIP, "offset {offset}: FLIP {} against the origin", c.flip_mean);
    }
}
