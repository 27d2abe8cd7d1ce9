//! `lamina stress` as tests: every shading function of the include files against its f64
//! twin on the device, and every adversarial scene through the float path. The CLI run in
//! `scripts/test` takes 2^20 inputs per function; these take fewer, with the same generators.

mod common;

use lamina::stress::{self, RowKind, format_table};

#[test]
fn every_shading_function_is_finite_and_within_its_bound() {
    let Some(mut r) = common::renderer("stress-functions") else { return };
    let inputs = 1 << 15;
    let rows = stress::shading_functions(&mut r, inputs).unwrap();
    let table = format_table(&rows);
    eprint!("{table}");
    assert!(rows.len() >= 18, "{table}");
    for row in &rows {
        assert_eq!(row.kind, RowKind::Function);
        assert_eq!(row.inputs, inputs as u64);
        assert!(row.passed(), "{} failed:\n{table}", row.name);
        // The bound means something only where most inputs are judged by it.
        assert!(row.conditioned * 3 >= row.inputs, "{}: only {} inputs well-conditioned", row.name, row.conditioned);
    }
}

#[test]
fn every_adversarial_scene_is_finite_and_matches_its_check() {
    let Some(mut r) = common::renderer("stress-scenes") else { return };
    let scenes = stress::scenes::all().unwrap();
    let rows = stress::scenes::run(&mut r, &scenes).unwrap();
    let table = format_table(&rows);
    eprint!("{table}");
    assert_eq!(rows.len(), scenes.len());
    for row in &rows {
        assert_eq!(row.non_finite, 0, "{table}");
        assert!(row.passed(), "{} failed:\n{table}", row.name);
    }
}

#[test]
fn no_inputs_is_an_error_not_an_empty_table() {
    let Some(mut r) = common::renderer("stress-empty") else { return };
    let e = stress::shading_functions(&mut r, 0).unwrap_err();
    assert!(e.to_string().contains("--inputs"), "{e}");
}
