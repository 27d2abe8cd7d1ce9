//! Multisampling against closed forms: with 4 samples a pixel on a silhouette, or on the
//! edge of an alpha-tested material (alpha-to-coverage), holds the fraction of its area the
//! surface covers, within what 4 samples can resolve — and markedly closer to that exact
//! fraction than one sample a pixel. The exact fraction is integrated here, independently of
//! the renderer, on a 32 × 32 grid per pixel. With sample shading (supersampling) the same
//! holds inside a surface: a texture finer than the pixels averages to its exact area mean,
//! where multisampling alone shades the interior once a pixel.

mod common;

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use lamina::scene::{
    AlphaMode, Camera, ColorSpace, Filter, MapKind, Material, Mesh, Object, Scene, Texture, TextureMap, Wrap, shapes,
};
use lamina::{Frame, RenderOptions};

const W: u32 = 96;
const H: u32 = 72;
/// The camera looks down −Z from z = 3 with this vertical field of view at a quad in z = 0,
/// which the projection maps to the image by a similarity: `PX_PER_UNIT` pixels a unit.
const FOV_Y: f32 = 0.8;
const EYE_Z: f32 = 3.0;

fn px_per_unit() -> f64 {
    (H as f64 / 2.0) / (EYE_Z as f64 * (FOV_Y as f64 / 2.0).tan())
}

/// An unlit white (emission-only) quad of `side` units, turned by `angle` about the view
/// axis, on black: every pixel's linear value is the covered fraction of its area.
fn scene(material: Material, side: f32, angle: f32) -> Scene {
    let mesh: Mesh = shapes::quad("quad", side, side, Vec2::ONE).with_tangents().unwrap();
    let mut s = Scene::new(
        "msaa test",
        Camera {
            eye: Vec3::new(0.0, 0.0, EYE_Z).as_dvec3(),
            target: Vec3::ZERO.as_dvec3(),
            up: Vec3::Y,
            fov_y: FOV_Y,
            near: 0.1,
        },
    );
    s.materials = vec![material];
    s.objects = vec![Object::new(Arc::new(mesh), 0, Mat4::from_rotation_z(angle))];
    s
}

fn white() -> Material {
    Material {
        diffuse_color: Vec3::ZERO,
        ambient_color: Vec3::ZERO,
        specular_color: Vec3::ZERO,
        emission_color: Vec3::ONE,
        ..Material::named("white")
    }
}

/// Each pixel's exact covered fraction of `inside(x, y)` (object-space point of the quad's
/// plane, after undoing the rotation), by a 32 × 32 midpoint rule.
fn exact_coverage(angle: f64, inside: impl Fn(f64, f64) -> bool) -> Vec<f64> {
    exact_mean(angle, |u, v| if inside(u, v) { 1.0 } else { 0.0 })
}

/// Mean and largest absolute difference between the rendered red channel (linear) and the
/// exact coverage, over pixels that are neither fully inside nor fully outside.
fn edge_error(frame: &Frame, exact: &[f64]) -> (f64, f64, usize) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0);
    for (i, &e) in exact.iter().enumerate() {
        if e > 0.0 && e < 1.0 {
            let got = frame.linear[i * 4] as f64;
            let d = (got - e).abs();
            sum += d;
            max = max.max(d);
            n += 1;
        }
    }
    (sum / n.max(1) as f64, max, n)
}

fn render(r: &mut lamina::Renderer, s: &Scene, msaa: u32) -> Frame {
    common::render_checked_with(r, s, &RenderOptions::new(W, H).msaa(msaa).float_output(true))
}

/// A renderer (sharing the MSAA tests' cache) whose device can shade every sample; `None`
/// (the test is skipped, saying why) without Vulkan or without `sampleRateShading`.
fn supersampling_renderer(name: &str) -> Option<common::Checked> {
    let r = common::renderer_sharing_cache(name, "msaa")?;
    if !r.device_info().sample_rate_shading {
        eprintln!("skipped: {} lacks sampleRateShading", r.device_info().name);
        return None;
    }
    Some(r)
}

/// With sample shading: the fragment shader per sample.
fn render_supersampled(r: &mut lamina::Renderer, s: &Scene, msaa: u32) -> Frame {
    let opts = RenderOptions::new(W, H).msaa(msaa).sample_shading(true).float_output(true);
    common::render_checked_with(r, s, &opts)
}

/// Mean absolute difference between the rendered red channel (linear) and `exact`, over the
/// pixels where `inside` is 1 (wholly on the surface).
fn interior_error(frame: &Frame, exact: &[f64], inside: &[f64]) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0);
    for (i, (&e, &c)) in exact.iter().zip(inside).enumerate() {
        if c == 1.0 {
            sum += (frame.linear[i * 4] as f64 - e).abs();
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

/// RGBA8 texels of a `cells`² checker: white (255) where x + y is even, else black (0);
/// alpha 255.
fn checker(cells: u32) -> Vec<u8> {
    (0..cells * cells)
        .flat_map(|i| {
            let c = if (i % cells + i / cells).is_multiple_of(2) { 255 } else { 0 };
            [c, c, c, 255]
        })
        .collect()
}

/// A white quad whose emission map is a black-and-white checker of `cells`² texels read
/// nearest at level 0: each texel is about 0.7 pixel wide, so the exact image inside the quad
/// is each pixel's area mean of the checker (0 or 1 where it hits a single texel).
fn checker_quad(cells: u32, side: f32, angle: f32) -> (Scene, impl Fn(f64, f64) -> f64) {
    let texture = Arc::new(Texture::new("checker", cells, cells, checker(cells), ColorSpace::Srgb).unwrap());
    let mut m = white();
    m.set_map(MapKind::Emission, Some(TextureMap::new(texture).filter(Filter::Nearest).wrap(Wrap::Repeat)));
    let half = side as f64 / 2.0;
    // Quad point (x, y) → uv (x/side + 1/2, 1/2 − y/side) → the texel, as the nearest filter
    // picks it (floor of uv · cells).
    let value = move |x: f64, y: f64| {
        if x.abs() >= half || y.abs() >= half {
            return 0.0;
        }
        let (u, v) = (x / side as f64 + 0.5, 0.5 - y / side as f64);
        let (tx, ty) = ((u * cells as f64).floor() as i64, (v * cells as f64).floor() as i64);
        if (tx + ty).rem_euclid(2) == 0 { 1.0 } else { 0.0 }
    };
    // The sampler's own nearest texel at each sample: the value the tests integrate.
    let mut s = scene(m, side, angle);
    s.texel_aa = false;
    (s, value)
}

/// [`checker_quad`]'s scene with what the tests measure it against: each pixel's exact
/// checker mean, and whether the pixel lies wholly inside the quad (coverage 1).
fn checker_truth(cells: u32, side: f32, angle: f32) -> (Scene, Vec<f64>, Vec<f64>) {
    let (s, value) = checker_quad(cells, side, angle);
    let half = side as f64 / 2.0;
    let exact = exact_mean(angle as f64, value);
    let inside = exact_coverage(angle as f64, |u, v| u.abs() < half && v.abs() < half);
    (s, exact, inside)
}

/// Each pixel's exact mean of `value(x, y)` over its area (object-space point of the quad's
/// plane, after undoing the rotation), by a 32 × 32 midpoint rule.
fn exact_mean(angle: f64, value: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    grid_mean(angle, value, 32)
}

/// Each pixel's mean of `value(x, y)` at the centres of an `n` × `n` grid of its sub-pixels:
/// the midpoint rule, and what a supersampled image by `n` with one sample a drawn pixel
/// holds exactly.
fn grid_mean(angle: f64, value: impl Fn(f64, f64) -> f64, n: u32) -> Vec<f64> {
    let s = px_per_unit();
    let (sin, cos) = angle.sin_cos();
    let mut out = Vec::with_capacity((W * H) as usize);
    for py in 0..H {
        for px in 0..W {
            let mut sum = 0.0;
            for j in 0..n {
                for i in 0..n {
                    // Image coordinates (y down) to the world plane (y up), then into the
                    // quad's frame (rotation by −angle).
                    let x = (px as f64 + (i as f64 + 0.5) / n as f64 - W as f64 / 2.0) / s;
                    let y = (H as f64 / 2.0 - (py as f64 + (j as f64 + 0.5) / n as f64)) / s;
                    sum += value(cos * x + sin * y, -sin * x + cos * y);
                }
            }
            out.push(sum / (n * n) as f64);
        }
    }
    out
}

#[test]
fn four_samples_resolve_a_silhouette_to_its_covered_area() {
    let Some(mut r) = common::renderer("msaa") else { return };
    let (side, angle) = (1.5f32, 0.3f32);
    let s = scene(white(), side, angle);
    let half = side as f64 / 2.0;
    let exact = exact_coverage(angle as f64, |u, v| u.abs() < half && v.abs() < half);
    let one = render(&mut r, &s, 1);
    let four = render(&mut r, &s, 4);
    assert_eq!(four.stats.msaa, 4);
    let (mean1, max1, n) = edge_error(&one, &exact);
    let (mean4, max4, _) = edge_error(&four, &exact);
    eprintln!("edge error: 1 sample mean {mean1:.3}, 4 samples mean {mean4:.3} max {max4:.3}");
    assert!(n > 100, "the edge crosses {n} pixels");
    // One sample a pixel: each edge pixel is 0 or 1, a mean error near 1/4. Four samples
    // quantise to quarters: within 1/8 on average, never off by more than half.
    assert!(mean1 > 0.15, "1 sample: mean edge error {mean1:.3} (max {max1:.3})");
    assert!(mean4 < 0.1 && mean4 < 0.5 * mean1, "4 samples: mean edge error {mean4:.3} against {mean1:.3}");
    assert!(max4 <= 0.5, "4 samples: largest edge error {max4:.3}");
    // The interior and the background are unchanged by multisampling.
    for (i, &e) in exact.iter().enumerate() {
        if e == 0.0 || e == 1.0 {
            assert!((four.linear[i * 4] as f64 - e).abs() < 1e-5, "pixel {i}: {} vs {e}", four.linear[i * 4]);
        }
    }
}

#[test]
fn alpha_to_coverage_antialiases_the_edge_of_an_alpha_test() {
    let Some(mut r) = common::renderer_sharing_cache("msaa-a2c", "msaa") else { return };
    // The alpha map is a linear ramp along a tilted direction, read bilinearly at level 0: the
    // opacity is an affine function of the position, and the cutoff 0.5 cuts the quad along a
    // straight line through its centre.
    let size = 64u32;
    let dir = Vec2::new(0.8, 0.6);
    let ramp = |u: f64, v: f64| 0.5 + 0.9 * (dir.x as f64 * (u - 0.5) + dir.y as f64 * (v - 0.5));
    let mut texels = Vec::new();
    for y in 0..size {
        for x in 0..size {
            // Texel centres; row 0 is v = 0 (the image's top).
            let (u, v) = ((x as f64 + 0.5) / size as f64, (y as f64 + 0.5) / size as f64);
            let a = (ramp(u, v).clamp(0.0, 1.0) * 255.0).round() as u8;
            texels.extend([a, a, a, 255]);
        }
    }
    let texture = Arc::new(Texture::new("ramp", size, size, texels, ColorSpace::Linear).unwrap());
    let mut m = white();
    m.alpha_mode = AlphaMode::Mask { cutoff: 0.5 };
    m.set_map(MapKind::Alpha, Some(TextureMap::new(texture).filter(Filter::Linear).wrap(Wrap::ClampToEdge)));
    let (side, angle) = (1.8f32, 0.0f32);
    let s = scene(m, side, angle);
    let half = side as f64 / 2.0;
    // Quad point (x, y) in units → texture coordinates (the quad's uv is (x/side + 1/2,
    // 1/2 − y/side): v grows downwards); the fragment survives where the ramp reaches the
    // cutoff.
    let exact = exact_coverage(angle as f64, |x, y| {
        x.abs() < half && y.abs() < half && ramp(x / side as f64 + 0.5, 0.5 - y / side as f64) >= 0.5
    });
    let one = render(&mut r, &s, 1);
    let four = render(&mut r, &s, 4);
    let (mean1, _, n) = edge_error(&one, &exact);
    let (mean4, max4, _) = edge_error(&four, &exact);
    eprintln!("edge error: 1 sample mean {mean1:.3}, 4 samples mean {mean4:.3} max {max4:.3}");
    assert!(n > 60, "the edges cross {n} pixels");
    assert!(
        mean4 < 0.12 && mean4 < 0.6 * mean1,
        "alpha-to-coverage: mean edge error {mean4:.3} against {mean1:.3} without"
    );
    assert!(max4 <= 0.5, "alpha-to-coverage: largest edge error {max4:.3}");
    // Alpha-to-one: the stored image stays opaque where the fragment covered samples.
    assert!(four.rgba8.chunks_exact(4).all(|p| p[3] == 255), "alpha was stored below 1");
}

#[test]
fn sample_counts_the_device_lacks_are_errors_naming_the_offered_ones() {
    let Some(mut r) = common::renderer_sharing_cache("msaa-bad", "msaa") else { return };
    let offered = r.device_info().msaa_samples.clone();
    assert_eq!(offered.first(), Some(&1), "{offered:?}");
    let s = scene(white(), 1.0, 0.0);
    for bad in [0, 3, 128] {
        let e = r.render_offscreen(&s, &RenderOptions::new(W, H).msaa(bad)).unwrap_err().to_string();
        assert!(e.contains("msaa") && e.contains(&format!("{bad} samples")), "{e}");
        assert!(offered.iter().all(|n| e.contains(&n.to_string())), "{e}");
    }
    common::assert_clean(&r);
}

#[test]
fn non_finite_values_are_still_counted_through_the_resolve() {
    let Some(mut r) = common::renderer_sharing_cache("msaa-nan", "msaa") else { return };
    let s = scene(white(), 4.0, 0.0);
    // Through the flag's resolve (an average: a flagged sample leaves it non-zero) and the
    // float copy's (NaN stays NaN).
    // Supersampled, through the halving blits too (the flag's average stays non-zero).
    for (msaa, scale, float) in [(4, 1, false), (4, 1, true), (1, 2, false), (1, 4, false), (4, 2, true)] {
        let mut opts = RenderOptions::new(W, H).msaa(msaa).supersample(scale).float_output(float);
        opts.debug_inject_nan = true;
        let f = r.render_offscreen(&s, &opts).unwrap();
        common::assert_clean(&r);
        let what = format!("{msaa} samples, supersampled by {scale}, float copy {float}");
        assert_eq!(f.stats.nonfinite_pixels, 4 * H as u64, "{what}: the 4 leftmost columns are NaN");
    }
}

#[test]
fn sample_shading_supersamples_texture_detail_inside_a_surface() {
    let Some(mut r) = supersampling_renderer("msaa-ss") else { return };
    let (s, exact, inside) = checker_truth(72, 1.8, 0.3);
    let one = render(&mut r, &s, 1);
    let msaa = render(&mut r, &s, 4);
    let ss = render_supersampled(&mut r, &s, 4);
    assert!(!msaa.stats.sample_shading && ss.stats.sample_shading && ss.stats.msaa == 4);
    let (e1, n) = interior_error(&one, &exact, &inside);
    let (e_msaa, _) = interior_error(&msaa, &exact, &inside);
    let (e_ss, _) = interior_error(&ss, &exact, &inside);
    eprintln!("interior error: 1 sample {e1:.3}, 4x MSAA {e_msaa:.3}, 4x sample shading {e_ss:.3} ({n} pixels)");
    assert!(n > 1000, "{n} interior pixels");
    // One sample a pixel picks one of the 1-2 texels a pixel spans: about a third off on
    // average. Multisampling shades the interior once a pixel, so it is no better there;
    // four shaded samples are.
    assert!(e1 > 0.2, "1 sample: mean interior error {e1:.3}");
    assert!((e_msaa - e1).abs() < 0.02, "4x MSAA inside the surface: {e_msaa:.3} against {e1:.3}");
    assert!(e_ss < 0.6 * e1, "4x sample shading: mean interior error {e_ss:.3} against {e1:.3}");
    // Texel anti-aliasing blends the texels a pixel spans by their share of its footprint
    // at one sample a pixel: most of what four shaded samples buy, for one.
    let mut smoothed = s.clone();
    smoothed.texel_aa = true;
    let (e_aa, _) = interior_error(&render(&mut r, &smoothed, 1), &exact, &inside);
    eprintln!("interior error with texel anti-aliasing, 1 sample: {e_aa:.3}");
    assert!(e_aa < 0.6 * e1, "texel anti-aliasing: mean interior error {e_aa:.3} against {e1:.3}");
    // Outside the quad nothing is drawn, per sample or not.
    for (i, &c) in inside.iter().enumerate() {
        if c == 0.0 {
            assert_eq!(ss.linear[i * 4], 0.0, "pixel {i} outside the quad");
        }
    }
    // With one sample the switch changes nothing.
    let one_ss = render_supersampled(&mut r, &s, 1);
    assert!(!one_ss.stats.sample_shading);
    assert_eq!(one_ss.rgba8, one.rgba8, "sample shading with one sample changed the image");
}

#[test]
fn sample_shading_tests_each_sample_s_alpha() {
    let Some(mut r) = supersampling_renderer("msaa-ss-alpha") else { return };
    // A checker alpha mask finer than the pixels (cutoff 0.5, nearest): per sample, each
    // sample keeps or drops its own texel's coverage, so a pixel holds the fraction of its
    // samples on opaque texels; alpha-to-coverage from one shaded alpha a pixel cannot.
    let cells = 72u32;
    let texture = Arc::new(Texture::new("checker alpha", cells, cells, checker(cells), ColorSpace::Linear).unwrap());
    let mut m = white();
    m.alpha_mode = AlphaMode::Mask { cutoff: 0.5 };
    m.set_map(MapKind::Alpha, Some(TextureMap::new(texture).filter(Filter::Nearest).wrap(Wrap::Repeat)));
    let (side, angle) = (1.8f32, 0.3f32);
    let s = scene(m, side, angle);
    let (_, exact, inside) = checker_truth(cells, side, angle);
    let a2c = render(&mut r, &s, 4);
    let ss = render_supersampled(&mut r, &s, 4);
    let (e_a2c, _) = interior_error(&a2c, &exact, &inside);
    let (e_ss, _) = interior_error(&ss, &exact, &inside);
    eprintln!("masked interior error: alpha-to-coverage {e_a2c:.3}, sample shading {e_ss:.3}");
    assert!(e_ss < 0.6 * e_a2c, "per-sample alpha test: {e_ss:.3} against alpha-to-coverage's {e_a2c:.3}");
}

#[test]
fn sample_shading_supersamples_a_surface_seen_at_a_grazing_angle() {
    // A quad tilted 65° away about the x axis, with a checker of 16² texels read nearest:
    // under perspective, each sample must read the texel under its own position. The exact
    // image is each pixel's mean over a 32 × 32 grid of rays, each intersected with the plane.
    let Some(mut r) = supersampling_renderer("msaa-ss-tilt") else { return };
    let (side, tilt, cells) = (2.4f32, -65f32.to_radians(), 16u32);
    let (mut s, value) = checker_quad(cells, side, 0.0);
    s.objects[0].transform = Mat4::from_rotation_x(tilt).as_dmat4();
    let (sin, cos) = (tilt as f64).sin_cos();
    let tan = (FOV_Y as f64 / 2.0).tan();
    let aspect = W as f64 / H as f64;
    // The ray through image point (x, y) (pixels, y down) from the eye at (0, 0, EYE_Z), hit
    // with the plane rotated by `tilt` about x through the origin; the hit in the quad's frame.
    let hit = |x: f64, y: f64| -> Option<(f64, f64)> {
        let d = [(2.0 * x / W as f64 - 1.0) * tan * aspect, (1.0 - 2.0 * y / H as f64) * tan, -1.0];
        // Plane normal: the rotation of +z.
        let n = [0.0, -sin, cos];
        let denom = d[1] * n[1] + d[2] * n[2];
        let t = -(EYE_Z as f64 * n[2]) / denom;
        // Behind the eye, or parallel to the plane (t is then infinite or NaN).
        if t.is_nan() || t <= 0.0 || t.is_infinite() {
            return None;
        }
        let p = [t * d[0], t * d[1], EYE_Z as f64 + t * d[2]];
        // Undo the rotation: rotate by −tilt about x.
        Some((p[0], cos * p[1] + sin * p[2]))
    };
    let half = side as f64 / 2.0;
    let n = 32;
    let (mut exact, mut inside) = (Vec::new(), Vec::new());
    for py in 0..H {
        for px in 0..W {
            let (mut sum, mut on) = (0.0, 0);
            for j in 0..n {
                for i in 0..n {
                    let (x, y) = (px as f64 + (i as f64 + 0.5) / n as f64, py as f64 + (j as f64 + 0.5) / n as f64);
                    if let Some((qx, qy)) = hit(x, y).filter(|(qx, qy)| qx.abs() < half && qy.abs() < half) {
                        sum += value(qx, qy);
                        on += 1;
                    }
                }
            }
            exact.push(sum / (n * n) as f64);
            inside.push(if on == n * n { 1.0 } else { 0.0 });
        }
    }
    let one = render(&mut r, &s, 1);
    let ss = render_supersampled(&mut r, &s, 4);
    let (e1, count) = interior_error(&one, &exact, &inside);
    let (e_ss, _) = interior_error(&ss, &exact, &inside);
    eprintln!("tilted checker interior error: 1 sample {e1:.3}, 4x sample shading {e_ss:.3} ({count} pixels)");
    assert!(count > 500, "{count} interior pixels");
    // Four samples each at its own texel: about a quarter of one sample's error (0.040
    // against 0.144 here); inputs interpolated at the wrong places under perspective read
    // neighbouring texels and land near half of it (0.081 with llvmpipe's `sample in`).
    assert!(e_ss < 0.4 * e1, "4x sample shading at a grazing angle: {e_ss:.3} against {e1:.3}");
}

#[test]
fn reloaded_shaders_rebuild_the_supersampled_pipelines_the_frames_draw_with() {
    let Some(mut r) = supersampling_renderer("msaa-reload") else { return };
    let scene = lamina::scene::builtin::build("alpha-mask").unwrap();
    let mut prepared = r.prepare(scene, lamina::Shading::Specialized).unwrap();
    let opts = RenderOptions::new(W, H).msaa(4).sample_shading(true);
    let first = r.render_prepared(&mut prepared, &opts).unwrap();
    let built = first.stats.pipelines_created;
    assert!(built > 0, "a fresh renderer created no pipelines");
    r.reload_shaders(&mut prepared).unwrap();
    let again = r.render_prepared(&mut prepared, &opts).unwrap();
    common::assert_clean(&r);
    // The reload rebuilt every pipeline the frame draws with (per-sample shading, the
    // read-back output) once; a reload that built others leaves the frame to create its own.
    assert_eq!(again.stats.pipelines_created, 2 * built, "pipelines created: {built} by the first frame");
    assert_eq!(again.rgba8, first.rgba8, "the reloaded pipelines draw another image");
}

#[test]
fn shaded_samples_are_averaged_before_they_are_rounded_to_8_bits() {
    let Some(mut r) = supersampling_renderer("msaa-rounding") else { return };
    let fraction = ramp_pixels_off(&mut r);
    assert!(fraction < 0.1, "{fraction:.3} of the pixels differ: the samples were rounded before their average");
}

#[test]
fn a_device_that_cannot_blend_into_f32_resolves_in_half_floats_and_rounds_once() {
    let restricted = lamina::DeviceRestrictions { float32_resolve: true, ..Default::default() };
    let Some(mut r) = common::renderer_restricted("msaa-rounding-f16", "msaa", restricted) else { return };
    assert_eq!(r.device_info().resolve_format, ash::vk::Format::R16G16B16A16_SFLOAT);
    assert!(r.device_info().restricted.float32_resolve);
    // Half floats' rounding puts a few more pixels a step off than f32 (4.5 % here against
    // 2.3 %), far from the 27 % of samples rounded to 8 bits one by one.
    let fraction = ramp_pixels_off(&mut r);
    assert!(fraction < 0.1, "{fraction:.3} of the pixels differ in half floats");
    // Supersampling halves in the same format; the sub-pixel coverages (multiples of 1/16)
    // are exact in it.
    let (side, angle) = (1.5f32, 0.3f32);
    let s = scene(white(), side, angle);
    let half = side as f64 / 2.0;
    let grid = grid_mean(angle as f64, |u, v| if u.abs() < half && v.abs() < half { 1.0 } else { 0.0 }, 4);
    let f = common::render_checked_with(&mut r, &s, &RenderOptions::new(W, H).supersample(4).float_output(true));
    let worst = grid.iter().enumerate().map(|(i, g)| (f64::from(f.linear[i * 4]) - g).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-3, "4x supersampled in half floats: a pixel {worst} off its sub-pixels' coverage");
}

/// The fraction of a linear ramp's interior pixels where 4 shaded samples and one sample a
/// pixel are a step or more apart (see `shaded_samples_are_averaged_before_they_are_rounded_to_8_bits`).
fn ramp_pixels_off(r: &mut lamina::Renderer) -> f64 {
    // A linear ramp from black to white across the quad (4 texels, magnified, filtered
    // linearly): the value is linear in the pixel, so the mean of the 4 samples of the
    // standard pattern, which are symmetric about the centre, is the centre's value, which
    // one sample a pixel shades. Rounded once, after the resolve, the two images agree but
    // for the ramp's kinks at texel centres: 2.3 % of the pixels here (4.5 % where the
    // device resolves in half floats, whose rounding puts a few more a step off). Rounded
    // per sample, the pixels whose samples straddle a step of 8-bit sRGB (about 5 steps a
    // pixel here) come out a step off: 27 %.
    // (sRGB bytes of linear 0, 1/3, 2/3, 1: a colour map is sRGB, and filtered in linear.)
    let ramp = [0u8, 156, 213, 255].iter().flat_map(|&v| [v, v, v, 255]).collect();
    let texture = Arc::new(Texture::new("ramp", 4, 1, ramp, ColorSpace::Srgb).unwrap());
    let mut m = white();
    m.set_map(MapKind::Emission, Some(TextureMap::new(texture).filter(Filter::Linear).wrap(Wrap::ClampToEdge)));
    let side = 1.8f32;
    let s = scene(m, side, 0.0);
    let half = side as f64 / 2.0;
    let inside = exact_coverage(0.0, |u, v| u.abs() < half - 0.1 && v.abs() < half - 0.1);
    let one = render(r, &s, 1);
    let ss = render_supersampled(r, &s, 4);
    let (mut off, mut n) = (0, 0);
    for (i, &c) in inside.iter().enumerate() {
        if c == 1.0 {
            n += 1;
            off += usize::from(one.rgba8[i * 4].abs_diff(ss.rgba8[i * 4]) >= 1);
        }
    }
    let fraction = off as f64 / n as f64;
    eprintln!("4 shaded samples against 1: {off} of {n} interior pixels a step or more apart ({fraction:.3})");
    assert!(n > 1000, "{n} interior pixels");
    fraction
}

#[test]
fn supersampled_pixels_hold_their_sub_pixels_coverage_exactly() {
    let Some(mut r) = common::renderer_sharing_cache("msaa-supersample", "msaa") else { return };
    let (side, angle) = (1.5f32, 0.3f32);
    let s = scene(white(), side, angle);
    let half = side as f64 / 2.0;
    let quad = |u: f64, v: f64| if u.abs() < half && v.abs() < half { 1.0 } else { 0.0 };
    let exact = exact_coverage(angle as f64, |u, v| quad(u, v) == 1.0);
    let mut errors = Vec::new();
    for scale in [1, 2, 4] {
        let opts = RenderOptions::new(W, H).supersample(scale).float_output(true);
        let f = common::render_checked_with(&mut r, &s, &opts);
        assert_eq!(f.stats.supersample, scale);
        assert_eq!((f.width, f.height, f.linear.len()), (W, H, (W * H * 4) as usize));
        // Drawn with one sample a drawn pixel, each pixel is the mean of its scale² drawn
        // pixels' centres: the sub-pixel grid's coverage, exactly but for the blit's
        // filtering arithmetic (lavapipe: about 1e-5). A drawn centre within rounding of the
        // edge may go either way.
        let grid = grid_mean(angle as f64, quad, scale);
        let step = 1.0 / f64::from(scale * scale);
        let mut ties = 0;
        for (i, &g) in grid.iter().enumerate() {
            let got = f64::from(f.linear[i * 4]);
            let d = (got - g).abs();
            assert!(d < 1e-4 || (d - step).abs() < 1e-4, "{scale}x: pixel {i} holds {got}, its sub-pixels {g}");
            ties += usize::from(d > 1e-4);
            // The sRGB image is the float copy rounded once.
            let srgb = (lamina::metrics::encode_srgb8(got.clamp(0.0, 1.0)) as i32 - f.rgba8[i * 4] as i32).abs();
            assert!(srgb <= 1, "{scale}x: pixel {i}: sRGB {} for linear {got}", f.rgba8[i * 4]);
        }
        assert!(ties <= 2, "{scale}x: {ties} pixels a sub-pixel off the grid's coverage");
        let (mean, max, _) = edge_error(&f, &exact);
        eprintln!("{scale}x supersampled: edge error mean {mean:.3}, max {max:.3}; {ties} ties");
        errors.push(mean);
    }
    // Against the exact area: about 0.2 off at one sample, 0.06 at 4 sub-pixels and 0.02 at
    // 16 here; each doubling of the grid's side must at least nearly halve it.
    assert!(errors[1] < 0.6 * errors[0] && errors[2] < 0.6 * errors[1], "edge errors {errors:?}");
}

#[test]
fn supersampling_and_shaded_samples_multiply() {
    let Some(mut r) = supersampling_renderer("msaa-supersample-ss") else { return };
    let (s, exact, inside) = checker_truth(72, 1.8, 0.3);
    let four = render_supersampled(&mut r, &s, 4);
    let opts = RenderOptions::new(W, H).msaa(4).sample_shading(true).supersample(2).float_output(true);
    let sixteen = common::render_checked_with(&mut r, &s, &opts);
    let (e4, n) = interior_error(&four, &exact, &inside);
    let (e16, _) = interior_error(&sixteen, &exact, &inside);
    eprintln!("interior error: 4 shaded samples {e4:.3}, 4 shaded samples x 2x2 drawn pixels {e16:.3} ({n} pixels)");
    // Sixteen samples of a checker about 0.7 pixel a texel: the error of a mean of n point
    // samples falls as 1/sqrt(n), so about half of four's.
    assert!(e16 < 0.7 * e4, "16 samples: mean interior error {e16:.3} against 4 samples' {e4:.3}");
}

#[test]
fn supersampling_factors_that_cannot_be_drawn_are_errors() {
    let Some(mut r) = common::renderer_sharing_cache("msaa-supersample-bad", "msaa") else { return };
    let s = scene(white(), 1.0, 0.0);
    for bad in [0, 3, 8] {
        let e = r.render_offscreen(&s, &RenderOptions::new(W, H).supersample(bad)).unwrap_err().to_string();
        assert!(e.contains("supersample") && e.contains(&format!("{bad};")), "{e}");
    }
    let max = r.device_info().max_render_extent()[0];
    let wide = RenderOptions::new(max / 2 + 1, 4).supersample(2);
    let e = r.render_offscreen(&s, &wide).unwrap_err().to_string();
    assert!(e.contains("supersample") && e.contains(&format!("at most {max}")), "{e}");
    common::assert_clean(&r);
}

#[test]
fn withheld_capabilities_are_clear_errors_or_their_fallbacks() {
    let restricted = lamina::DeviceRestrictions {
        supersample_blits: true,
        sample_rate_shading: true,
        independent_blend: true,
        ..Default::default()
    };
    let Some(mut r) = common::renderer_restricted("msaa-restricted", "msaa", restricted) else { return };
    let info = r.device_info().clone();
    assert!(!info.supersample_blits && !info.sample_rate_shading && !info.independent_blend);
    let s = scene(white(), 4.0, 0.0);
    let e = r.render_offscreen(&s, &RenderOptions::new(W, H).supersample(2)).unwrap_err().to_string();
    assert!(e.contains("supersample") && e.contains(&info.name) && e.contains("blits"), "{e}");
    let e = r.render_offscreen(&s, &RenderOptions::new(W, H).msaa(4).sample_shading(true)).unwrap_err().to_string();
    assert!(e.contains("sampleRateShading") && e.contains(&info.name), "{e}");
    // Without independent blending the frame read back writes the float copy in place of
    // the flag, and counts the same.
    for msaa in [1, 4] {
        let mut opts = RenderOptions::new(W, H).msaa(msaa);
        opts.debug_inject_nan = true;
        let f = r.render_offscreen(&s, &opts).unwrap();
        assert_eq!(f.stats.nonfinite_pixels, 4 * H as u64, "{msaa} samples: the 4 leftmost columns are NaN");
        assert_eq!(f.linear.len(), (W * H * 4) as usize, "{msaa} samples: no float copy");
    }
    common::assert_clean(&r);
}

#[test]
fn a_device_that_cannot_filter_f32_supersamples_in_half_floats_without_the_float_copy() {
    use ash::vk::Format;
    // Filtering 32-bit floats is optional in Vulkan (many mobile GPUs lack it); half floats'
    // is required. Such a device still blends and resolves multisampled colour in f32, draws
    // supersampled colour in half floats and halves it there, and refuses only the one thing
    // that needs an f32 halving: reading the float copy back from a supersampled render.
    let restricted = lamina::DeviceRestrictions { float32_filter: true, ..Default::default() };
    let Some(mut r) = common::renderer_restricted("msaa-f32-filter", "msaa", restricted) else { return };
    let info = r.device_info().clone();
    assert!(info.supersample_blits && !info.float_copy_blits, "{info:?}");
    assert_eq!(info.supersample_format, Format::R16G16B16A16_SFLOAT);
    assert_eq!(info.resolve_format, Format::R32G32B32A32_SFLOAT, "a resolve needs no filtering");
    let (side, angle) = (1.5f32, 0.3f32);
    let s = scene(white(), side, angle);
    let half = side as f64 / 2.0;
    let grid = grid_mean(angle as f64, |u, v| if u.abs() < half && v.abs() < half { 1.0 } else { 0.0 }, 4);
    // At 4x the coverages are multiples of 1/16, exact in half floats: each sRGB byte is its
    // pixel's coverage rounded once (a drawn centre within rounding of the edge may go
    // either way: a step of 1/16).
    let f = common::render_checked_with(&mut r, &s, &RenderOptions::new(W, H).supersample(4));
    let mut ties = 0;
    for (i, &g) in grid.iter().enumerate() {
        let got = i32::from(f.rgba8[i * 4]);
        let near = |c: f64| (i32::from(lamina::metrics::encode_srgb8(c.clamp(0.0, 1.0))) - got).abs() <= 1;
        assert!(near(g) || near(g - 1.0 / 16.0) || near(g + 1.0 / 16.0), "pixel {i}: sRGB {got}, coverage {g}");
        ties += usize::from(!near(g));
    }
    assert!(ties <= 2, "{ties} pixels a sub-pixel off the grid's coverage");
    let e =
        r.render_offscreen(&s, &RenderOptions::new(W, H).supersample(2).float_output(true)).unwrap_err().to_string();
    assert!(e.contains("supersample") && e.contains("R32G32B32A32_SFLOAT") && e.contains("--float-out"), "{e}");
    // Unscaled, the float copy needs no blit: it is read back as before.
    let f = common::render_checked_with(&mut r, &s, &RenderOptions::new(W, H).msaa(4).float_output(true));
    assert_eq!(f.linear.len(), (W * H * 4) as usize);
    common::assert_clean(&r);
    // Without independent blending every frame read back writes the float copy (it counts
    // the non-finite values): then supersampling itself is refused, saying why.
    let both = lamina::DeviceRestrictions { independent_blend: true, ..restricted };
    let Some(mut r) = common::renderer_restricted("msaa-f32-filter-blend", "msaa", both) else { return };
    let e = r.render_offscreen(&s, &RenderOptions::new(W, H).supersample(2)).unwrap_err().to_string();
    assert!(e.contains("supersample") && e.contains("independentBlend"), "{e}");
    common::assert_clean(&r);
}
