//! The MTL parser: statements matched ignoring case, map options, `illum` and the factor
//! defaults resolved at the end of each material, `refl` cube faces gathered into one
//! environment, and every error placed at `FILE:LINE` (the module docs of [`super`] list
//! what each statement becomes). tobj calls [`MtlState::load`] for each `mtllib`.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::text::{UNNAMED_MATERIAL, decode};
use super::{MissingTextures, ObjOptions, at};
use crate::Error;
use crate::scene::image_io::{self, TextureCache};
use crate::scene::warnings::Warnings;
use crate::scene::{
    AlphaMode, ColorSpace, EnvironmentMode, MapKind, Material, SpecularModel, Texture, TextureMap, UvTransform, Wrap,
};

/// The materials of every MTL file an OBJ names, in the order tobj indexes them.
#[derive(Default)]
pub(super) struct MtlLib {
    pub(super) materials: Vec<Material>,
    pub(super) environment: Option<Arc<Texture>>,
}

/// What the tobj material callback needs: it cannot return our errors, so it parks the
/// first one here.
pub(super) struct MtlState<'a> {
    /// The OBJ file whose `mtllib` statements are being read.
    pub(super) obj: &'a Path,
    pub(super) opts: ObjOptions,
    pub(super) cache: &'a mut TextureCache,
    pub(super) lib: MtlLib,
    pub(super) error: Option<Error>,
    pub(super) warnings: Warnings,
}

impl MtlState<'_> {
    /// Parses the MTL file(s) of one `mtllib` statement, appending to the library, and tells
    /// tobj the names → indices (local to this file, as tobj expects).
    pub(super) fn load(&mut self, dir: &Path, name: &Path) -> tobj::MTLLoadResult {
        match self.load_files(dir, name) {
            Ok((stubs, names)) => Ok((stubs, names.into_iter().collect())),
            Err(e) => {
                self.error.get_or_insert(e);
                Err(tobj::LoadError::MaterialParseError)
            }
        }
    }

    fn load_files(&mut self, dir: &Path, name: &Path) -> crate::Result<(Vec<tobj::Material>, HashMap<String, usize>)> {
        let mut stubs = Vec::new();
        let mut names = HashMap::new();
        for file in mtllib_files(dir, name) {
            if !file.exists() {
                // Other loaders render such a model with default materials; so does lamina.
                let msg = format!(
                    "`mtllib` names {}, which does not exist; its materials render as the default",
                    file.display()
                );
                self.warnings.warn(self.obj.display(), msg)?;
                continue;
            }
            let (materials, environment) = parse_mtl(&file, &self.opts, self.cache, &mut self.warnings)?;
            for m in materials {
                if names.contains_key(&m.name) {
                    self.warnings
                        .warn(file.display(), format!("material `{}` is defined twice; the first is used", m.name))?;
                }
                names.entry(m.name.clone()).or_insert(stubs.len());
                stubs.push(tobj::Material { name: m.name.clone(), ..Default::default() });
                self.lib.materials.push(m);
            }
            self.set_environment(environment)?;
        }
        Ok((stubs, names))
    }

    /// The first cube environment wins: a scene has one.
    fn set_environment(&mut self, env: Option<Arc<Texture>>) -> crate::Result<()> {
        match (&self.lib.environment, env) {
            (None, env) => self.lib.environment = env,
            (Some(have), Some(new)) if !Arc::ptr_eq(have, &new) => {
                let msg = format!("several `refl` cube maps; `{}` is used, `{}` ignored", have.name, new.name);
                self.warnings.warn(&new.name, msg)?;
            }
            _ => {}
        }
        Ok(())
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

/// Parses one MTL file into materials and the cube environment of its `refl` faces.
fn parse_mtl(
    path: &Path,
    opts: &ObjOptions,
    cache: &mut TextureCache,
    warnings: &mut Warnings,
) -> crate::Result<(Vec<Material>, Option<Arc<Texture>>)> {
    let bytes = crate::scene::read_input(path).map_err(|e| Error::input(path, format!("cannot open MTL file: {e}")))?;
    let text = decode(path, bytes, warnings)?;
    let mut p = MtlParser {
        path,
        dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
        opts,
        cache,
        current: None,
        done: Vec::new(),
        environment: None,
        warned: HashSet::new(),
        unnamed: 0,
        warnings,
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
    /// Materials written without a name so far (`newmtl` alone).
    unnamed: usize,
    warnings: &'a mut Warnings,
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
    /// `-depth on` (a lamina extension): the height map holds depths (bright = deep).
    depth: bool,
}

/// Parses `[options] file name`: `-s`, `-o`, `-clamp`, `-bm`, `-type` and lamina's `-depth
/// on|off` (a height map of depths, bright = deep, for `bump` and `disp`) are used, the rest of
/// the known options skipped with their arguments, an unknown option is an error.
fn map_spec(line: &str, args: &[(usize, &str)]) -> Result<MapSpec, String> {
    let mut spec = MapSpec {
        file: String::new(),
        scale: Vec2::ONE,
        offset: Vec2::ZERO,
        clamp: false,
        bump_multiplier: None,
        kind: None,
        depth: false,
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
            "-clamp" | "-blendu" | "-blendv" | "-cc" | "-depth" => {
                let on = word(i, opt, &["on", "off"])? == "on";
                i += 1;
                match opt {
                    "-clamp" => spec.clamp = on,
                    "-depth" => spec.depth = on,
                    _ => {}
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
    /// A warning at `FILE:LINE` of this MTL file.
    fn warn(&mut self, line_no: usize, message: impl std::fmt::Display) -> crate::Result<()> {
        self.warnings.warn(format!("{}:{line_no}", self.path.display()), message)
    }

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
            let mut name = args.first().map(|&(s, _)| line[s..].trim().to_string()).unwrap_or_default();
            if name.is_empty() {
                // Blender writes these; a bare `usemtl` in the OBJ refers to the first one.
                self.unnamed += 1;
                name = match self.unnamed {
                    1 => UNNAMED_MATERIAL.to_string(),
                    k => format!("{UNNAMED_MATERIAL} {k}"),
                };
                self.warn(line_no, format!("`newmtl` without a name; called `{name}`"))?;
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
                self.warn(line_no, format!("ignoring unsupported MTL statement `{keyword}`"))?;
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
            self.warn(line_no, format!("`{keyword} {}` colours are not supported; ignored", args[0].1))?;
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
            self.warn(line_no, "`-type` only applies to `refl`; ignored")?;
        }
        let texture = self.texture(line_no, keyword, &spec.file, cs, kind == MapKind::Normal)?;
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
        if spec.depth && kind != MapKind::Bump {
            return Err(Parse::Msg(format!("`-depth` applies to `bump` and `disp`, not `{key}`")));
        }
        let mut map = TextureMap::new(texture)
            .wrap(if spec.clamp { Wrap::ClampToEdge } else { Wrap::Repeat })
            .transform(transform);
        map.depth = spec.depth;
        let Some(cur) = self.current.as_mut() else { return Ok(()) };
        if kind == MapKind::Bump {
            let from_disp = key == "disp";
            if cur.m.map(MapKind::Bump).is_some() && from_disp && !cur.bump_from_disp {
                self.warn(line_no, "`disp` after a bump map is ignored")?;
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

    /// Loads a map's texture (a `normal` one prepared for specular anti-aliasing), or
    /// substitutes a checker when allowed.
    fn texture(
        &mut self,
        line_no: usize,
        keyword: &str,
        file: &str,
        cs: ColorSpace,
        normal: bool,
    ) -> Result<Arc<Texture>, Parse> {
        let path = self.texture_path(file);
        let loaded = if normal { self.cache.normal_map(&path) } else { self.cache.texture(&path, cs) };
        match loaded {
            Ok(t) => Ok(t),
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                self.warn(line_no, format!("`{keyword}` `{file}`: {e}; using a checker"))?;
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
                    let msg = format!("material `{}`: a second `refl` cube map is ignored", p.m.name);
                    self.warn(p.line, msg)?;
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
                self.warn(p.refl_line, format!("`refl`: {e}; using a checker cube"))?;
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
