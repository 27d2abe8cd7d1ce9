//! Wavefront OBJ models and their MTL materials.
//!
//! # Geometry
//!
//! `tobj` reads the OBJ (polygons triangulated as fans, one index per vertex). Every object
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
//! **Errors:** an unknown statement is logged (`log::warn`, once per statement per file) and
//! ignored — MTL has many vendor extensions. A malformed known statement (wrong number of
//! values, a non-number, a value out of range) is an error `FILE:LINE: …`; so is a texture
//! that cannot be loaded, unless [`MissingTextures::Checker`] substitutes
//! [`image_io::checker`].

use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::image_io::{self, TextureCache};
use super::{
    AlphaMode, ColorSpace, EnvironmentMode, MapKind, Material, Mesh, SpecularModel, Texture, TextureMap, UvTransform,
    Wrap,
};
use crate::Error;

/// What to do when a texture named by an MTL file (or a scene file) cannot be loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MissingTextures {
    /// Fail with an error naming the MTL file, its line and the texture (the default: a
    /// test or benchmark must not silently render something else).
    #[default]
    Error,
    /// Substitute a magenta/black [`image_io::checker`] and log a warning, so a model with a
    /// broken texture path can still be looked at.
    Checker,
}

/// How to load OBJ files and the textures of their materials.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjOptions {
    /// What a texture that cannot be loaded becomes.
    pub missing_textures: MissingTextures,
}

/// An OBJ file's contents: meshes with material indices, the materials, and the cube
/// environment its `refl` statements describe.
#[derive(Clone, Debug)]
pub struct ObjScene {
    /// Each mesh with its index into `materials`; meshes whose material needs tangents have
    /// them already.
    pub meshes: Vec<(Mesh, usize)>,
    /// The MTL materials in file order, then a default one if some face has no (known)
    /// material.
    pub materials: Vec<Material>,
    /// The cube map of the first material with `refl -type cube_…` faces.
    pub environment: Option<Arc<Texture>>,
}

impl ObjScene {
    /// Object-space bounds of all meshes `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.meshes
            .iter()
            .map(|(m, _)| m.bounds())
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }
}

/// Loads an OBJ file, the MTL files it names, and their textures (see the module docs).
pub fn load_obj(path: &Path, opts: &ObjOptions) -> crate::Result<ObjScene> {
    load_obj_cached(path, opts, &mut TextureCache::default())
}

/// [`load_obj`] sharing a texture cache with the rest of a scene.
pub(crate) fn load_obj_cached(path: &Path, opts: &ObjOptions, cache: &mut TextureCache) -> crate::Result<ObjScene> {
    let source = std::fs::read(path).map_err(|e| Error::input(path, format!("cannot open OBJ file: {e}")))?;
    precheck(path, &source)?;
    let state = RefCell::new(MtlState { opts: *opts, cache, lib: MtlLib::default(), error: None });
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    // `..Default::default()` covers the fields behind tobj's optional features.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = LineCounter { data: &source, pos: 0, newlines: 0, partial: false };
    let result = tobj::load_obj_buf(&mut reader, &options, |name| state.borrow_mut().load(&dir, name));
    let MtlState { lib, error, .. } = state.into_inner();
    if let Some(e) = error {
        return Err(e);
    }
    let (models, _) = result.map_err(|e| obj_error(path, e, reader.line()))?;
    build(path, models, lib)
}

/// Turns tobj's models into meshes with materials (and tangents where the material needs
/// them).
fn build(path: &Path, models: Vec<tobj::Model>, mut lib: MtlLib) -> crate::Result<ObjScene> {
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
        let mut mesh = mesh_from_model(path, &format!("{stem}/{}", model.name), model.mesh)?;
        if lib.materials[material].needs_tangents() {
            mesh = mesh.with_tangents().map_err(|e| Error::input(path, e.to_string()))?;
        }
        meshes.push((mesh, material));
    }
    if meshes.is_empty() {
        return Err(Error::input(path, "contains no triangles (no `f` statements)"));
    }
    Ok(ObjScene { meshes, materials: lib.materials, environment: lib.environment })
}

/// A `BufRead` over the OBJ text that counts the lines tobj has read, so a parse error can
/// name its line (tobj reports only the kind of error).
struct LineCounter<'a> {
    data: &'a [u8],
    pos: usize,
    newlines: usize,
    partial: bool,
}

impl LineCounter<'_> {
    /// The 1-based line most recently read.
    fn line(&self) -> usize {
        self.newlines + self.partial as usize
    }
}

impl Read for LineCounter<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = buf.len().min(self.data.len() - self.pos);
        buf[..n].copy_from_slice(&self.data[self.pos..self.pos + n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for LineCounter<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(&self.data[self.pos..])
    }

    fn consume(&mut self, amt: usize) {
        let taken = &self.data[self.pos..self.pos + amt];
        if let Some(last) = taken.iter().rposition(|&b| b == b'\n') {
            self.newlines += taken.iter().filter(|&&b| b == b'\n').count();
            self.partial = last + 1 < taken.len();
        } else if amt > 0 {
            self.partial = true;
        }
        self.pos += amt;
    }
}

/// Words tobj's errors with the file and, where the error is about one line, that line.
fn obj_error(path: &Path, e: tobj::LoadError, line: usize) -> Error {
    use tobj::LoadError as E;
    match e {
        E::FaceVertexOutOfBounds | E::FaceTexCoordOutOfBounds | E::FaceNormalOutOfBounds | E::FaceColorOutOfBounds => {
            Error::input(path, format!("a face refers to a vertex that does not exist ({e})"))
        }
        E::ReadError => at(path, line, "cannot read (not UTF-8 text?)"),
        E::OpenFileFailed => Error::input(path, "cannot open a file the OBJ refers to"),
        _ => at(path, line, e),
    }
}

/// Checks what tobj does not, naming the line: `v`, `vt` and `vn` holding NaN or infinity
/// (tobj parses them as numbers), and face indices outside the file's vertices (tobj would
/// overflow computing their offsets). Relative (negative) indices count back from the
/// elements defined so far.
fn precheck(path: &Path, source: &[u8]) -> crate::Result<()> {
    let text = String::from_utf8_lossy(source);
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
            _ => continue,
        };
        so_far[slot] += 1;
        if words.filter_map(|w| w.parse::<f32>().ok()).any(|x| !x.is_finite()) {
            return Err(at(path, i + 1, format!("non-finite number (NaN or infinity) in `{}`", line.trim())));
        }
    }
    Ok(())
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

/// Converts one tobj mesh: flips v, fills or computes normals.
fn mesh_from_model(path: &Path, name: &str, m: tobj::Mesh) -> crate::Result<Mesh> {
    let n = m.positions.len() / 3;
    let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let uvs = if m.texcoords.len() == 2 * n {
        m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], 1.0 - t[1])).collect()
    } else {
        if !m.texcoords.is_empty() {
            log::warn!("{}: `{name}`: some faces have texture coordinates and some not; ignoring them", path.display());
        }
        vec![Vec2::ZERO; n]
    };
    let normals: Vec<Vec3> =
        m.normals.chunks_exact(3).map(|v| Vec3::new(v[0], v[1], v[2]).normalize_or_zero()).collect();
    let mut mesh = Mesh { name: name.into(), positions, uvs, indices: m.indices, ..Default::default() };
    if normals.len() == n && normals.iter().all(|v| *v != Vec3::ZERO) {
        mesh.normals = normals;
    } else {
        if !normals.is_empty() {
            log::warn!("{}: `{name}`: normals missing on some faces or zero; computing them", path.display());
        }
        mesh = with_computed_normals(mesh);
    }
    mesh.validate().map_err(|e| Error::input(path, e.to_string()))?;
    Ok(mesh)
}

/// Normals for a mesh that has none: per corner, the area-weighted sum of the face normals
/// of the triangles around the same *position* whose faces are within 60° of the corner's
/// own face. Corners of one vertex that end up with different normals get separate vertices.
fn with_computed_normals(mesh: Mesh) -> Mesh {
    const CREASE_COS: f32 = 0.5;
    let tri_count = mesh.indices.len() / 3;
    // Cross products: length = twice the area, so summing them weights by area.
    let face: Vec<Vec3> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            (b - a).cross(c - a)
        })
        .collect();
    let key = |p: Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let mut around: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        for &i in tri {
            around.entry(key(mesh.positions[i as usize])).or_default().push(t);
        }
    }
    let mut out = Mesh { name: mesh.name.clone(), ..Default::default() };
    let mut vertex_of: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    for t in 0..tri_count {
        let own = face[t].normalize_or_zero();
        for k in 0..3 {
            let i = mesh.indices[3 * t + k];
            let tris = &around[&key(mesh.positions[i as usize])];
            let near = |&&u: &&usize| own == Vec3::ZERO || face[u].normalize_or_zero().dot(own) >= CREASE_COS;
            let mut n = tris.iter().filter(near).map(|&u| face[u]).sum::<Vec3>().normalize_or_zero();
            if n == Vec3::ZERO {
                n = tris.iter().map(|&u| face[u]).sum::<Vec3>().normalize_or_zero();
            }
            if n == Vec3::ZERO {
                n = Vec3::Y; // every triangle here is degenerate: any unit normal will do
            }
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

// ---------------------------------------------------------------------------------------
// MTL
// ---------------------------------------------------------------------------------------

/// The materials of every MTL file an OBJ names, in the order tobj indexes them.
#[derive(Default)]
struct MtlLib {
    materials: Vec<Material>,
    environment: Option<Arc<Texture>>,
}

/// What the tobj material callback needs: it cannot return our errors, so it parks the
/// first one here.
struct MtlState<'a> {
    opts: ObjOptions,
    cache: &'a mut TextureCache,
    lib: MtlLib,
    error: Option<Error>,
}

impl MtlState<'_> {
    /// Parses the MTL file(s) of one `mtllib` statement, appending to the library, and tells
    /// tobj the names → indices (local to this file, as tobj expects).
    fn load(&mut self, dir: &Path, name: &Path) -> tobj::MTLLoadResult {
        let files = mtllib_files(dir, name);
        let mut stubs = Vec::new();
        let mut names = HashMap::new();
        for file in files {
            let parsed = parse_mtl(&file, &self.opts, self.cache);
            let (materials, environment) = match parsed {
                Ok(p) => p,
                Err(e) => {
                    self.error.get_or_insert(e);
                    return Err(tobj::LoadError::MaterialParseError);
                }
            };
            for m in materials {
                if names.contains_key(&m.name) {
                    log::warn!("{}: material `{}` is defined twice; the first is used", file.display(), m.name);
                }
                names.entry(m.name.clone()).or_insert(stubs.len());
                stubs.push(tobj::Material { name: m.name.clone(), ..Default::default() });
                self.lib.materials.push(m);
            }
            self.set_environment(environment);
        }
        Ok((stubs, names.into_iter().collect()))
    }

    /// The first cube environment wins: a scene has one.
    fn set_environment(&mut self, env: Option<Arc<Texture>>) {
        match (&self.lib.environment, env) {
            (None, env) => self.lib.environment = env,
            (Some(have), Some(new)) if !Arc::ptr_eq(have, &new) => {
                log::warn!("several `refl` cube maps; `{}` is used, `{}` ignored", have.name, new.name)
            }
            _ => {}
        }
    }
}

/// The file(s) of an `mtllib` statement: the whole text as one name (names may contain
/// spaces), or, if no such file exists, its words as several names (the OBJ specification
/// allows a list).
fn mtllib_files(dir: &Path, name: &Path) -> Vec<PathBuf> {
    let whole = dir.join(name);
    let text = name.to_string_lossy();
    if whole.exists() || !text.contains(char::is_whitespace) {
        return vec![whole];
    }
    let words: Vec<PathBuf> = text.split_whitespace().map(|w| dir.join(w)).collect();
    if words.iter().all(|p| p.exists()) { words } else { vec![whole] }
}

/// An error `FILE:LINE: message`.
fn at(path: &Path, line: usize, msg: impl std::fmt::Display) -> Error {
    Error::input(format!("{}:{line}", path.display()), msg.to_string())
}

/// Parses one MTL file into materials and the cube environment of its `refl` faces.
fn parse_mtl(
    path: &Path,
    opts: &ObjOptions,
    cache: &mut TextureCache,
) -> crate::Result<(Vec<Material>, Option<Arc<Texture>>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::input(path, format!("cannot open MTL file: {e}")))?;
    let text = String::from_utf8_lossy(&bytes);
    let mut p = MtlParser {
        path,
        dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
        opts,
        cache,
        current: None,
        done: Vec::new(),
        environment: None,
        warned: HashSet::new(),
    };
    for (i, line) in text.lines().enumerate() {
        p.statement(i + 1, line)?;
    }
    p.finish_current()?;
    Ok((p.done, p.environment))
}

/// The material being read, with what can only be resolved at its end (`illum` may come
/// before or after the factors it changes).
struct Pending {
    line: usize,
    m: Material,
    illum: Option<u32>,
    has: HashSet<String>,
    refl: [Option<PathBuf>; 6],
    refl_line: usize,
    bump_from_disp: bool,
}

struct MtlParser<'a> {
    path: &'a Path,
    dir: PathBuf,
    opts: &'a ObjOptions,
    cache: &'a mut TextureCache,
    current: Option<Pending>,
    done: Vec<Material>,
    environment: Option<Arc<Texture>>,
    warned: HashSet<String>,
}

/// Whitespace-separated words with their byte offsets, so a file name can be taken as the
/// rest of the line, spaces included.
fn words(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices().chain(std::iter::once((line.len(), ' '))) {
        match (c.is_whitespace(), start) {
            (true, Some(s)) => {
                out.push((s, &line[s..i]));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    out
}

/// Numbers of a statement, up to a `#` comment.
fn numbers(args: &[(usize, &str)]) -> Result<Vec<f32>, String> {
    args.iter()
        .take_while(|(_, w)| !w.starts_with('#'))
        .map(|(_, w)| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("`{w}` is not a finite number")),
        })
        .collect()
}

/// Exactly one number.
fn one(args: &[(usize, &str)]) -> Result<f32, String> {
    match numbers(args)?[..] {
        [x] => Ok(x),
        ref v => Err(format!("expected 1 number, found {}", v.len())),
    }
}

/// A colour: `r g b`, or one value meaning grey (MTL: "g and b default to r").
fn color(args: &[(usize, &str)]) -> Result<Vec3, String> {
    let c = match numbers(args)?[..] {
        [r] => Vec3::splat(r),
        [r, g, b] => Vec3::new(r, g, b),
        ref v => return Err(format!("expected 1 or 3 numbers (r g b), found {}", v.len())),
    };
    if c.min_element() < 0.0 {
        return Err(format!("colour {c} has a negative component"));
    }
    Ok(c)
}

/// One number, at least 0.
fn non_negative(args: &[(usize, &str)], what: &str) -> Result<f32, String> {
    let x = one(args)?;
    if x < 0.0 { Err(format!("{what} {x} is negative")) } else { Ok(x) }
}

/// A number in [0, 1].
fn unit(args: &[(usize, &str)]) -> Result<f32, String> {
    let x = one(args)?;
    if (0.0..=1.0).contains(&x) { Ok(x) } else { Err(format!("{x} is outside [0, 1]")) }
}

/// `refl -type` names in cube-layer order (+X, −X, +Y, −Y, +Z, −Z): right, left, top,
/// bottom, front, back, the common skybox naming.
const CUBE_TYPES: [&str; 6] = ["cube_right", "cube_left", "cube_top", "cube_bottom", "cube_front", "cube_back"];

/// A map statement's file and options.
struct MapSpec {
    file: String,
    scale: Vec2,
    offset: Vec2,
    clamp: bool,
    bump_multiplier: Option<f32>,
    kind: Option<String>,
}

/// Parses `[options] file name`: `-s`, `-o`, `-clamp`, `-bm`, `-type` are used, the rest of
/// the known options skipped with their arguments, an unknown option is an error.
fn map_spec(line: &str, args: &[(usize, &str)]) -> Result<MapSpec, String> {
    let mut spec = MapSpec {
        file: String::new(),
        scale: Vec2::ONE,
        offset: Vec2::ZERO,
        clamp: false,
        bump_multiplier: None,
        kind: None,
    };
    let mut i = 0;
    // At least one word stays for the file name; numbers are taken up to `max`.
    let nums = |i: usize, min: usize, max: usize, opt: &str| -> Result<Vec<f32>, String> {
        let avail = args.len().saturating_sub(i + 1);
        let found: Vec<f32> = args[i..].iter().take(max.min(avail)).map_while(|(_, w)| w.parse::<f32>().ok()).collect();
        if found.len() < min || found.iter().any(|x| !x.is_finite()) {
            return Err(format!("option `{opt}` needs {min} to {max} finite numbers"));
        }
        Ok(found)
    };
    let word = |i: usize, opt: &str, allowed: &[&str]| -> Result<String, String> {
        match args.get(i) {
            Some((_, w)) if i + 1 < args.len() && (allowed.is_empty() || allowed.contains(w)) => Ok(w.to_string()),
            _ if allowed.is_empty() => Err(format!("option `{opt}` needs a value and a file name after it")),
            _ => Err(format!("option `{opt}` needs one of {} before the file name", allowed.join("|"))),
        }
    };
    while i < args.len() && args[i].1.starts_with('-') && i + 1 < args.len() {
        let opt = args[i].1;
        i += 1;
        match opt {
            "-s" | "-o" | "-t" => {
                let v = nums(i, 1, 3, opt)?;
                i += v.len();
                let uv = Vec2::new(v[0], v.get(1).copied().unwrap_or(if opt == "-s" { 1.0 } else { 0.0 }));
                match opt {
                    "-s" => spec.scale = uv,
                    "-o" => spec.offset = uv,
                    _ => {}
                }
            }
            "-clamp" | "-blendu" | "-blendv" | "-cc" => {
                let on = word(i, opt, &["on", "off"])? == "on";
                i += 1;
                if opt == "-clamp" {
                    spec.clamp = on;
                }
            }
            "-bm" | "-boost" => {
                let v = nums(i, 1, 1, opt)?;
                i += 1;
                if opt == "-bm" {
                    spec.bump_multiplier = Some(v[0]);
                }
            }
            "-mm" => i += nums(i, 1, 2, opt)?.len(),
            "-texres" | "-imfchan" => {
                word(i, opt, &[])?;
                i += 1;
            }
            "-type" => {
                spec.kind = Some(word(i, opt, &[])?);
                i += 1;
            }
            _ => return Err(format!("unknown map option `{opt}`")),
        }
    }
    let Some(&(start, _)) = args.get(i) else {
        return Err("no texture file name".into());
    };
    spec.file = line[start..].trim_end().to_string();
    Ok(spec)
}

impl MtlParser<'_> {
    /// Handles one line.
    fn statement(&mut self, line_no: usize, line: &str) -> crate::Result<()> {
        let w = words(line);
        let Some(&(_, keyword)) = w.first() else { return Ok(()) };
        if keyword.starts_with('#') {
            return Ok(());
        }
        let key = keyword.to_ascii_lowercase();
        let args = &w[1..];
        if key == "newmtl" {
            self.finish_current()?;
            let name = args.first().map(|&(s, _)| line[s..].trim()).unwrap_or("");
            if name.is_empty() {
                return Err(at(self.path, line_no, "`newmtl` without a name"));
            }
            let pending = Pending {
                line: line_no,
                m: Material { specular_model: SpecularModel::BlinnPhong, ..Material::named(name) },
                illum: None,
                has: HashSet::new(),
                refl: Default::default(),
                refl_line: 0,
                bump_from_disp: false,
            };
            self.current = Some(pending);
            return Ok(());
        }
        let known = matches!(
            key.as_str(),
            "kd" | "ka"
                | "ks"
                | "ke"
                | "ns"
                | "d"
                | "tr"
                | "ni"
                | "illum"
                | "map_kd"
                | "map_ka"
                | "map_ks"
                | "map_ns"
                | "map_ke"
                | "map_d"
                | "map_bump"
                | "bump"
                | "norm"
                | "disp"
                | "refl"
        );
        if !known {
            if self.warned.insert(key.clone()) {
                log::warn!("{}:{line_no}: ignoring unsupported MTL statement `{keyword}`", self.path.display());
            }
            return Ok(());
        }
        if self.current.is_none() {
            return Err(at(self.path, line_no, format!("`{keyword}` before any `newmtl`")));
        }
        self.known(line_no, line, keyword, &key, args).map_err(|e| match e {
            Parse::Msg(m) => at(self.path, line_no, format!("`{keyword}`: {m}")),
            Parse::Err(e) => e,
        })
    }

    /// A known statement inside a material.
    fn known(
        &mut self,
        line_no: usize,
        line: &str,
        keyword: &str,
        key: &str,
        args: &[(usize, &str)],
    ) -> Result<(), Parse> {
        match key {
            "refl" => return self.refl(line_no, line, args),
            "kd" | "ka" | "ks" | "ke" | "ns" | "d" | "tr" | "ni" | "illum" => {}
            _ => return self.map(line_no, line, keyword, key, args),
        }
        if matches!(args.first(), Some((_, "spectral" | "xyz"))) {
            log::warn!(
                "{}:{line_no}: `{keyword} {}` colours are not supported; ignored",
                self.path.display(),
                args[0].1
            );
            return Ok(());
        }
        let Some(cur) = self.current.as_mut() else { return Ok(()) };
        match key {
            "kd" => cur.m.diffuse_color = color(args)?,
            "ka" => cur.m.ambient_color = color(args)?,
            "ks" => cur.m.specular_color = color(args)?,
            "ke" => cur.m.emission_color = color(args)?,
            "ns" => cur.m.shininess = non_negative(args, "shininess")?.max(1.0),
            "d" => {
                let halo = matches!(args.first(), Some((_, "-halo")));
                cur.m.opacity = unit(if halo { &args[1..] } else { args })?;
            }
            "tr" => cur.m.opacity = 1.0 - unit(args)?,
            "ni" => cur.m.ior = non_negative(args, "index of refraction")?.max(1.0),
            _ => {
                let x = one(args)?;
                if x.fract() != 0.0 || !(0.0..=10.0).contains(&x) {
                    return Err(Parse::Msg(format!("{x} is not an illumination model 0..10")));
                }
                cur.illum = Some(x as u32);
            }
        }
        cur.has.insert(key.to_string());
        Ok(())
    }

    /// `refl -type cube_… file`: one face of the material's cube environment.
    fn refl(&mut self, line_no: usize, line: &str, args: &[(usize, &str)]) -> Result<(), Parse> {
        let spec = map_spec(line, args)?;
        let face = match spec.kind.as_deref() {
            Some(t) if CUBE_TYPES.contains(&t) => CUBE_TYPES.iter().position(|c| *c == t).unwrap_or(0),
            Some("sphere") | None => {
                return Err(Parse::Msg(
                    "sphere environment maps are not supported (without `-type`, `refl` is a sphere map); \
                     give six `refl -type cube_right|cube_left|cube_top|cube_bottom|cube_front|cube_back` faces"
                        .into(),
                ));
            }
            Some(t) => return Err(Parse::Msg(format!("unknown `-type {t}`; expected sphere or cube_…"))),
        };
        let path = self.texture_path(&spec.file);
        if let Some(cur) = self.current.as_mut() {
            cur.refl[face] = Some(path);
            if cur.refl_line == 0 {
                cur.refl_line = line_no;
            }
        }
        Ok(())
    }

    /// A 2D map statement.
    fn map(
        &mut self,
        line_no: usize,
        line: &str,
        keyword: &str,
        key: &str,
        args: &[(usize, &str)],
    ) -> Result<(), Parse> {
        let spec = map_spec(line, args)?;
        let (kind, cs) = match key {
            "map_kd" => (MapKind::Diffuse, ColorSpace::Srgb),
            "map_ka" => (MapKind::Ambient, ColorSpace::Srgb),
            "map_ks" => (MapKind::Specular, ColorSpace::Srgb),
            "map_ke" => (MapKind::Emission, ColorSpace::Srgb),
            "map_ns" => (MapKind::Gloss, ColorSpace::Linear),
            "map_d" => (MapKind::Alpha, ColorSpace::Linear),
            "norm" => (MapKind::Normal, ColorSpace::Linear),
            _ => (MapKind::Bump, ColorSpace::Linear), // map_bump, bump, disp
        };
        if spec.kind.is_some() {
            log::warn!("{}:{line_no}: `-type` only applies to `refl`; ignored", self.path.display());
        }
        let texture = self.texture(line_no, keyword, &spec.file, cs)?;
        if !kind.accepts(texture.color_space) {
            return Err(Parse::Msg(format!(
                "`{}` is a float (EXR) image; a {} map must be PNG or JPEG",
                spec.file,
                kind.name()
            )));
        }
        // MTL offsets act in v-up space; see the module docs for the conversion.
        let transform = UvTransform {
            scale: spec.scale,
            offset: Vec2::new(spec.offset.x, 1.0 - spec.scale.y - spec.offset.y),
            rotation: 0.0,
        };
        let map = TextureMap::new(texture)
            .wrap(if spec.clamp { Wrap::ClampToEdge } else { Wrap::Repeat })
            .transform(transform);
        let Some(cur) = self.current.as_mut() else { return Ok(()) };
        if kind == MapKind::Bump {
            let from_disp = key == "disp";
            if cur.m.map(MapKind::Bump).is_some() && from_disp && !cur.bump_from_disp {
                log::warn!("{}:{line_no}: `disp` after a bump map is ignored", self.path.display());
                return Ok(());
            }
            cur.bump_from_disp = from_disp;
            cur.m.bump_scale = spec.bump_multiplier.unwrap_or(1.0);
        }
        cur.m.set_map(kind, Some(map));
        Ok(())
    }

    /// A texture path relative to the MTL file; Windows separators are accepted when the
    /// name as written does not exist.
    fn texture_path(&self, file: &str) -> PathBuf {
        let direct = self.dir.join(file);
        if direct.exists() || !file.contains('\\') { direct } else { self.dir.join(file.replace('\\', "/")) }
    }

    /// Loads a map's texture, or substitutes a checker when allowed.
    fn texture(&mut self, line_no: usize, keyword: &str, file: &str, cs: ColorSpace) -> Result<Arc<Texture>, Parse> {
        let path = self.texture_path(file);
        match self.cache.texture(&path, cs) {
            Ok(t) => Ok(t),
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                log::warn!("{}:{line_no}: `{keyword}` `{file}`: {e}; using a checker", self.path.display());
                Ok(Arc::new(image_io::checker(file, cs)))
            }
            Err(e) => Err(Parse::Msg(format!("texture `{file}`: {e}"))),
        }
    }

    /// Resolves the material being read: illum, defaults of maps without factors, alpha
    /// mode, cube environment; then validates it.
    fn finish_current(&mut self) -> crate::Result<()> {
        let Some(mut p) = self.current.take() else { return Ok(()) };
        for (kind, factor) in [("kd", MapKind::Diffuse), ("ks", MapKind::Specular), ("ke", MapKind::Emission)] {
            if p.m.map(factor).is_some() && !p.has.contains(kind) {
                let c = Vec3::ONE;
                match factor {
                    MapKind::Diffuse => p.m.diffuse_color = c,
                    MapKind::Specular => p.m.specular_color = c,
                    _ => p.m.emission_color = c,
                }
            }
        }
        let cube = self.cube(&p)?;
        let illum = p.illum.unwrap_or(2);
        let blend = p.m.map(MapKind::Alpha).is_some() || p.m.opacity < 1.0;
        p.m.alpha_mode = if blend { AlphaMode::Blend } else { AlphaMode::Opaque };
        match illum {
            0 => {
                p.m.emission_color = p.m.diffuse_color;
                let diffuse = p.m.map(MapKind::Diffuse).cloned();
                p.m.set_map(MapKind::Emission, diffuse);
                p.m.diffuse_color = Vec3::ZERO;
                p.m.ambient_color = Vec3::ZERO;
                p.m.specular_color = Vec3::ZERO;
            }
            1 => p.m.specular_color = Vec3::ZERO,
            3 | 5 | 8 if cube.is_some() => {
                let strength = if p.has.contains("ks") { p.m.specular_color.max_element().min(1.0) } else { 1.0 };
                p.m.environment = Some(EnvironmentMode::Reflect { strength });
            }
            4 | 6 | 7 | 9 if cube.is_some() => {
                let strength = if p.m.opacity < 1.0 { 1.0 - p.m.opacity } else { 1.0 };
                p.m.environment = Some(EnvironmentMode::Refract { strength });
                p.m.opacity = 1.0;
                if p.m.map(MapKind::Alpha).is_none() {
                    p.m.alpha_mode = AlphaMode::Opaque;
                }
            }
            _ => {}
        }
        p.m.validate().map_err(|e| at(self.path, p.line, e))?;
        if let Some(cube) = cube {
            match &self.environment {
                None => self.environment = Some(cube),
                Some(have) if !Arc::ptr_eq(have, &cube) => {
                    log::warn!("{}: material `{}`: a second `refl` cube map is ignored", self.path.display(), p.m.name)
                }
                _ => {}
            }
        }
        self.done.push(p.m);
        Ok(())
    }

    /// The material's cube environment, if it has `refl` faces (all six are needed).
    fn cube(&mut self, p: &Pending) -> crate::Result<Option<Arc<Texture>>> {
        if p.refl.iter().all(Option::is_none) {
            return Ok(None);
        }
        let missing: Vec<&str> = CUBE_TYPES.iter().zip(&p.refl).filter(|(_, f)| f.is_none()).map(|(t, _)| *t).collect();
        if !missing.is_empty() {
            let msg = format!("`refl`: material `{}` has cube faces but lacks {}", p.m.name, missing.join(", "));
            return Err(at(self.path, p.refl_line, msg));
        }
        let paths: Vec<PathBuf> = p.refl.iter().flatten().cloned().collect();
        match self.cache.cube(&paths, ColorSpace::Srgb) {
            Ok(c) => Ok(Some(c)),
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                log::warn!("{}:{}: `refl`: {e}; using a checker cube", self.path.display(), p.refl_line);
                Ok(Some(Arc::new(image_io::checker_cube(&p.m.name, ColorSpace::Srgb)?)))
            }
            Err(e) => Err(at(self.path, p.refl_line, format!("`refl` cube map: {e}"))),
        }
    }
}

/// A statement's failure: a message still to be placed at `FILE:LINE`, or a finished error.
enum Parse {
    Msg(String),
    Err(Error),
}

impl From<String> for Parse {
    fn from(m: String) -> Self {
        Parse::Msg(m)
    }
}

impl From<Error> for Parse {
    fn from(e: Error) -> Self {
        Parse::Err(e)
    }
}
