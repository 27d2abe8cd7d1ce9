//! Numerical stability under stress: every shading function of the include files, evaluated
//! on the GPU over a million inputs (adversarial ones among them) against an f64 twin, and
//! adversarial scenes rendered through the float path. `lamina stress` prints both as one
//! table and fails when anything is non-finite or out of its bound.
//!
//! # The function harness
//!
//! `glsl/stress.comp` includes the very files `main.frag` includes, with `MATHS_ONLY`
//! defined: what needs the material, a sampler or a derivative is left out, and each such
//! wrapper is a thin shell around a pure function that is evaluated (the surface-gradient
//! bump around `surface_gradient_normal`, the shadow lookup around its receiver
//! plane, parallax around its march with an analytic height field in place of the map).
//! For each function (`functions.rs`):
//!
//! * **inputs** are drawn by a deterministic generator from the function's domain, with
//!   adversarial values mixed in: zero, denormal and tiny vectors, `l = −v`, `n·l` exactly
//!   0, view and light angles to 89.99°, shininess 0, 1e−6 and 1e4, texels 0 and 255, huge
//!   and tiny magnitudes;
//! * **the twin** is the same equation in f64, fed the same f32 inputs;
//! * **conditioning.** Each input is also evaluated by the twin with each continuous input
//!   slot moved by ±ε of itself (ε = 2⁻²⁰ ≈ 1e−6, well above f32's rounding of
//!   intermediates), one slot at a time; the componentwise condition number κ sums the
//!   result's changes over the slots, per result group, over ε. An input is
//!   *well-conditioned* when κ ≤ 64 for every group and it does not lie within rounding
//!   reach of one of the function's branches (each function names its gates: `n·l <= 0`,
//!   the sign of a determinant, a cut-off): there f32 arithmetic can be expected to agree
//!   with f64 to about κ · 2⁻²⁴, and the relative error must stay within the function's
//!   bound. Elsewhere (at a branch, a seam, a steep march's layer boundary, `pow` with a
//!   huge exponent) only finiteness is required — a value on either side of a
//!   discontinuity is as right as the other.
//! * **errors.** Per result group (a direction, a depth, a slope), relative error is
//!   `‖gpu − f64‖∞ / max(‖f64‖∞, scale)`, where the scale is the result's natural size for
//!   that input (the light's colour for a lighting term, 1 for a direction): below it
//!   (a term clamped to 0, a denormal that a device may flush or keep) the error is
//!   measured in units of the scale.
//!
//! What it found, and the include files now do: `normalize(0)` where a decoded texel, an
//! interpolated normal or tangent, or the surface-gradient normal has no direction
//! (`safe_normalize` with a stated fallback); `pow(0, 0)` at shininess 0 (undefined in GLSL;
//! `spec_power`); the surface gradient of a far, tiny triangle underflowing (now evaluated
//! scale-free); a shadow receiver on the light's own plane dividing by clip w = 0; and the
//! receiver slope of a large shadow map losing its digits to the difference of two rounded
//! projections (40x too steep at 8192 texels; now from the clip-space difference).

mod functions;
pub mod scenes;

use ash::vk;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::render::Renderer;
use crate::render::constants::stress as binding;
use crate::vk::command::Encoder;
use crate::vk::descriptor::{Binding, BindingKind, Resource, SetDesc};
use crate::vk::memory::BufferDesc;
use crate::vk::shader::ShaderDesc;
use functions::{Function, Output, RECORD, RESULT, Record, Rng};

/// The inputs `lamina stress` gives each function by default (2^20).
pub const DEFAULT_INPUTS: usize = 1 << 20;

/// Relative perturbation size for the condition estimate.
const EPSILON: f64 = 1.0 / (1u64 << 20) as f64;
/// The largest condition number at which an input counts as well-conditioned.
pub const MAX_CONDITION: f64 = 64.0;
/// Records per dispatch: bounds the harness's buffers (7 vec4s in, 2 out: 9.4 MiB).
const BATCH: usize = 1 << 16;

/// One row of the stress table: a shading function or an adversarial scene.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StressRow {
    /// The function (as the include files name it) or the scene.
    pub name: String,
    /// Function or scene.
    pub kind: RowKind,
    /// Inputs evaluated (function) or pixels rendered (scene).
    pub inputs: u64,
    /// Non-finite results (function) or pixels (scene). Must be 0.
    pub non_finite: u64,
    /// Inputs that were well-conditioned (functions; for a scene: the pixels compared).
    pub conditioned: u64,
    /// Largest absolute error over the well-conditioned inputs; for a scene the measure its
    /// check names (mean FLIP against the reference or the origin scene, or 0).
    pub max_abs: f64,
    /// Largest relative error over the well-conditioned inputs (functions).
    pub max_rel: f64,
    /// The bound `max_rel` (function) or `max_abs` (scene) must stay within.
    pub bound: f64,
    /// Validation messages while the row ran (its dispatches or its renders).
    pub validation_messages: u32,
    /// A description of the worst input, for a failing row.
    pub worst: Option<String>,
}

/// What a [`StressRow`] measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RowKind {
    /// A shading function against its f64 twin.
    Function,
    /// An adversarial scene through the float path.
    Scene,
}

impl StressRow {
    /// Whether the row passes: nothing non-finite, no validation message, and the error
    /// within its bound.
    pub fn passed(&self) -> bool {
        let within = match self.kind {
            RowKind::Function => self.max_rel <= self.bound,
            RowKind::Scene => self.max_abs <= self.bound,
        };
        self.non_finite == 0 && self.validation_messages == 0 && within
    }
}

/// The table as text: one line per row, with a header.
pub fn format_table(rows: &[StressRow]) -> String {
    let mut s = format!(
        "{:<52} {:>9} {:>10} {:>11} {:>11} {:>11} {:>9}  {}\n",
        "function or scene", "inputs", "non-finite", "conditioned", "max abs", "max rel", "bound", "result"
    );
    for r in rows {
        let rel = match r.kind {
            RowKind::Function => format!("{:.2e}", r.max_rel),
            RowKind::Scene => "-".into(),
        };
        let abs = match r.kind {
            RowKind::Function => format!("{:.2e}", r.max_abs),
            RowKind::Scene => format!("{:.5}", r.max_abs),
        };
        let bound = match r.kind {
            RowKind::Function => format!("{:.0e}", r.bound),
            RowKind::Scene => format!("{}", r.bound),
        };
        let verdict = if r.passed() { "ok".to_string() } else { "FAIL".to_string() };
        s += &format!(
            "{:<52} {:>9} {:>10} {:>11} {:>11} {:>11} {:>9}  {}\n",
            r.name, r.inputs, r.non_finite, r.conditioned, abs, rel, bound, verdict
        );
        if let (false, Some(w)) = (r.passed(), &r.worst) {
            s += &format!("    worst: {w}\n");
        }
    }
    s
}

/// What one input contributed.
#[derive(Clone, Copy, Default)]
struct Tally {
    non_finite: u64,
    conditioned: u64,
    max_abs: f64,
    max_rel: f64,
    /// The first non-finite input.
    first_non_finite: Option<usize>,
    /// The well-conditioned input with the largest relative error.
    worst: Option<(usize, f64)>,
}

impl Tally {
    fn merge(mut self, o: Tally) -> Tally {
        self.non_finite += o.non_finite;
        self.conditioned += o.conditioned;
        self.max_abs = self.max_abs.max(o.max_abs);
        self.max_rel = self.max_rel.max(o.max_rel);
        self.first_non_finite = match (self.first_non_finite, o.first_non_finite) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self.worst = match (self.worst, o.worst) {
            (Some(a), Some(b)) => Some(if b.1 > a.1 { b } else { a }),
            (a, b) => a.or(b),
        };
        self
    }
}

fn as_f64(r: &Record) -> [f64; RECORD] {
    r.map(f64::from)
}

/// The largest component of a group.
fn group_norm(o: &Output, (first, n): (usize, usize)) -> f64 {
    o[first..first + n].iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn group_diff(a: &Output, b: &Output, (first, n): (usize, usize)) -> f64 {
    (first..first + n).fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs()))
}

/// Compares the GPU's result for input `i` with the twin's.
fn judge(f: &Function, i: usize, record: &Record, gpu: &[f32]) -> Tally {
    let x = as_f64(record);
    let truth = (f.twin)(&x);
    let finite = |o: &[f64]| f.groups.iter().all(|&(a, n)| o[a..a + n].iter().all(|v| v.is_finite()));
    let gpu64: Output = std::array::from_fn(|k| f64::from(gpu[k]));
    if !finite(&gpu64) || !finite(&truth) {
        // A non-finite twin is a bug of the harness's domain: it fails the row just the same.
        return Tally { non_finite: 1, first_non_finite: Some(i), ..Tally::default() };
    }
    if (f.at_branch)(&x) {
        return Tally::default();
    }
    let floor = (f.floor)(&x);
    // The componentwise condition number (Skeel): each continuous input slot is moved by
    // ±ε of itself, one at a time, and the result's changes are summed over the slots —
    // the worst case of every input carrying a relative error ε. Summed, not drawn at
    // random: random signs can cancel (two terms of a dot product moving oppositely) and
    // hide an input whose f32 rounding matters (a cosine near 1 under a power of 1e4).
    let mut kappa = 0.0f64;
    let mut change = [0.0f64; RESULT];
    for slot in 0..RECORD {
        if f.discrete.contains(&slot) || x[slot] == 0.0 {
            continue;
        }
        let mut largest = [0.0f64; RESULT];
        for side in [1.0, -1.0] {
            let mut y = x;
            y[slot] *= 1.0 + side * EPSILON;
            let moved = (f.twin)(&y);
            for k in 0..RESULT {
                largest[k] = largest[k].max((moved[k] - truth[k]).abs());
            }
        }
        for k in 0..RESULT {
            change[k] += largest[k];
        }
    }
    for &(first, n) in f.groups {
        let scale = group_norm(&truth, (first, n)).max(floor);
        let moved = change[first..first + n].iter().fold(0.0f64, |m, v| m.max(*v));
        kappa = kappa.max(moved / (EPSILON * scale));
    }
    if kappa.is_nan() || kappa > MAX_CONDITION {
        return Tally::default();
    }
    let mut t = Tally { conditioned: 1, ..Tally::default() };
    for &g in f.groups {
        let d = group_diff(&gpu64, &truth, g);
        t.max_abs = t.max_abs.max(d);
        t.max_rel = t.max_rel.max(d / group_norm(&truth, g).max(floor));
    }
    t.worst = Some((i, t.max_rel));
    t
}

fn describe(f: &Function, record: &Record, gpu: &[f32]) -> String {
    let n = f.stride as usize * 4;
    let truth = (f.twin)(&as_f64(record));
    let width = f.groups.iter().map(|(a, n)| a + n).max().unwrap_or(0);
    format!("input {:?} -> gpu {:?}, f64 {:?}", &record[..n], &gpu[..width], &truth[..width])
}

/// Evaluates every shading function over `inputs` inputs each on the renderer's device and
/// against its f64 twin; one row per function.
pub fn shading_functions(renderer: &mut Renderer, inputs: usize) -> Result<Vec<StressRow>> {
    if inputs == 0 {
        return Err(Error::invalid("--inputs", "must be at least 1"));
    }
    let functions = functions::all();
    let defines: Vec<(String, String)> =
        functions.iter().enumerate().map(|(i, f)| (f.define.to_string(), i.to_string())).collect();
    let spirv = renderer.shaders.compile(&ShaderDesc { file: "stress.comp", defines: &defines })?;
    let ctx = &renderer.ctx;
    let stage = vk::ShaderStageFlags::COMPUTE;
    let layout = ctx.create_set_layout(
        "stress harness set",
        &[
            Binding { binding: binding::INPUTS, kind: BindingKind::Storage, stages: stage },
            Binding { binding: binding::OUTPUTS, kind: BindingKind::Storage, stages: stage },
        ],
    )?;
    let pipeline_layout =
        ctx.create_pipeline_layout_with_push("stress harness layout", &[&layout], Some((stage, 12)))?;
    let pipeline = ctx.create_compute_pipeline(&renderer.pipeline_cache, "stress harness", &spirv, &pipeline_layout)?;
    let max_stride = functions.iter().map(|f| f.stride as usize).max().unwrap_or(1);
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
    let mut input_buf =
        ctx.create_buffer("stress inputs", &BufferDesc::cpu_to_gpu((BATCH * max_stride * 16) as u64, usage))?;
    let output_buf =
        ctx.create_buffer("stress outputs", &BufferDesc::gpu_to_cpu((BATCH * RESULT * 4) as u64, usage))?;
    let set = ctx
        .create_sets(
            "stress harness pool",
            &[SetDesc {
                name: "stress harness".into(),
                layout: &layout,
                writes: vec![
                    (binding::INPUTS, Resource::Storage(&input_buf)),
                    (binding::OUTPUTS, Resource::Storage(&output_buf)),
                ],
            }],
        )?
        .remove(0);

    let mut rows = Vec::with_capacity(functions.len());
    for (id, f) in functions.iter().enumerate() {
        let counters = renderer.validation().clone();
        let before = counters.errors() + counters.warnings();
        let mut rng = Rng::new(0x1a41_1a00 + id as u64);
        let records: Vec<Record> = (0..inputs).map(|i| (f.generate)(&mut rng, i)).collect();
        let floats = f.stride as usize * 4;
        let mut results = vec![0f32; inputs * RESULT];
        for (chunk, out) in records.chunks(BATCH).zip(results.chunks_mut(BATCH * RESULT)) {
            let packed: Vec<f32> = chunk.iter().flat_map(|r| r[..floats].iter().copied()).collect();
            input_buf.write(0, bytemuck::cast_slice(&packed))?;
            let push: [u32; 3] = [chunk.len() as u32, id as u32, f.stride];
            let mut enc = Encoder::new(ctx, "stress dispatch")?;
            enc.dispatch(&pipeline, &[&set], bytemuck::cast_slice(&push), [chunk.len().div_ceil(64) as u32, 1, 1]);
            enc.memory_barrier(
                (vk::PipelineStageFlags2::COMPUTE_SHADER, vk::AccessFlags2::SHADER_STORAGE_WRITE),
                (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ),
            );
            let index = enc.submit()?;
            ctx.wait(index)?;
            output_buf.read(0, bytemuck::cast_slice_mut(&mut out[..chunk.len() * RESULT]))?;
        }
        let tally = records
            .par_iter()
            .enumerate()
            .map(|(i, r)| judge(f, i, r, &results[i * RESULT..(i + 1) * RESULT]))
            .reduce(Tally::default, Tally::merge);
        let at = |i: usize| describe(f, &records[i], &results[i * RESULT..(i + 1) * RESULT]);
        // A failing row shows its first non-finite input, or else its largest error.
        let worst = match tally.first_non_finite {
            Some(i) => Some(format!("non-finite: {}", at(i))),
            None => tally.worst.map(|(i, rel)| format!("largest error ({rel:.2e}): {}", at(i))),
        };
        rows.push(StressRow {
            name: f.name.to_string(),
            kind: RowKind::Function,
            inputs: inputs as u64,
            non_finite: tally.non_finite,
            conditioned: tally.conditioned,
            max_abs: tally.max_abs,
            max_rel: tally.max_rel,
            bound: f.bound,
            validation_messages: counters.errors() + counters.warnings() - before,
            worst,
        });
    }
    ctx.wait_idle()?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    //! The judge itself, without a device: a result that is wrong must fail, one that is
    //! right (the twin rounded to f32) must pass, and a branch must not be judged.
    use super::*;

    fn find(name: &str) -> Function {
        functions::all().into_iter().find(|f| f.name.starts_with(name)).expect("a function of that name")
    }

    fn rounded(f: &Function, r: &Record) -> [f32; RESULT] {
        (f.twin)(&as_f64(r)).map(|v| v as f32)
    }

    #[test]
    fn the_twin_rounded_to_f32_passes_and_a_wrong_result_fails() {
        let f = find("lambert");
        let mut rng = Rng::new(7);
        let mut judged = 0;
        for i in 0..2000 {
            let r = (f.generate)(&mut rng, i);
            let right = judge(&f, i, &r, &rounded(&f, &r));
            assert_eq!(right.non_finite, 0);
            assert!(right.max_rel <= 1e-6, "input {i}: {}", right.max_rel);
            let scale = (f.floor)(&as_f64(&r));
            if right.conditioned == 1 && scale > 0.1 {
                // Off by a thousandth of the light's intensity (the scale lambert is judged at).
                let mut wrong = rounded(&f, &r);
                wrong[0] += (1e-3 * scale) as f32;
                let t = judge(&f, i, &r, &wrong);
                assert!(t.max_rel > 9e-4 && t.max_rel > f.bound, "input {i}: a 0.1 % error judged {}", t.max_rel);
                judged += 1;
            }
        }
        assert!(judged > 100, "too few inputs judged: {judged}");
    }

    #[test]
    fn a_nan_is_counted_and_named() {
        let f = find("decode_normal ");
        let r = (f.generate)(&mut Rng::new(1), 0);
        let mut gpu = rounded(&f, &r);
        gpu[1] = f32::NAN;
        let t = judge(&f, 0, &r, &gpu);
        assert_eq!((t.non_finite, t.first_non_finite), (1, Some(0)));
    }

    #[test]
    fn an_input_at_a_branch_is_not_judged_by_the_bound() {
        // n·l = 0 exactly with shininess 0: Phong's gate decides between 0 and k_s L_s.
        let f = find("phong_specular");
        let mut r = [0.0f32; functions::RECORD];
        r[0..3].copy_from_slice(&[0.0, 0.0, 1.0]); // n
        r[4..7].copy_from_slice(&[1.0, 0.0, 0.0]); // l, in the tangent plane
        r[8..11].copy_from_slice(&[0.0, 0.6, 0.8]); // v
        r[12..15].copy_from_slice(&[1.0, 1.0, 1.0]); // k_s
        r[16..19].copy_from_slice(&[1.0, 1.0, 1.0]); // L_s
        let t = judge(&f, 0, &r, &[1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!((t.non_finite, t.conditioned), (0, 0));
    }
}
