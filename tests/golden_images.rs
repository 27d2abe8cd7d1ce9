//! Golden-image tests: each built-in scene against its committed PNG, by FLIP.

mod common;

/// Per-image FLIP-mean thresholds, beside the goldens they guard. lavapipe is deterministic,
/// so a render on the same driver matches to ~0; the margin absorbs other drivers' rounding
/// of filtering and sRGB encoding while still catching a wrong map, light or convention.
const GOLDENS: &[(&str, f32)] = &[
    ("showcase", 0.01),
    ("diffuse", 0.01),
    ("emission", 0.01),
    ("specular", 0.01),
    ("gloss", 0.01),
    ("normal-tangent", 0.01),
    ("normal-object", 0.01),
    ("bump", 0.01),
    ("alpha-mask", 0.01),
    ("alpha-blend", 0.01),
    ("lightmap", 0.01),
    ("envmap-reflect", 0.01),
    ("envmap-refract", 0.01),
    ("uv-planar", 0.01),
    ("uv-spherical", 0.01),
    ("uv-cylindrical", 0.01),
    ("uv-box", 0.01),
    ("wrap-modes", 0.005),
    ("many-objects", 0.01),
];

#[test]
fn builtin_scenes_match_their_goldens() {
    let Some(mut r) = common::renderer("golden") else { return };
    for &(name, threshold) in GOLDENS {
        let scene = lamina::scene::builtin::build(name).unwrap();
        let frame = common::render_checked(&mut r, &scene, 320, 240);
        common::check_golden(name, &frame, threshold);
    }
}

#[test]
fn every_listed_builtin_has_a_golden_threshold() {
    for s in lamina::scene::builtin::list() {
        assert!(GOLDENS.iter().any(|(n, _)| *n == s.name), "built-in `{}` has no golden", s.name);
    }
}
