//! The whole tool: simplify, lay out, write the light mesh, read it back, bake against it,
//! write the maps, and check what was written.
//!
//! The bake runs on the light mesh *as lamina reads it back from the OBJ it wrote* (vertex
//! order, the `1 − v` of OBJ texture coordinates, normalised normals, MikkTSpace tangents
//! from the loader): so the frame baked in is, by construction, the frame
//! `lamina render --scene DIR/light.obj` decodes with. At the end the OBJ and MTL are loaded
//! once more, strictly and with the maps, and that mesh must equal the one baked against
//! bit for bit.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::{DVec3, Vec3};
use image::{ImageBuffer, Luma, Rgb};

use super::{
    AngleError, BakeOptions, BakeReport, BakedMaps, DecodeFrame, atlas, bake_maps, decode_tangent_space,
    encode_tangent_space, shader_frame, simplify, tangent_map_error, tangent_map_error_with,
};
use crate::scene::obj::{ObjOptions, load_obj};
use crate::scene::{ColorSpace, MapKind, Mesh, Texture};
use crate::{Error, Result};

/// Bits per channel of the maps written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Bits {
    /// 8-bit PNG.
    #[default]
    Eight,
    /// 16-bit PNG (loaded back as 16-bit: lamina keeps the precision).
    Sixteen,
}

impl Bits {
    fn max(self) -> f64 {
        match self {
            Bits::Eight => 255.0,
            Bits::Sixteen => 65535.0,
        }
    }
}

/// What to bake and where to write it.
#[derive(Clone, Debug)]
pub struct BakeJob<'a> {
    /// The dense mesh.
    pub high: &'a Mesh,
    /// The light mesh; `None`: `high` simplified to [`BakeJob::triangles`].
    pub low: Option<&'a Mesh>,
    /// The simplification target.
    pub triangles: usize,
    /// Lay out a new atlas even when the light mesh has uvs.
    pub force_atlas: bool,
    /// The bake's settings.
    pub options: BakeOptions,
    /// Bits per channel.
    pub bits: Bits,
    /// The output folder (created).
    pub out: PathBuf,
}

/// What [`bake_to_dir`] made and measured.
#[derive(Clone, Debug)]
pub struct BakeOutput {
    /// The light mesh as lamina loads it from `light.obj` (with its tangents).
    pub low: Mesh,
    /// The maps, before quantisation.
    pub maps: BakedMaps,
    /// The bake's own figures.
    pub report: BakeReport,
    /// Triangles of the dense mesh.
    pub high_triangles: usize,
    /// Triangles of the light mesh.
    pub low_triangles: usize,
    /// meshoptimizer's error estimate, object units, when it simplified.
    pub simplify_error: Option<f64>,
    /// Charts and uv coverage of the atlas, when one was laid out.
    pub atlas: Option<(usize, f64)>,
    /// The tangent-space map as written, decoded by the renderer's frame, against the
    /// dense normals.
    pub map_error: AngleError,
    /// The same map decoded in a normalised, orthogonalised frame instead
    /// ([`DecodeFrame::Normalized`]): what a shader that does not follow MikkTSpace loses.
    pub map_error_normalized_frame: AngleError,
    /// The written map read back, decoded and encoded again.
    pub round_trip: RoundTrip,
    /// Wall time of each step, ms.
    pub timings: Vec<(&'static str, f64)>,
    /// `light.obj`.
    pub obj: PathBuf,
}

/// The written tangent-space map read back from its file, decoded to object space with the
/// renderer's frame, and encoded and quantised again.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct RoundTrip {
    /// Covered texels whose re-encoded value differs from the file's.
    pub changed_texels: usize,
    /// The largest difference of a channel, in steps of the file's precision.
    pub max_steps: u32,
    /// Covered texels compared.
    pub texels: usize,
}

/// File names in the output folder.
pub const LOW_OBJ: &str = "light.obj";
const LOW_MTL: &str = "light.mtl";
/// The tangent-space normal map (the MTL's `norm`).
pub const NORMAL_MAP: &str = "light_normal.png";
/// The object-space normal map.
pub const OBJECT_NORMAL_MAP: &str = "light_object_normal.png";
/// The height map: 0.5 on the light surface, 0 and 1 at ∓ `height_range` (see `bake.json`).
pub const HEIGHT_MAP: &str = "light_height.png";
/// The ambient-occlusion map.
pub const AO_MAP: &str = "light_ao.png";

/// Whether some triangle of `mesh` has an area: a cross product of its edges above 10⁻¹² of
/// the mesh's extent squared (taken in f64, in units of the extent, so any scale f32 holds
/// is judged alike).
fn has_area(mesh: &Mesh) -> bool {
    let (lo, hi) = mesh.bounds();
    let extent = (hi.as_dvec3() - lo.as_dvec3()).max_element();
    extent > 0.0
        && mesh.indices.chunks_exact(3).any(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize].as_dvec3() / extent);
            (b - a).cross(c - a).length() > 1e-12
        })
}

/// Runs the whole bake (see the module docs) and writes `light.obj`, `light.mtl`, the four
/// maps and `bake.json` into `job.out`.
pub fn bake_to_dir(job: &BakeJob) -> Result<BakeOutput> {
    let mut timings = Vec::new();
    let mut step = |name: &'static str, t: Instant| timings.push((name, t.elapsed().as_secs_f64() * 1e3));
    std::fs::create_dir_all(&job.out).map_err(|e| Error::io(&job.out, e))?;
    job.high.validate()?;
    for (mesh, what) in [(Some(job.high), "dense"), (job.low, "light")] {
        if let Some(mesh) = mesh.filter(|m| !has_area(m)) {
            return Err(Error::input(
                &mesh.name,
                format!(
                    "no triangle of the {what} mesh has an area (they are lines or points): there is no surface to bake"
                ),
            ));
        }
    }

    let t = Instant::now();
    let (low, simplify_error) = match job.low {
        Some(low) => (low.clone(), None),
        None => {
            let s = simplify::simplify(job.high, job.triangles)?;
            (s.mesh, Some(s.error))
        }
    };
    if simplify_error.is_some() {
        step("simplify", t);
    }
    let t = Instant::now();
    let needs_atlas = job.force_atlas || !simplify::has_uv_layout(&low);
    let (low, atlas) = if needs_atlas {
        let a = atlas::box_atlas(&low, job.options.resolution, job.options.padding)?;
        (a.mesh, Some((a.charts, a.coverage)))
    } else {
        if let Some(uv) = low.uvs.iter().find(|uv| uv.min_element() < 0.0 || uv.max_element() > 1.0) {
            return Err(Error::invalid(
                "bake",
                format!(
                    "`{}` has a uv ({}, {}) outside [0, 1]: a baked map needs one texel per surface point (pass --atlas for a new layout)",
                    low.name, uv.x, uv.y
                ),
            ));
        }
        (low, None)
    };
    if atlas.is_some() {
        step("atlas", t);
    }

    let t = Instant::now();
    let obj = job.out.join(LOW_OBJ);
    write_obj(&obj, &low)?;
    // The maps do not exist yet: read the mesh back under a material without them, and give
    // it the tangents the loader gives a normal-mapped mesh (the read at the end, with the
    // maps, checks that it did).
    write_mtl(&job.out.join(LOW_MTL), false)?;
    let low = load_low(&obj, &ObjOptions { strict: true, ..Default::default() })?.0.with_tangents()?;
    write_mtl(&job.out.join(LOW_MTL), true)?;
    step("write and reload obj", t);

    let t = Instant::now();
    let (maps, report) = bake_maps(job.high, &low, &job.options)?;
    step("bake", t);

    let t = Instant::now();
    write_maps(&job.out, &maps, report.height_range, job.bits)?;
    step("write maps", t);

    let t = Instant::now();
    let (reloaded, normal_map) = load_low(&obj, &ObjOptions { strict: true, ..Default::default() })?;
    let same = reloaded.positions == low.positions
        && reloaded.normals == low.normals
        && reloaded.uvs == low.uvs
        && reloaded.tangents == low.tangents
        && reloaded.indices == low.indices;
    if !same {
        return Err(Error::invalid(
            "bake",
            format!("{}: read back with its maps, the mesh is not the one baked against", obj.display()),
        ));
    }
    let normal_map = normal_map.ok_or_else(|| Error::input(job.out.join(LOW_MTL), "has no normal map"))?;
    let stored = texels_of(&normal_map, job.bits)?;
    let decoded: Vec<Vec3> = stored.iter().map(|&(v, _)| v).collect();
    let map_error = tangent_map_error(&low, &maps, &decoded)?;
    let map_error_normalized_frame = tangent_map_error_with(&low, &maps, &decoded, DecodeFrame::Normalized)?;
    let round_trip = round_trip(&low, &maps, &stored, job.bits);
    step("check", t);

    let out = BakeOutput {
        high_triangles: job.high.triangle_count(),
        low_triangles: low.triangle_count(),
        low,
        maps,
        report,
        simplify_error,
        atlas,
        map_error,
        map_error_normalized_frame,
        round_trip,
        timings,
        obj,
    };
    write_report(&job.out.join("bake.json"), &out, job)?;
    Ok(out)
}

/// Loads the written light mesh as `lamina render` would, merged into one mesh, with its
/// material's normal map.
fn load_low(obj: &Path, opts: &ObjOptions) -> Result<(Mesh, Option<std::sync::Arc<Texture>>)> {
    let scene = load_obj(obj, opts)?;
    let [m] = scene.meshes.as_slice() else {
        return Err(Error::input(obj, format!("holds {} meshes; the baker wrote one", scene.meshes.len())));
    };
    let normal = scene.materials[m.material].map(MapKind::Normal).map(|t| t.texture.clone());
    Ok((m.mesh.clone(), normal))
}

/// The light mesh as OBJ: `v`, `vt` (OBJ's v grows upward: `1 − v`), `vn`, one material.
/// Floats are written in Rust's shortest form that reads back to the same `f32`.
fn write_obj(path: &Path, mesh: &Mesh) -> Result<()> {
    let mut s = String::with_capacity(mesh.positions.len() * 96 + mesh.indices.len() * 12);
    let _ = writeln!(s, "# lamina bake: {} triangles\nmtllib {LOW_MTL}\no light", mesh.triangle_count());
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for uv in &mesh.uvs {
        let _ = writeln!(s, "vt {} {}", uv.x, 1.0 - uv.y);
    }
    for n in &mesh.normals {
        let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
    }
    s.push_str("usemtl baked\n");
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
    }
    std::fs::write(path, s).map_err(|e| Error::io(path, e))
}

fn write_mtl(path: &Path, with_map: bool) -> Result<()> {
    let mut s = format!(
        "# lamina bake: the light mesh's material. The other maps ({OBJECT_NORMAL_MAP}, {HEIGHT_MAP},\n\
         # {AO_MAP}) lie beside it for scene files; bake.json gives the height map's range.\n\
         newmtl baked\nKa 1 1 1\nKd 0.8 0.8 0.8\nKs 0.1 0.1 0.1\nNs 32\n"
    );
    if with_map {
        s += &format!("norm {NORMAL_MAP}\n");
    }
    std::fs::write(path, s).map_err(|e| Error::io(path, e))
}

/// Quantises `v` in [0, 1].
fn quantize(v: f64, bits: Bits) -> u16 {
    (v.clamp(0.0, 1.0) * bits.max()).round() as u16
}

fn unit_to_texel(n: Vec3, bits: Bits) -> [u16; 3] {
    n.to_array().map(|c| quantize(c as f64 * 0.5 + 0.5, bits))
}

fn write_maps(dir: &Path, maps: &BakedMaps, height_range: f64, bits: Bits) -> Result<()> {
    let size = maps.size;
    let rgb = |name: &str, v: &[Vec3]| -> Result<()> {
        let texels: Vec<u16> = v.iter().flat_map(|&n| unit_to_texel(n, bits)).collect();
        save(dir.join(name), size, Colour::Rgb(texels), bits)
    };
    rgb(NORMAL_MAP, &maps.tangent_normal)?;
    rgb(OBJECT_NORMAL_MAP, &maps.object_normal)?;
    let range = if height_range > 0.0 { height_range } else { 1.0 };
    let height: Vec<u16> = maps.height.iter().map(|&h| quantize(0.5 + h as f64 / (2.0 * range), bits)).collect();
    save(dir.join(HEIGHT_MAP), size, Colour::Grey(height), bits)?;
    let ao: Vec<u16> = maps.ao.iter().map(|&a| quantize(a as f64, bits)).collect();
    save(dir.join(AO_MAP), size, Colour::Grey(ao), bits)
}

enum Colour {
    Rgb(Vec<u16>),
    Grey(Vec<u16>),
}

fn save(path: PathBuf, size: u32, texels: Colour, bits: Bits) -> Result<()> {
    let fail = |e: image::ImageError| Error::input(&path, format!("cannot write the map: {e}"));
    let eight = |v: Vec<u16>| v.into_iter().map(|x| x as u8).collect::<Vec<u8>>();
    let bad_size = || Error::invalid("bake", "map buffer of the wrong size");
    match (texels, bits) {
        (Colour::Rgb(v), Bits::Eight) => {
            ImageBuffer::<Rgb<u8>, _>::from_raw(size, size, eight(v)).ok_or_else(bad_size)?.save(&path).map_err(fail)
        }
        (Colour::Rgb(v), Bits::Sixteen) => {
            ImageBuffer::<Rgb<u16>, _>::from_raw(size, size, v).ok_or_else(bad_size)?.save(&path).map_err(fail)
        }
        (Colour::Grey(v), Bits::Eight) => {
            ImageBuffer::<Luma<u8>, _>::from_raw(size, size, eight(v)).ok_or_else(bad_size)?.save(&path).map_err(fail)
        }
        (Colour::Grey(v), Bits::Sixteen) => {
            ImageBuffer::<Luma<u16>, _>::from_raw(size, size, v).ok_or_else(bad_size)?.save(&path).map_err(fail)
        }
    }
}

/// The tangent-space vectors of a normal map as the renderer reads them (`2·texel − 1`), and
/// the stored values in steps of `bits`.
fn texels_of(t: &Texture, bits: Bits) -> Result<Vec<(Vec3, [u16; 3])>> {
    let n = (t.width * t.height) as usize;
    let stored: Vec<[f64; 3]> = match t.color_space {
        ColorSpace::Float => (0..n).map(|i| std::array::from_fn(|c| t.rgba32f[4 * i + c] as f64)).collect(),
        ColorSpace::Linear => (0..n).map(|i| std::array::from_fn(|c| t.rgba8[4 * i + c] as f64 / 255.0)).collect(),
        ColorSpace::Srgb => return Err(Error::invalid("bake", format!("`{}` loaded as sRGB, not as data", t.name))),
    };
    Ok(stored
        .into_iter()
        .map(|v| {
            let steps = v.map(|c| (c * bits.max()).round() as u16);
            (Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32) * 2.0 - 1.0, steps)
        })
        .collect())
}

/// Decodes each covered texel of the stored map with the renderer's frame, encodes the
/// direction again and compares the quantised result with the file.
fn round_trip(low: &Mesh, maps: &BakedMaps, stored: &[(Vec3, [u16; 3])], bits: Bits) -> RoundTrip {
    let mut r = RoundTrip::default();
    for s in &maps.samples {
        let (ts, steps) = stored[s.texel as usize];
        let frame = shader_frame(low, s.triangle as usize, s.barycentric);
        let world: DVec3 = decode_tangent_space(frame, ts.as_dvec3());
        let again = unit_to_texel(encode_tangent_space(frame, world).as_vec3(), bits);
        let d = (0..3).map(|c| again[c].abs_diff(steps[c]) as u32).max().unwrap_or(0);
        r.changed_texels += usize::from(d > 0);
        r.max_steps = r.max_steps.max(d);
        r.texels += 1;
    }
    r
}

fn write_report(path: &Path, out: &BakeOutput, job: &BakeJob) -> Result<()> {
    let json = serde_json::json!({
        "high_triangles": out.high_triangles,
        "low_triangles": out.low_triangles,
        "simplify_error": out.simplify_error,
        "atlas": out.atlas.map(|(charts, coverage)| serde_json::json!({ "projector": "box", "charts": charts, "coverage": coverage })),
        "resolution": job.options.resolution,
        "bits": if job.bits == Bits::Sixteen { 16 } else { 8 },
        "bake": out.report,
        "height_map": { "file": HEIGHT_MAP, "zero_at": 0.5, "range": out.report.height_range },
        "tangent_map_error_deg": out.map_error,
        "tangent_map_error_deg_normalized_frame": out.map_error_normalized_frame,
        "round_trip": out.round_trip,
        "timings_ms": out.timings.iter().map(|(k, v)| ((*k).to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::invalid("bake", e.to_string()))?;
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}
