//! Wavefront OBJ models and their MTL materials.
//!
//! # Geometry
//!
//! `tobj` reads the OBJ (polygons triangulated as fans, one index per vertex), or, for a
//! plain file, lamina's parallel reader (`fast.rs`), which gives the same models. Every object
//! or group (`o`/`g`, split further at each `usemtl`) becomes one [`Mesh`] with one
//! material. Three conventions are fixed here:
//!
//! * **v is flipped.** OBJ's `vt` counts v upwards from the *bottom* of the image; lamina's
//!   v = 0 is the image's *top* row. The loader stores `v = 1 − v_obj`, so an image appears
//!   on the model as the modelling tool showed it.
//! * **Missing normals are computed**, area-weighted over the triangles that share a position,
//!   but only across edges sharper than 60° apart: a sphere comes out smooth and a cube keeps
//!   its flat faces, as OBJ's usual smoothing groups would have it (tobj does not report `s`).
//!   A file whose normals are unusable (some faces without, or zero vectors) gets computed
//!   ones too, with a warning.
//! * **Non-finite numbers are errors**: a `v`, `vt` or `vn` holding NaN or infinity is
//!   reported with its line, rather than poisoning the bounds, the tangents and every pixel.
//!
//! # MTL
//!
//! MTL is parsed here, not by tobj, because tobj drops the map options (`-s`, `-o`,
//! `-clamp`, `-bm`) and line numbers. The statements and what they become:
//!
//! | statement | becomes |
//! | --- | --- |
//! | `Kd`, `Ka`, `Ks`, `Ke` *r* [*g b*] | diffuse, ambient, specular, emission colour (one value = grey) |
//! | `Ns` | shininess, raised to at least 1 |
//! | `d`, `Tr` | opacity (`Tr` = 1 − `d`) |
//! | `Ni` | index of refraction, raised to at least 1 |
//! | `illum` | see below |
//! | `map_Kd`, `map_Ka`, `map_Ks`, `map_Ke` | diffuse, ambient, specular, emission maps (sRGB) |
//! | `map_Ns` | gloss map (linear) |
//! | `map_d` | alpha map (linear) |
//! | `map_bump`, `bump` | bump (height) map (linear); `-bm` sets the bump scale |
//! | `disp` | also a bump map: lamina does not displace geometry, and shading the same height field as a bump is the closest look (a `bump` in the same material wins) |
//! | `norm` | tangent-space normal map (linear) |
//! | `refl -type cube_…` | six faces make one cube environment (sRGB; EXR: float) |
//!
//! **Colours are taken as linear.** Real MTL files are written by eye, so their `Kd` values are
//! in practice sRGB-authored; but the MTL format defines no colour space, and taking the
//! numbers as the linear factors of the shading equation keeps the file, the GPU and the CPU
//! reference in exact agreement. Maps, which do carry a convention, are decoded as listed.
//!
//! A map without its colour factor (`map_Kd` without `Kd`, …) gets factor 1, so the image shows
//! as painted; with a factor, the two multiply, as in the shading equation.
//!
//! **Transparency:** `map_d`, or `d` below 1, makes the material [`AlphaMode::Blend`]. The
//! alpha channel of `map_Kd` joins the opacity only then.
//!
//! **`illum`** (the MTL illumination models), mapped onto lamina's shading:
//!
//! | illum | meaning in MTL | lamina |
//! | --- | --- | --- |
//! | 0 | colour on, ambient off | unlit: `Kd` (and `map_Kd`) become the emission; no diffuse, ambient or specular |
//! | 1 | colour, ambient | diffuse + ambient, specular colour set to 0 |
//! | 2 (or none) | highlight on | diffuse + ambient + specular: Blinn-Phong, the half-vector form the MTL specification writes |
//! | 3, 5, 8 | + reflection | as 2, plus [`EnvironmentMode::Reflect`] of strength max(`Ks`) (1 without `Ks`) when the material has `refl` cube faces |
//! | 4, 6, 7, 9 | + glass / refraction | as 2, plus [`EnvironmentMode::Refract`] when it has `refl` faces; the see-through look then comes from refraction, so the strength is 1 − `d` (1 when `d` = 1) and `d` no longer blends |
//! | 10 | shadow matte | as 2 (shadow mattes are not supported) |
//!
//! **Map options:** `-s u [v [w]]` scales and `-o u [v [w]]` offsets the texture coordinates
//! (the [`UvTransform`]; defaults 1 and 0, `w` ignored), `-clamp on` clamps to the edge
//! ([`Wrap::ClampToEdge`]), `-bm mult` is the bump scale, and `-type` names a `refl` face.
//! These are accepted and ignored, with their arguments: `-blendu on|off`, `-blendv on|off`,
//! `-cc on|off`, `-boost f`, `-mm base gain`, `-t u [v [w]]`, `-texres n`, `-imfchan c`
//! (the red channel is what lamina reads from single-channel maps). MTL's `-s`/`-o` act in
//! OBJ's v-up texture space, so the offset is converted: lamina's `v' = s_v·v + (1 − s_v − o_v)`
//! samples the same texel as MTL's `v'_obj = s_v·v_obj + o_v`.
//!
//! Texture paths are relative to the MTL file and may contain spaces: everything after the
//! options is the file name. Statements are matched ignoring case.
//!
//! **Errors and warnings:** an unknown statement is a warning (once per statement per file)
//! and ignored — MTL has many vendor extensions. A malformed known statement (wrong number of
//! values, a non-number, a value out of range) is an error `FILE:LINE: …`; so is a texture
//! that cannot be loaded, unless [`MissingTextures::Checker`] substitutes
//! [`image_io::checker`].
//!
//! [`AlphaMode::Blend`]: super::AlphaMode::Blend
//! [`EnvironmentMode::Reflect`]: super::EnvironmentMode::Reflect
//! [`EnvironmentMode::Refract`]: super::EnvironmentMode::Refract
//! [`UvTransform`]: super::UvTransform
//! [`Wrap::ClampToEdge`]: super::Wrap::ClampToEdge
//! [`image_io::checker`]: super::image_io::checker

mod fast;
mod mtl;
mod text;

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::{BufRead, Read};
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use mtl::{MtlLib, MtlState};

use super::image_io::TextureCache;
use super::projector::ProjectorKind;
use super::warnings::Warnings;
use super::{Material, Mesh, Texture};
use crate::Error;

/// What to do when a texture named by an MTL file (or a scene file) cannot be loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MissingTextures {
    /// Fail with an error naming the MTL file, its line and the texture (the default: a
    /// test or benchmark must not silently render something else).
    #[default]
    Error,
    /// Substitute a magenta/black [`image_io::checker`](super::image_io::checker) and log a
    /// warning, so a model with a broken texture path can still be looked at.
    Checker,
}

/// How to load OBJ files and the textures of their materials.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjOptions {
    /// What a texture that cannot be loaded becomes.
    pub missing_textures: MissingTextures,
    /// Every input problem that would be a warning (see [`Warnings`]) is an error instead.
    pub strict: bool,
    /// For a bare OBJ rendered on its own ([`crate::scene::file::scene_from_obj`]): replace
    /// its uvs by this projector, fitted to the model's bounds — the cure for a model
    /// without `vt` under a textured material.
    pub uv_projector: Option<ProjectorKind>,
}

/// One mesh of an OBJ file and its material.
#[derive(Clone, Debug)]
pub struct ObjMesh {
    /// The geometry; when its material needs tangents it has them already.
    pub mesh: Mesh,
    /// Index into [`ObjScene::materials`].
    pub material: usize,
    /// Whether the file gave every vertex of this mesh a texture coordinate (`vt`); without
    /// them every uv is (0, 0) and a textured material shows one texel.
    pub has_uvs: bool,
}

/// An OBJ file's contents: meshes with material indices, the materials, and the cube
/// environment its `refl` statements describe.
#[derive(Clone, Debug)]
pub struct ObjScene {
    /// The meshes, one per object, group and material change.
    pub meshes: Vec<ObjMesh>,
    /// The MTL materials in file order, then a default one if some face has no (known)
    /// material.
    pub materials: Vec<Material>,
    /// The cube map of the first material with `refl -type cube_…` faces.
    pub environment: Option<Arc<Texture>>,
    /// Input problems that did not stop the load (see [`Warnings`]).
    pub warnings: Vec<String>,
}

impl ObjScene {
    /// Object-space bounds of all meshes `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.meshes
            .iter()
            .map(|m| m.mesh.bounds())
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }
}

/// Loads an OBJ file, the MTL files it names, and their textures (see the module docs).
pub fn load_obj(path: &Path, opts: &ObjOptions) -> crate::Result<ObjScene> {
    load_obj_cached(path, opts, &mut TextureCache::default())
}

/// [`load_obj`] sharing a texture cache with the rest of a scene.
pub(crate) fn load_obj_cached(path: &Path, opts: &ObjOptions, cache: &mut TextureCache) -> crate::Result<ObjScene> {
    let t0 = std::time::Instant::now();
    let ms = || t0.elapsed().as_secs_f64() * 1e3;
    let open_error = |e: std::io::Error| Error::input(path, format!("cannot open OBJ file: {e}"));
    let mut file = std::io::BufReader::with_capacity(1 << 16, crate::scene::open_input(path).map_err(open_error)?);
    let mut warnings = Warnings::new(opts.strict);
    // The text streams into tobj a line at a time (a 100 MB file is never held whole); only
    // a UTF-16 file, rare and small, is decoded whole first.
    let utf16 = matches!(file.fill_buf().map_err(open_error)?, [0xFF, 0xFE, ..] | [0xFE, 0xFF, ..]);
    let mut reader: text::ObjStream<Box<dyn BufRead>> = if utf16 {
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(open_error)?;
        let decoded = text::decode(path, bytes, &mut warnings)?;
        text::ObjStream::new(Box::new(std::io::Cursor::new(decoded.into_bytes())))
    } else {
        text::ObjStream::new(Box::new(file))
    };
    let state = RefCell::new(MtlState { obj: path, opts: *opts, cache, lib: MtlLib::default(), error: None, warnings });
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    // Plain files (most big ones) go through the parallel reader, which gives tobj's models;
    // it steps aside for anything else before loading a material library, and the text
    // streams into tobj. Either result goes through the same checks.
    let load_mtl = |name: &Path| state.borrow_mut().load(&dir, name);
    let fast = if utf16 { None } else { fast::load(path, load_mtl).map_err(open_error)? };
    let parser = if fast.is_some() { "the parallel reader" } else { "tobj" };
    // The parallel reader checks every face index itself; tobj reads one that points past
    // what is defined, or 0, as "absent" (`f 1/9 2/9 3/9` with no `vt` loads without uvs).
    let indices_checked = fast.is_some();
    let mut unknown_materials = Vec::new();
    let result = match fast {
        Some((models, unknown)) => {
            unknown_materials = unknown;
            Ok(Ok((models, Ok(Vec::new()))))
        }
        // tobj may overflow computing the offset of an absurd face index; a panic there is
        // input the line-by-line check below names.
        None => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            tobj::load_obj_buf(&mut reader, &tobj_options(), load_mtl)
        })),
    };
    let MtlState { lib, error, mut warnings, .. } = state.into_inner();
    if let Some(e) = error {
        return Err(e);
    }
    let line = reader.line();
    reader.finish(path, &mut warnings)?;
    let precheck = || precheck_file(path);
    let models = match result {
        Ok(Ok((models, _))) if all_finite(&models) && indices_checked && !partial_attributes(&models) => models,
        // Read by tobj, or with partial normals or uvs (which can be a relative index beyond
        // what was defined, read as "absent"): the check decides whether an index is out of
        // range (an error naming its line) or the gap is real.
        Ok(Ok((models, _))) if all_finite(&models) => {
            let used = precheck()?;
            if !indices_checked {
                // tobj's path: the names `usemtl` gives that no library defines.
                let defined: std::collections::HashSet<&str> = lib.materials.iter().map(|m| m.name.as_str()).collect();
                for name in used {
                    if !defined.contains(name.as_str()) && !unknown_materials.contains(&name) {
                        unknown_materials.push(name);
                    }
                }
            }
            models
        }
        // Something is wrong: the slower check names the line if it can, else tobj's error.
        Ok(Ok(_)) => return Err(precheck().err().unwrap_or_else(|| Error::input(path, "non-finite number"))),
        Ok(Err(e)) => return Err(precheck().err().unwrap_or_else(|| obj_error(path, e, line))),
        Err(_) => return Err(precheck().err().unwrap_or_else(|| Error::input(path, "malformed face"))),
    };
    for name in unknown_materials {
        let msg = format!("`usemtl {name}`: no material library defines `{name}`; its faces take the default material");
        warnings.warn(path.display(), msg)?;
    }
    log::info!("{}: parsed by {parser} at {:.0} ms", path.display(), ms());
    let scene = build(path, models, lib, warnings);
    log::info!("{}: meshes built at {:.0} ms", path.display(), ms());
    scene
}

/// How lamina has tobj read a file: triangles, one index per vertex, points and lines
/// dropped.
fn tobj_options() -> tobj::LoadOptions {
    // `..Default::default()` covers the fields behind tobj's optional features.
    #[allow(clippy::needless_update)]
    tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    }
}

/// The checks that name a line: they read the file again, whole, so they run only when
/// something looks wrong or tobj read the file (the parallel reader checks indices itself,
/// and reads the plain files big meshes come in).
fn precheck_file(path: &Path) -> crate::Result<Vec<String>> {
    let mut quiet = Warnings::new(false);
    let bytes = crate::scene::read_input(path).map_err(|e| Error::input(path, format!("cannot open OBJ file: {e}")))?;
    precheck(path, &text::normalize_obj(path, text::decode(path, bytes, &mut quiet)?, &mut quiet)?)
}

/// Whether some mesh has normals or texture coordinates on only some of its vertices.
fn partial_attributes(models: &[tobj::Model]) -> bool {
    models.iter().any(|m| {
        let (n, m) = (m.mesh.positions.len() / 3, &m.mesh);
        (!m.normals.is_empty() && m.normals.len() != 3 * n) || (!m.texcoords.is_empty() && m.texcoords.len() != 2 * n)
    })
}

/// Whether every number tobj read is finite (tobj parses NaN and infinity as numbers).
fn all_finite(models: &[tobj::Model]) -> bool {
    models.iter().all(|m| {
        let m = &m.mesh;
        m.positions.iter().chain(&m.normals).chain(&m.texcoords).all(|x| x.is_finite())
    })
}

/// Turns tobj's models into meshes with materials (and tangents where the material needs
/// them).
fn build(path: &Path, models: Vec<tobj::Model>, mut lib: MtlLib, mut warnings: Warnings) -> crate::Result<ObjScene> {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut default_material = None;
    let mut meshes = Vec::with_capacity(models.len());
    for model in models {
        if model.mesh.indices.is_empty() {
            continue;
        }
        let material = match model.mesh.material_id {
            Some(i) if i < lib.materials.len() => i,
            _ => *default_material.get_or_insert_with(|| {
                lib.materials.push(Material::named("default"));
                lib.materials.len() - 1
            }),
        };
        let t = std::time::Instant::now();
        let (mut mesh, has_uvs) = mesh_from_model(path, &format!("{stem}/{}", model.name), model.mesh, &mut warnings)?;
        log::info!("`{}`: converted in {:.0} ms", mesh.name, t.elapsed().as_secs_f64() * 1e3);
        if lib.materials[material].needs_tangents() {
            let t = std::time::Instant::now();
            mesh = mesh.with_tangents().map_err(|e| Error::input(path, e.to_string()))?;
            log::info!("`{}`: MikkTSpace tangents in {:.0} ms", mesh.name, t.elapsed().as_secs_f64() * 1e3);
        }
        meshes.push(ObjMesh { mesh, material, has_uvs });
    }
    if meshes.is_empty() {
        return Err(Error::input(path, "contains no triangles (no `f` statements)"));
    }
    Ok(ObjScene { meshes, materials: lib.materials, environment: lib.environment, warnings: warnings.into_vec() })
}

/// Warns that `mesh` of the OBJ at `path` has no texture coordinates although `material`
/// has maps, so every lookup reads the texel at uv (0, 0).
pub(crate) fn warn_missing_uvs(
    path: &Path,
    mesh: &Mesh,
    has_uvs: bool,
    material: &Material,
    warnings: &mut Warnings,
) -> crate::Result<()> {
    if has_uvs || material.maps.iter().all(Option::is_none) {
        return Ok(());
    }
    warnings.warn(
        path.display(),
        format!(
            "mesh `{}` has no texture coordinates (`vt`) but its material `{}` has maps, so they show one \
             texel; give it uvs with --uv-projector (or `uv_projector` in a scene file)",
            mesh.name, material.name
        ),
    )
}

/// Words tobj's errors with the file and, where the error is about one line, that line.
fn obj_error(path: &Path, e: tobj::LoadError, line: usize) -> Error {
    use tobj::LoadError as E;
    match e {
        E::FaceVertexOutOfBounds | E::FaceTexCoordOutOfBounds | E::FaceNormalOutOfBounds | E::FaceColorOutOfBounds => {
            Error::input(path, format!("a face refers to a vertex that does not exist ({e})"))
        }
        E::ReadError => at(path, line, "cannot read this line"),
        E::OpenFileFailed => Error::input(path, "cannot open a file the OBJ refers to"),
        _ => at(path, line, e),
    }
}

/// Checks what tobj does not, naming the line: `v`, `vt` and `vn` holding NaN or infinity
/// (tobj parses them as numbers), and face indices outside the file's vertices (tobj would
/// overflow computing their offsets). Relative (negative) indices count back from the
/// elements defined so far. Run only where the parallel reader did not check the file: a
/// good file is read once. Returns the names `usemtl` gives, in order, each once.
fn precheck(path: &Path, text: &str) -> crate::Result<Vec<String>> {
    let mut used: Vec<String> = Vec::new();
    let mut total = [0usize; 3];
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => total[0] += 1,
            Some("vt") => total[1] += 1,
            Some("vn") => total[2] += 1,
            _ => {}
        }
    }
    let mut so_far = [0usize; 3];
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let slot = match words.next() {
            Some("v") => 0,
            Some("vt") => 1,
            Some("vn") => 2,
            Some("f" | "l") => {
                check_face_indices(words, &so_far, &total).map_err(|m| at(path, i + 1, m))?;
                continue;
            }
            // The name as tobj takes it: the rest of the line, trimmed.
            Some("usemtl") => {
                let name = line.trim_start()["usemtl".len()..].trim();
                if !name.is_empty() && !used.iter().any(|u| u == name) {
                    used.push(name.to_owned());
                }
                continue;
            }
            _ => continue,
        };
        so_far[slot] += 1;
        if words.filter_map(|w| w.parse::<f32>().ok()).any(|x| !x.is_finite()) {
            return Err(at(path, i + 1, format!("non-finite number (NaN or infinity) in `{}`", line.trim())));
        }
    }
    Ok(used)
}

/// Checks the `v/vt/vn` indices of one face against the elements defined.
fn check_face_indices<'a>(
    corners: impl Iterator<Item = &'a str>,
    so_far: &[usize; 3],
    total: &[usize; 3],
) -> Result<(), String> {
    const WHAT: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for corner in corners {
        for (slot, part) in corner.split('/').enumerate().take(3) {
            let Ok(x) = part.parse::<i64>() else { continue };
            let in_range =
                if x < 0 { x.unsigned_abs() as usize <= so_far[slot] } else { x >= 1 && x as usize <= total[slot] };
            if !in_range {
                let have = if x < 0 { so_far[slot] } else { total[slot] };
                return Err(format!(
                    "face {} index {x} is out of range ({have} defined; indices start at 1)",
                    WHAT[slot]
                ));
            }
        }
    }
    Ok(())
}

/// Converts one tobj mesh: flips v, fills or computes normals. Also says whether the file
/// gave it texture coordinates.
fn mesh_from_model(path: &Path, name: &str, m: tobj::Mesh, warnings: &mut Warnings) -> crate::Result<(Mesh, bool)> {
    let n = m.positions.len() / 3;
    let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let has_uvs = m.texcoords.len() == 2 * n;
    let uvs = if has_uvs {
        m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], 1.0 - t[1])).collect()
    } else {
        if !m.texcoords.is_empty() {
            warnings.warn(
                path.display(),
                format!("`{name}`: some faces have texture coordinates and some not; ignoring them"),
            )?;
        }
        vec![Vec2::ZERO; n]
    };
    // Scaled by the largest component first: `vn 1e30 1e30 1e30` is a direction too, whose
    // squared length would overflow f32.
    let unit = |v: Vec3| (v / v.abs().max_element()).normalize_or_zero();
    let normals: Vec<Vec3> = m.normals.chunks_exact(3).map(|v| unit(Vec3::new(v[0], v[1], v[2]))).collect();
    let mut mesh = Mesh { name: name.into(), positions, uvs, indices: m.indices, ..Default::default() };
    if normals.len() == n && normals.iter().all(|v| *v != Vec3::ZERO) {
        mesh.normals = normals;
    } else {
        if !normals.is_empty() {
            warnings
                .warn(path.display(), format!("`{name}`: normals missing on some faces or zero; computing them"))?;
        }
        mesh = with_computed_normals(mesh);
    }
    mesh.validate().map_err(|e| Error::input(path, e.to_string()))?;
    Ok((mesh, has_uvs))
}

/// Normals for a mesh that has none: per corner, the area-weighted sum of the face normals
/// of the triangles around the same *position* whose faces are within 60° of the corner's
/// own face. Corners of one vertex that end up with different normals get separate vertices.
///
/// A position may be shared by very many triangles (the apex of a 100,000-sided cone, the
/// centre of a big polygon's fan), and summing over all of them for each of their corners
/// would take their count squared. So each corner's sum is computed once per position and
/// own face direction (a flat polygon's corners share one), and over [`NormalCones`]: runs of
/// the position's triangles with their bounding cone of directions, added whole where the
/// cone lies within 60° of the corner's face and skipped where it lies beyond.
fn with_computed_normals(mesh: Mesh) -> Mesh {
    let tri_count = mesh.indices.len() / 3;
    // Cross products: length = twice the area, so summing them weights by area. Taken in f64
    // and in units of the mesh's extent squared, as only their ratios matter: in f32 a
    // mesh 10¹⁰ across had sums whose squared length overflowed, and normalising them gave
    // zero (its normals all fell back to +y); 10¹⁹ would overflow the products themselves.
    let (lo, hi) = mesh.bounds();
    let extent = (hi.as_dvec3() - lo.as_dvec3()).max_element().max(f64::from(f32::MIN_POSITIVE));
    let face: Vec<Vec3> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize].as_dvec3() / extent);
            (b - a).cross(c - a).as_vec3()
        })
        .collect();
    let unit: Vec<Vec3> = face.iter().map(|f| f.normalize_or_zero()).collect();
    let key = |p: Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut around: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        for &i in tri {
            around.entry(key(mesh.positions[i as usize])).or_default().push(t);
        }
    }
    let cones: HashMap<[u32; 3], NormalCones> =
        around.into_iter().map(|(k, tris)| (k, NormalCones::new(tris, &face, &unit))).collect();
    let mut normal_of: HashMap<([u32; 3], [u32; 3]), Vec3> = HashMap::new();
    let mut out = Mesh { name: mesh.name.clone(), ..Default::default() };
    let mut vertex_of: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    for t in 0..tri_count {
        let own = unit[t];
        for k in 0..3 {
            let i = mesh.indices[3 * t + k];
            let at = key(mesh.positions[i as usize]);
            let n = *normal_of.entry((at, key(own))).or_insert_with(|| cones[&at].normal(own, &face, &unit));
            let v = *vertex_of.entry((i, key(n))).or_insert_with(|| {
                out.positions.push(mesh.positions[i as usize]);
                out.uvs.push(mesh.uvs[i as usize]);
                if let Some(uv1) = mesh.uvs1.get(i as usize) {
                    out.uvs1.push(*uv1);
                }
                out.normals.push(n);
                out.positions.len() as u32 - 1
            });
            out.indices.push(v);
        }
    }
    out
}

/// The triangles around one position, in runs of [`NormalCones::RUN`] (in file order, so a
/// fan's neighbours share a run), each with the sum of its face vectors (added in order, so
/// a run summed whole and face by face give the same bits) and the cone that holds its unit
/// face normals: its axis and half angle (π where a face has no direction).
struct NormalCones {
    tris: Vec<usize>,
    runs: Vec<(Vec3, Vec3, f32)>,
}

impl NormalCones {
    const RUN: usize = 32;
    /// A corner's face and the faces summed into its normal: within 60°.
    const CREASE_COS: f32 = 0.5;

    fn new(tris: Vec<usize>, face: &[Vec3], unit: &[Vec3]) -> Self {
        let runs = tris
            .chunks(Self::RUN)
            .map(|run| {
                let sum = run.iter().map(|&u| face[u]).sum::<Vec3>();
                let axis = run.iter().map(|&u| unit[u]).sum::<Vec3>().normalize_or_zero();
                let degenerate = axis == Vec3::ZERO || run.iter().any(|&u| unit[u] == Vec3::ZERO);
                let cos = run.iter().map(|&u| unit[u].dot(axis)).fold(1.0f32, f32::min);
                (sum, axis, if degenerate { std::f32::consts::PI } else { cos.clamp(-1.0, 1.0).acos() })
            })
            .collect();
        Self { tris, runs }
    }

    /// The normal of a corner whose own face's direction is `own` (zero for a degenerate
    /// face, which takes every face around it).
    fn normal(&self, own: Vec3, face: &[Vec3], unit: &[Vec3]) -> Vec3 {
        // Rounding margin for the whole-run decisions: a run within it of the crease is
        // summed face by face, as the exact test decides.
        const MARGIN: f32 = 1e-4;
        let near = |u: usize| own == Vec3::ZERO || unit[u].dot(own) >= Self::CREASE_COS;
        let mut n = Vec3::ZERO;
        for (r, &(sum, axis, half)) in self.runs.iter().enumerate() {
            let run = &self.tris[r * Self::RUN..((r + 1) * Self::RUN).min(self.tris.len())];
            // The nearest and farthest a face of the run can be from `own`: the angle to the
            // axis narrowed and widened by the cone's half angle.
            let to_axis = own.dot(axis).clamp(-1.0, 1.0).acos();
            let farthest = (to_axis + half).min(std::f32::consts::PI).cos();
            let nearest = (to_axis - half).max(0.0).cos();
            if own == Vec3::ZERO || farthest >= Self::CREASE_COS + MARGIN {
                n += sum;
            } else if nearest >= Self::CREASE_COS - MARGIN {
                n += run.iter().filter(|&&u| near(u)).map(|&u| face[u]).sum::<Vec3>();
            }
        }
        let mut n = n.normalize_or_zero();
        if n == Vec3::ZERO {
            n = self.tris.iter().map(|&u| face[u]).sum::<Vec3>().normalize_or_zero();
        }
        if n == Vec3::ZERO {
            n = Vec3::Y; // every triangle here is degenerate: any unit normal will do
        }
        n
    }
}

/// An error `FILE:LINE: message`.
fn at(path: &Path, line: usize, msg: impl std::fmt::Display) -> Error {
    Error::input(format!("{}:{line}", path.display()), msg.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition `with_computed_normals` implements, summed face by face for every
    /// corner: the normal of triangle `t`'s corner `k`.
    fn brute_force(mesh: &Mesh, t: usize, k: usize) -> Vec3 {
        let face = |u: usize| {
            let [a, b, c] = [0, 1, 2].map(|j| mesh.positions[mesh.indices[3 * u + j] as usize]);
            (b - a).cross(c - a)
        };
        let p = mesh.positions[mesh.indices[3 * t + k] as usize];
        let tris: Vec<usize> = (0..mesh.indices.len() / 3)
            .filter(|&u| (0..3).any(|j| mesh.positions[mesh.indices[3 * u + j] as usize] == p))
            .collect();
        let own = face(t).normalize_or_zero();
        let near = |u: &&usize| own == Vec3::ZERO || face(**u).normalize_or_zero().dot(own) >= 0.5;
        let n = tris.iter().filter(near).map(|&u| face(u)).sum::<Vec3>().normalize_or_zero();
        let n = if n == Vec3::ZERO { tris.iter().map(|&u| face(u)).sum::<Vec3>().normalize_or_zero() } else { n };
        if n == Vec3::ZERO { Vec3::Y } else { n }
    }

    /// A fan of `sides` triangles around an apex at height `h(i)` over a unit circle: a
    /// cone, a flat polygon, or a crumpled one with creases, some faces degenerate.
    fn fan(sides: u32, rim: impl Fn(u32) -> f32, degenerate_every: u32) -> Mesh {
        let mut m = Mesh { name: "fan".into(), ..Default::default() };
        m.positions.push(Vec3::new(0.0, 1.0, 0.0));
        for i in 0..sides {
            let a = std::f32::consts::TAU * i as f32 / sides as f32;
            m.positions.push(Vec3::new(a.cos(), rim(i), a.sin()));
        }
        for i in 0..sides {
            let (b, c) = (1 + i, 1 + (i + 1) % sides);
            let c = if degenerate_every > 0 && i % degenerate_every == 0 { b } else { c };
            m.indices.extend([0, c, b]);
        }
        m.uvs = vec![Vec2::ZERO; m.positions.len()];
        m
    }

    #[test]
    fn computed_normals_are_the_crease_limited_sums_around_each_position() {
        let mut seed = 12345u32;
        let mut random = move || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32
        };
        let heights: Vec<f32> = (0..300).map(|_| random() * 3.0 - 1.5).collect();
        let cases = [
            ("cone", fan(300, |_| 0.0, 0)),
            ("flat polygon", fan(300, |_| 1.0, 0)),
            ("crumpled", fan(300, |i| heights[i as usize], 0)),
            ("crumpled, some faces degenerate", fan(300, |i| heights[i as usize], 7)),
            ("small", fan(5, |i| heights[i as usize], 0)),
        ];
        for (what, mesh) in cases {
            let out = with_computed_normals(mesh.clone());
            assert_eq!(out.indices.len(), mesh.indices.len(), "{what}");
            let mut distinct = std::collections::HashSet::new();
            for t in 0..mesh.indices.len() / 3 {
                for k in 0..3 {
                    let v = out.indices[3 * t + k] as usize;
                    assert_eq!(out.positions[v], mesh.positions[mesh.indices[3 * t + k] as usize], "{what}");
                    let want = brute_force(&mesh, t, k);
                    let got = out.normals[v];
                    assert!((got - want).length() < 1e-5, "{what}: triangle {t} corner {k}: {got} against {want}");
                    distinct
                        .insert((mesh.indices[3 * t + k], [want.x, want.y, want.z].map(|x| (x * 1e4).round() as i32)));
                }
            }
            // A vertex per distinct (position, normal): corners that sum the same faces share one.
            assert_eq!(out.positions.len(), distinct.len(), "{what}");
        }
    }

    /// Normals do not depend on the mesh's scale, up to the coordinates f32 holds: in f32 a
    /// 300-sided fan 10¹⁰ across summed face vectors whose squared length overflowed, and its
    /// normals fell back to +y.
    #[test]
    fn computed_normals_are_the_same_at_every_scale() {
        let mesh = fan(300, |i| ((i * 37 % 11) as f32 - 5.0) * 0.2, 0);
        let unit = with_computed_normals(mesh.clone());
        for scale in [1e-30f32, 1e-10, 1e10, 1e20, 1e37] {
            let mut big = mesh.clone();
            big.positions.iter_mut().for_each(|p| *p *= scale);
            let out = with_computed_normals(big);
            assert_eq!(out.normals.len(), unit.normals.len(), "scale {scale}");
            for (got, want) in out.normals.iter().zip(&unit.normals) {
                assert!((*got - *want).length() < 1e-5, "scale {scale}: {got} against {want}");
            }
        }
    }
}
