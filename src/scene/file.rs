//! Scene files (TOML) and bare OBJ files as [`Scene`]s.
//!
//! # Why TOML, and why strict
//!
//! A scene file is written by hand and read by tests, so it must be easy to type and must
//! never be misread: every table rejects unknown keys (`colr = …` is an error naming the key
//! and its line, not a silently white light), and every error — a bad value type, a missing
//! mesh, an unknown material — is reported as `FILE:LINE: …`. Paths are relative to the scene
//! file.
//!
//! # Schema
//!
//! ```toml
//! name = "demo"                      # default: the file name
//! ambient = [0.1, 0.1, 0.1]          # L_a, linear RGB (default 0: only what you ask for)
//! background = [0.02, 0.02, 0.03]    # clear colour, linear RGB (default black)
//!
//! [camera]                           # optional: without it the camera frames all objects
//! eye = [0, 1, 5]
//! target = [0, 0, 0]
//! up = [0, 1, 0]                     # default +Y
//! fov_deg = 45                       # vertical, default 45
//! near = 0.1                         # default 0.1 (reversed-Z, infinite far plane)
//!
//! [[lights]]                         # at most MAX_LIGHTS
//! type = "directional"               # or "point", "spot"
//! direction = [0.4, -0.5, -0.75]     # directional and spot: where the light travels
//! position = [0, 3, 2]               # point and spot
//! color = [1, 0.95, 0.9]             # default white
//! intensity = 1.0                    # default 1: L_d = L_s = color · intensity ...
//! diffuse = [1, 1, 1]                # ... unless given here (used as they are)
//! specular = [1, 1, 1]
//! attenuation = [1, 0, 0.05]         # point and spot: k_c, k_l, k_q (this default)
//! inner_deg = 20                     # spot: full-intensity half-angle (required)
//! outer_deg = 30                     # spot: cut-off half-angle (required)
//!
//! [environment]                      # a cube map: reflected, refracted, and the sky
//! faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"]  # +X −X +Y −Y +Z −Z
//! # cross = "cross.png"              # or one horizontal (4:3) / vertical (3:4) cross
//! sky = true                         # draw it as the background (default false)
//!
//! [quality]
//! anisotropy = 16                    # 1..16, for maps with filter = "anisotropic" (default 16)
//!
//! [[objects]]
//! mesh = "model.obj"                 # an OBJ file, or:
//! # shape = "quad"                   # "quad" (size = [w, h] or s, default 2), "sphere"
//! #                                  # (radius, default 1; segments 64, rings 32),
//! #                                  # "cube" (size, default 2)
//! uv_repeat = [3, 2]                 # multiplies the uvs (any object)
//! translate = [0, 0, 0]
//! rotate_deg = [0, 90, 0]            # Euler angles: about X first, then Y, then Z
//! scale = 1.0                        # or [x, y, z]; world = T · R · S · object
//! uv_projector = { type = "planar", origin = [-1, 1, 0], u_axis = [2, 0, 0], v_axis = [0, -2, 0] }
//! #   spherical: center (default 0), axis (default +Y); cylindrical: a_b, a_t (axis bottom,
//! #   top); box: center (default 0), size
//! material = "brick"                 # [materials.NAME], or for a mesh one of its MTL's;
//!                                    # default: the OBJ's own materials / a default one
//!
//! [materials.brick]
//! diffuse = [1, 1, 1]                # k_d, k_a, k_s, k_e factors (linear RGB)
//! ambient = [1, 1, 1]
//! specular = [0.1, 0.1, 0.1]
//! emission = [0, 0, 0]
//! shininess = 32
//! opacity = 1.0
//! ior = 1.5
//! specular_model = "phong"           # or "blinn-phong"
//! alpha = "opaque"                   # or "blend", or { mask = 0.5 }
//! normal_green_down = false
//! normal_two_channel = false
//! bump_mode = "texel"                # or "surface-gradient"
//! bump_scale = 1.0
//! environment = { reflect = 0.5 }    # or { refract = 0.8 }
//! double_sided = false
//!
//! [materials.brick.maps.diffuse]     # diffuse ambient specular gloss emission normal
//! file = "brick.png"                 #   object_normal bump alpha light
//! wrap = "repeat"                    # mirrored-repeat, clamp-to-edge, clamp-to-border
//! filter = "mipmapped"               # nearest, linear, anisotropic
//! scale = [1, 1]                     # uv' = R(rotate) · (uv · scale) + offset, in lamina's
//! offset = [0, 0]                    #   uv space (v = 0 at the image top)
//! rotate_deg = 0
//! uv_set = 0                         # light maps default to 1
//! ```
//!
//! Colour maps (diffuse, ambient, specular, emission) are read as sRGB, data maps as linear,
//! light maps as sRGB or, from EXR, float. As in MTL files, a diffuse, specular or emission
//! map without its colour factor gets factor 1, so the image shows as painted.
//!
//! [`ObjOptions::missing_textures`] applies to every texture a scene names: OBJ maps, scene
//! maps and the environment.
//!
//! Meshes whose material needs tangents get MikkTSpace tangents here, after any uv change;
//! a mesh whose material reads uv set 1 (a light map) but that has only one set gets a copy
//! of set 0 as set 1 (built-in shapes and OBJ files have one set).

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use super::image_io::{self, TextureCache};
use super::obj::{self, MissingTextures, ObjOptions, ObjScene};
use super::projector::Projector;
use super::{
    AlphaMode, BumpMode, Camera, ColorSpace, EnvironmentMode, Filter, Light, MAX_LIGHTS, MapKind, Material, Mesh,
    Object, Scene, SpecularModel, Texture, TextureMap, UvTransform, Wrap, shapes,
};
use crate::Error;

/// Loads `FILE.obj` with [`scene_from_obj`] and anything else with [`load_scene`]: what the
/// CLI's `--scene` accepts.
pub fn load(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let is_obj = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if is_obj { scene_from_obj(path, opts) } else { load_scene(path, opts) }
}

/// Loads a TOML scene file (see the module docs for the schema) and validates the scene.
pub fn load_scene(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::input(path, format!("cannot open scene file: {e}")))?;
    let def: SceneDef = toml::from_str(&text).map_err(|e| {
        let place = e.span().map(|s| line_col(&text, s.start)).map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default();
        Error::input(format!("{}{place}", path.display()), e.message().trim_end())
    })?;
    let mut b = Builder {
        file: path,
        dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
        text: &text,
        opts: *opts,
        cache: TextureCache::default(),
        objs: HashMap::new(),
        derived_meshes: HashMap::new(),
    };
    b.scene(def)
}

/// A scene showing one OBJ file: its MTL materials (and `refl` environment), a camera that
/// frames its bounds ([`framing_camera`]), one white directional light from the upper left
/// front and ambient light 0.1.
pub fn scene_from_obj(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let ObjScene { meshes, materials, environment } = obj::load_obj(path, opts)?;
    let (lo, hi) = meshes.iter().map(|(m, _)| m.bounds()).fold(EMPTY_BOUNDS, union);
    let objects = meshes
        .into_iter()
        .map(|(mesh, material)| Object { mesh: Arc::new(mesh), material, transform: Mat4::IDENTITY })
        .collect();
    let scene = Scene {
        name: file_name(path),
        camera: framing_camera(lo, hi),
        lights: vec![Light::Directional {
            direction: Vec3::new(1.0, -1.0, -1.0).normalize(),
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
        }],
        ambient_light: Vec3::splat(0.1),
        background: Vec3::new(0.02, 0.025, 0.035),
        materials,
        objects,
        environment,
        sky: false,
        anisotropy: DEFAULT_ANISOTROPY,
    };
    scene.validate().map_err(|e| Error::input(path, e.to_string()))?;
    Ok(scene)
}

/// A camera (45° vertical field of view) looking at the centre of the box `lo..hi` from the
/// front (+Z) and a little above (+Y), at the distance where the box's bounding sphere just
/// fits the vertical field of view (and so the horizontal one of any image at least as wide
/// as it is tall).
pub fn framing_camera(lo: Vec3, hi: Vec3) -> Camera {
    let fov_y = 45f32.to_radians();
    let (center, mut radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
    let center = if center.is_finite() { center } else { Vec3::ZERO };
    if !(radius.is_finite() && radius > 0.0) {
        radius = 1.0;
    }
    let distance = radius / (fov_y * 0.5).sin();
    let eye = center + Vec3::new(0.0, 0.4, 1.0).normalize() * distance;
    Camera { eye, target: center, up: Vec3::Y, fov_y, near: (distance - radius) * 0.1 }
}

const DEFAULT_ANISOTROPY: u32 = 16;
const EMPTY_BOUNDS: (Vec3, Vec3) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));

fn union(a: (Vec3, Vec3), b: (Vec3, Vec3)) -> (Vec3, Vec3) {
    (a.0.min(b.0), a.1.max(b.1))
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string())
}

/// 1-based line and column of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (before.matches('\n').count() + 1, before[line_start..].chars().count() + 1)
}

// ---------------------------------------------------------------------------------------
// The file's shape (serde)
// ---------------------------------------------------------------------------------------

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneDef {
    name: Option<String>,
    camera: Option<Spanned<CameraDef>>,
    ambient: Option<[f32; 3]>,
    background: Option<[f32; 3]>,
    #[serde(default)]
    lights: Vec<Spanned<LightDef>>,
    environment: Option<Spanned<EnvironmentDef>>,
    quality: Option<QualityDef>,
    #[serde(default)]
    objects: Vec<Spanned<ObjectDef>>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<MaterialDef>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDef {
    eye: [f32; 3],
    target: [f32; 3],
    up: Option<[f32; 3]>,
    fov_deg: Option<f32>,
    near: Option<f32>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum LightKind {
    Directional,
    Point,
    Spot,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightDef {
    #[serde(rename = "type")]
    kind: LightKind,
    direction: Option<[f32; 3]>,
    position: Option<[f32; 3]>,
    color: Option<[f32; 3]>,
    intensity: Option<f32>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    attenuation: Option<[f32; 3]>,
    inner_deg: Option<f32>,
    outer_deg: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentDef {
    faces: Option<Vec<String>>,
    cross: Option<String>,
    sky: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct QualityDef {
    anisotropy: Option<Spanned<u32>>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum ShapeKind {
    Quad,
    Sphere,
    Cube,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDef {
    name: Option<String>,
    mesh: Option<String>,
    shape: Option<ShapeKind>,
    size: Option<Splat<2>>,
    radius: Option<f32>,
    segments: Option<u32>,
    rings: Option<u32>,
    uv_repeat: Option<[f32; 2]>,
    translate: Option<[f32; 3]>,
    rotate_deg: Option<[f32; 3]>,
    scale: Option<Splat<3>>,
    uv_projector: Option<ProjectorDef>,
    material: Option<String>,
}

fn zero3() -> [f32; 3] {
    [0.0; 3]
}

fn up3() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum ProjectorDef {
    Planar {
        origin: [f32; 3],
        u_axis: [f32; 3],
        v_axis: [f32; 3],
    },
    Spherical {
        #[serde(default = "zero3")]
        center: [f32; 3],
        #[serde(default = "up3")]
        axis: [f32; 3],
    },
    Cylindrical {
        a_b: [f32; 3],
        a_t: [f32; 3],
    },
    Box {
        #[serde(default = "zero3")]
        center: [f32; 3],
        size: f32,
    },
}

impl ProjectorDef {
    fn projector(&self) -> Projector {
        let v = Vec3::from_array;
        match *self {
            ProjectorDef::Planar { origin, u_axis, v_axis } => {
                Projector::Planar { origin: v(origin), u_axis: v(u_axis), v_axis: v(v_axis) }
            }
            ProjectorDef::Spherical { center, axis } => Projector::Spherical { center: v(center), axis: v(axis) },
            ProjectorDef::Cylindrical { a_b, a_t } => Projector::Cylindrical { a_b: v(a_b), a_t: v(a_t) },
            ProjectorDef::Box { center, size } => Projector::Box { center: v(center), size },
        }
    }
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum SpecularDef {
    Phong,
    BlinnPhong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum AlphaDef {
    Opaque,
    Blend,
    Mask(f32),
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum BumpDef {
    Texel,
    SurfaceGradient,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum EnvModeDef {
    Reflect(f32),
    Refract(f32),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialDef {
    diffuse: Option<[f32; 3]>,
    ambient: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    emission: Option<[f32; 3]>,
    shininess: Option<f32>,
    opacity: Option<f32>,
    ior: Option<f32>,
    specular_model: Option<SpecularDef>,
    alpha: Option<AlphaDef>,
    normal_green_down: Option<bool>,
    normal_two_channel: Option<bool>,
    bump_mode: Option<BumpDef>,
    bump_scale: Option<f32>,
    environment: Option<EnvModeDef>,
    double_sided: Option<bool>,
    #[serde(default)]
    maps: MapsDef,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct MapsDef {
    diffuse: Option<Spanned<MapDef>>,
    ambient: Option<Spanned<MapDef>>,
    specular: Option<Spanned<MapDef>>,
    gloss: Option<Spanned<MapDef>>,
    emission: Option<Spanned<MapDef>>,
    normal: Option<Spanned<MapDef>>,
    object_normal: Option<Spanned<MapDef>>,
    bump: Option<Spanned<MapDef>>,
    alpha: Option<Spanned<MapDef>>,
    light: Option<Spanned<MapDef>>,
}

impl MapsDef {
    /// The maps given, with their kinds.
    fn each(&self) -> impl Iterator<Item = (MapKind, &Spanned<MapDef>)> {
        let all = [
            (MapKind::Diffuse, &self.diffuse),
            (MapKind::Ambient, &self.ambient),
            (MapKind::Specular, &self.specular),
            (MapKind::Gloss, &self.gloss),
            (MapKind::Emission, &self.emission),
            (MapKind::Normal, &self.normal),
            (MapKind::ObjectNormal, &self.object_normal),
            (MapKind::Bump, &self.bump),
            (MapKind::Alpha, &self.alpha),
            (MapKind::LightMap, &self.light),
        ];
        all.into_iter().filter_map(|(k, m)| m.as_ref().map(|m| (k, m)))
    }
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum WrapDef {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
    ClampToBorder,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum FilterDef {
    Nearest,
    Linear,
    Mipmapped,
    Anisotropic,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapDef {
    file: String,
    wrap: Option<WrapDef>,
    filter: Option<FilterDef>,
    scale: Option<[f32; 2]>,
    offset: Option<[f32; 2]>,
    rotate_deg: Option<f32>,
    uv_set: Option<u8>,
}

/// A number (every component the same) or an array of `N` numbers.
#[derive(Clone, Copy)]
struct Splat<const N: usize>([f32; N]);

impl<'de, const N: usize> Deserialize<'de> for Splat<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Splat<N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a number or an array of {N} numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Splat<N>, E> {
                Ok(Splat([v as f32; N]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Splat<N>, E> {
                Ok(Splat([v as f32; N]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Splat<N>, E> {
                Ok(Splat([v as f32; N]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Splat<N>, A::Error> {
                let mut out = [0.0; N];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = seq.next_element::<f32>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(N + 1, &self));
                }
                Ok(Splat(out))
            }
        }
        d.deserialize_any(V::<N>)
    }
}

// ---------------------------------------------------------------------------------------
// From the file's shape to a Scene
// ---------------------------------------------------------------------------------------

/// An OBJ file loaded for the scene, and where its materials start in the scene's list.
struct LoadedObj {
    meshes: Vec<(Arc<Mesh>, usize)>,
    names: HashMap<String, usize>,
}

struct Builder<'a> {
    file: &'a Path,
    dir: PathBuf,
    text: &'a str,
    opts: ObjOptions,
    cache: TextureCache,
    objs: HashMap<PathBuf, Arc<LoadedObj>>,
    /// Meshes given tangents or a second uv set, by (source mesh, which was added).
    derived_meshes: HashMap<(usize, bool, bool), Arc<Mesh>>,
}

/// An error `FILE:LINE: message`, the line being that of byte `span.start` of `text`.
fn error_at(file: &Path, text: &str, span: std::ops::Range<usize>, msg: impl fmt::Display) -> Error {
    let (line, _) = line_col(text, span.start);
    Error::input(format!("{}:{line}", file.display()), msg.to_string())
}

impl Builder<'_> {
    /// An error `FILE:LINE: message` at the start of `span`.
    fn at(&self, span: std::ops::Range<usize>, msg: impl fmt::Display) -> Error {
        error_at(self.file, self.text, span, msg)
    }

    fn scene(&mut self, def: SceneDef) -> crate::Result<Scene> {
        let mut materials = Vec::new();
        let mut named = HashMap::new();
        for (name, m) in &def.materials {
            let material = self.material(name, m)?;
            named.insert(name.clone(), materials.len());
            materials.push(material);
        }
        let mut environment = match &def.environment {
            Some(env) => Some(self.environment(env)?),
            None => None,
        };
        let mut objects = Vec::new();
        for (i, o) in def.objects.iter().enumerate() {
            self.object(i, o, &named, &mut materials, &mut environment, &mut objects)?;
        }
        let lights = self.lights(&def.lights)?;
        let anisotropy = match def.quality.and_then(|q| q.anisotropy) {
            Some(a) if !(1..=16).contains(a.get_ref()) => {
                return Err(self.at(a.span(), format!("anisotropy {} must be in 1..16", a.get_ref())));
            }
            Some(a) => a.into_inner(),
            None => DEFAULT_ANISOTROPY,
        };
        let camera = match &def.camera {
            Some(c) => self.camera(c)?,
            None => framing_camera_for(&objects),
        };
        let scene = Scene {
            name: def.name.unwrap_or_else(|| file_name(self.file)),
            camera,
            lights,
            ambient_light: Vec3::from_array(def.ambient.unwrap_or([0.0; 3])),
            background: Vec3::from_array(def.background.unwrap_or([0.0; 3])),
            materials,
            objects,
            sky: def.environment.as_ref().and_then(|e| e.get_ref().sky).unwrap_or(false),
            environment,
            anisotropy,
        };
        scene.validate().map_err(|e| Error::input(self.file, e.to_string()))?;
        Ok(scene)
    }

    fn camera(&self, c: &Spanned<CameraDef>) -> crate::Result<Camera> {
        let d = c.get_ref();
        let cam = Camera {
            eye: Vec3::from_array(d.eye),
            target: Vec3::from_array(d.target),
            up: Vec3::from_array(d.up.unwrap_or([0.0, 1.0, 0.0])),
            fov_y: d.fov_deg.unwrap_or(45.0).to_radians(),
            near: d.near.unwrap_or(0.1),
        };
        let finite = cam.eye.is_finite() && cam.target.is_finite() && cam.up.is_finite();
        let view = cam.target - cam.eye;
        if !finite || view.length_squared() == 0.0 || view.cross(cam.up).length_squared() == 0.0 {
            return Err(
                self.at(c.span(), "camera: eye, target and up must be finite, eye ≠ target, up not along the view")
            );
        }
        if !(cam.fov_y > 0.0 && cam.fov_y < std::f32::consts::PI && cam.near > 0.0 && cam.near.is_finite()) {
            return Err(self.at(c.span(), "camera: fov_deg must be in (0, 180) and near > 0"));
        }
        Ok(cam)
    }

    fn lights(&self, defs: &[Spanned<LightDef>]) -> crate::Result<Vec<Light>> {
        if let Some(extra) = defs.get(MAX_LIGHTS) {
            return Err(self.at(extra.span(), format!("{} lights; at most {MAX_LIGHTS} are supported", defs.len())));
        }
        defs.iter().enumerate().map(|(i, l)| self.light(i, l)).collect()
    }

    fn light(&self, i: usize, spanned: &Spanned<LightDef>) -> crate::Result<Light> {
        let l = spanned.get_ref();
        let fail = |m: String| self.at(spanned.span(), format!("lights[{i}]: {m}"));
        let kind = match l.kind {
            LightKind::Directional => "a directional",
            LightKind::Point => "a point",
            LightKind::Spot => "a spot",
        };
        let not_for = |key: &str, given: bool, allowed: bool| -> crate::Result<()> {
            if given && !allowed { Err(fail(format!("`{key}` does not apply to {kind} light"))) } else { Ok(()) }
        };
        let (dir, spot) = (l.kind != LightKind::Point, l.kind == LightKind::Spot);
        not_for("direction", l.direction.is_some(), dir)?;
        not_for("position", l.position.is_some(), l.kind != LightKind::Directional)?;
        not_for("attenuation", l.attenuation.is_some(), l.kind != LightKind::Directional)?;
        not_for("inner_deg", l.inner_deg.is_some(), spot)?;
        not_for("outer_deg", l.outer_deg.is_some(), spot)?;
        let need = |key: &str, v: Option<[f32; 3]>| {
            v.map(Vec3::from_array).ok_or_else(|| fail(format!("{kind} light needs `{key}`")))
        };
        let radiance = Vec3::from_array(l.color.unwrap_or([1.0; 3])) * l.intensity.unwrap_or(1.0);
        let diffuse = l.diffuse.map_or(radiance, Vec3::from_array);
        let specular = l.specular.map_or(radiance, Vec3::from_array);
        let attenuation = Vec3::from_array(l.attenuation.unwrap_or([1.0, 0.0, 0.05]));
        let light = match l.kind {
            LightKind::Directional => {
                Light::Directional { direction: need("direction", l.direction)?, diffuse, specular }
            }
            LightKind::Point => {
                Light::Point { position: need("position", l.position)?, diffuse, specular, attenuation }
            }
            LightKind::Spot => {
                let angle = |key: &str, v: Option<f32>| {
                    v.map(f32::to_radians).ok_or_else(|| fail(format!("a spot light needs `{key}`")))
                };
                Light::Spot {
                    position: need("position", l.position)?,
                    direction: need("direction", l.direction)?,
                    diffuse,
                    specular,
                    attenuation,
                    inner: angle("inner_deg", l.inner_deg)?,
                    outer: angle("outer_deg", l.outer_deg)?,
                }
            }
        };
        Ok(light)
    }

    fn path(&self, file: &str) -> PathBuf {
        self.dir.join(file)
    }

    fn environment(&mut self, env: &Spanned<EnvironmentDef>) -> crate::Result<Arc<Texture>> {
        let e = env.get_ref();
        let paths: Vec<PathBuf> = match (&e.faces, &e.cross) {
            (Some(faces), None) if faces.len() == 6 => faces.iter().map(|f| self.path(f)).collect(),
            (Some(faces), None) => {
                return Err(self.at(
                    env.span(),
                    format!("environment: `faces` lists {} files; give 6 (+X −X +Y −Y +Z −Z)", faces.len()),
                ));
            }
            (None, Some(cross)) => vec![self.path(cross)],
            _ => return Err(self.at(env.span(), "environment: give either `faces` (6 files) or `cross` (one file)")),
        };
        match self.cache.cube(&paths, ColorSpace::Srgb) {
            Ok(cube) => Ok(cube),
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                log::warn!("{}: environment: {e}; using a checker cube", self.file.display());
                Ok(Arc::new(image_io::checker_cube("environment", ColorSpace::Srgb)?))
            }
            Err(e) => Err(self.at(env.span(), format!("environment: {e}"))),
        }
    }

    fn material(&mut self, name: &str, spanned: &Spanned<MaterialDef>) -> crate::Result<Material> {
        let d = spanned.get_ref();
        let v = |c: Option<[f32; 3]>, default: Vec3| c.map_or(default, Vec3::from_array);
        let base = Material::named(name);
        let mut m = Material {
            diffuse_color: v(d.diffuse, if d.maps.diffuse.is_some() { Vec3::ONE } else { base.diffuse_color }),
            ambient_color: v(d.ambient, base.ambient_color),
            specular_color: v(d.specular, if d.maps.specular.is_some() { Vec3::ONE } else { base.specular_color }),
            emission_color: v(d.emission, if d.maps.emission.is_some() { Vec3::ONE } else { base.emission_color }),
            shininess: d.shininess.unwrap_or(base.shininess),
            opacity: d.opacity.unwrap_or(base.opacity),
            ior: d.ior.unwrap_or(base.ior),
            specular_model: match d.specular_model {
                Some(SpecularDef::BlinnPhong) => SpecularModel::BlinnPhong,
                _ => SpecularModel::Phong,
            },
            alpha_mode: match d.alpha {
                None | Some(AlphaDef::Opaque) => AlphaMode::Opaque,
                Some(AlphaDef::Blend) => AlphaMode::Blend,
                Some(AlphaDef::Mask(cutoff)) => AlphaMode::Mask { cutoff },
            },
            normal_green_down: d.normal_green_down.unwrap_or(false),
            normal_two_channel: d.normal_two_channel.unwrap_or(false),
            bump_mode: match d.bump_mode {
                Some(BumpDef::SurfaceGradient) => BumpMode::SurfaceGradient,
                _ => BumpMode::TexelDifferences,
            },
            bump_scale: d.bump_scale.unwrap_or(base.bump_scale),
            environment: d.environment.map(|e| match e {
                EnvModeDef::Reflect(strength) => EnvironmentMode::Reflect { strength },
                EnvModeDef::Refract(strength) => EnvironmentMode::Refract { strength },
            }),
            double_sided: d.double_sided.unwrap_or(false),
            ..base
        };
        for (kind, map) in d.maps.each() {
            let tm = self.map(name, kind, map)?;
            m.set_map(kind, Some(tm));
        }
        m.validate().map_err(|e| self.at(spanned.span(), e))?;
        Ok(m)
    }

    fn map(&mut self, material: &str, kind: MapKind, spanned: &Spanned<MapDef>) -> crate::Result<TextureMap> {
        let d = spanned.get_ref();
        let cs = match kind {
            MapKind::Diffuse | MapKind::Ambient | MapKind::Specular | MapKind::Emission | MapKind::LightMap => {
                ColorSpace::Srgb
            }
            _ => ColorSpace::Linear,
        };
        let path = self.path(&d.file);
        let texture = match self.cache.texture(&path, cs) {
            Ok(t) => t,
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                log::warn!("{}: material `{material}`: {e}; using a checker", self.file.display());
                Arc::new(image_io::checker(&d.file, cs))
            }
            Err(e) => return Err(self.at(spanned.span(), format!("material `{material}`, {} map: {e}", kind.name()))),
        };
        let transform = UvTransform {
            scale: Vec2::from_array(d.scale.unwrap_or([1.0, 1.0])),
            offset: Vec2::from_array(d.offset.unwrap_or([0.0, 0.0])),
            rotation: d.rotate_deg.unwrap_or(0.0).to_radians(),
        };
        let wrap = match d.wrap {
            None | Some(WrapDef::Repeat) => Wrap::Repeat,
            Some(WrapDef::MirroredRepeat) => Wrap::MirroredRepeat,
            Some(WrapDef::ClampToEdge) => Wrap::ClampToEdge,
            Some(WrapDef::ClampToBorder) => Wrap::ClampToBorder,
        };
        let filter = match d.filter {
            Some(FilterDef::Nearest) => Filter::Nearest,
            Some(FilterDef::Linear) => Filter::Linear,
            None | Some(FilterDef::Mipmapped) => Filter::Mipmapped,
            Some(FilterDef::Anisotropic) => Filter::Anisotropic,
        };
        let default_set = if kind == MapKind::LightMap { 1 } else { 0 };
        Ok(TextureMap::new(texture)
            .wrap(wrap)
            .filter(filter)
            .transform(transform)
            .uv_set(d.uv_set.unwrap_or(default_set)))
    }

    /// Adds the objects of one `[[objects]]` entry (one per OBJ sub-mesh).
    fn object(
        &mut self,
        i: usize,
        spanned: &Spanned<ObjectDef>,
        named: &HashMap<String, usize>,
        materials: &mut Vec<Material>,
        environment: &mut Option<Arc<Texture>>,
        objects: &mut Vec<Object>,
    ) -> crate::Result<()> {
        let o = spanned.get_ref();
        let (file, text) = (self.file, self.text);
        let fail = |m: String| error_at(file, text, spanned.span(), format!("objects[{i}]: {m}"));
        let label = match (&o.name, o.shape) {
            (Some(name), _) => name.clone(),
            (None, Some(shape)) => format!("objects[{i}] {}", shape_name(shape)),
            (None, None) => format!("objects[{i}]"),
        };
        let parts: Vec<(Arc<Mesh>, usize)> = match (&o.mesh, o.shape) {
            (Some(mesh_file), None) => {
                if o.size.is_some() || o.radius.is_some() || o.segments.is_some() || o.rings.is_some() {
                    return Err(fail("`size`, `radius`, `segments` and `rings` are for shapes, not meshes".into()));
                }
                let loaded = self
                    .obj(mesh_file, materials, environment)
                    .map_err(|e| fail(format!("mesh `{mesh_file}`: {e}")))?;
                let own = match &o.material {
                    Some(name) if !named.contains_key(name) => match loaded.names.get(name) {
                        Some(&m) => Some(m),
                        None => return Err(fail(unknown_material(name, named, Some(&loaded.names)))),
                    },
                    _ => None,
                };
                loaded.meshes.iter().map(|(m, mat)| (m.clone(), own.unwrap_or(*mat))).collect()
            }
            (None, Some(shape)) => vec![(Arc::new(self.shape(shape, &label, o).map_err(fail)?), usize::MAX)],
            _ => return Err(fail("give exactly one of `mesh` (an OBJ file) or `shape`".into())),
        };
        let chosen = match &o.material {
            Some(name) => match named.get(name) {
                Some(&m) => Some(m),
                None if o.mesh.is_some() => None, // an MTL material, resolved above
                None => return Err(fail(unknown_material(name, named, None))),
            },
            None => None,
        };
        let transform = transform(o).map_err(fail)?;
        let projector = o.uv_projector.as_ref().map(ProjectorDef::projector);
        for (mesh, own) in parts {
            let material = match (chosen, own) {
                (Some(m), _) => m,
                (None, usize::MAX) => default_material(materials),
                (None, m) => m,
            };
            let mesh =
                self.prepare(&mesh, projector, o.uv_repeat, &materials[material]).map_err(|e| fail(e.to_string()))?;
            objects.push(Object { mesh, material, transform });
        }
        Ok(())
    }

    /// Loads an OBJ once per scene, appending its materials to the scene's.
    fn obj(
        &mut self,
        file: &str,
        materials: &mut Vec<Material>,
        environment: &mut Option<Arc<Texture>>,
    ) -> crate::Result<Arc<LoadedObj>> {
        let path = self.path(file);
        if let Some(l) = self.objs.get(&path) {
            return Ok(l.clone());
        }
        let ObjScene { meshes, materials: mtl, environment: env } =
            obj::load_obj_cached(&path, &self.opts, &mut self.cache)?;
        let offset = materials.len();
        let names = mtl.iter().enumerate().rev().map(|(j, m)| (m.name.clone(), offset + j)).collect();
        materials.extend(mtl);
        if environment.is_none() {
            *environment = env;
        }
        let meshes = meshes.into_iter().map(|(m, j)| (Arc::new(m), offset + j)).collect();
        let loaded = Arc::new(LoadedObj { meshes, names });
        self.objs.insert(path, loaded.clone());
        Ok(loaded)
    }

    /// A built-in shape with the object's size keys.
    fn shape(&self, shape: ShapeKind, name: &str, o: &ObjectDef) -> Result<Mesh, String> {
        let extra = |key: &str, given: bool| {
            if given { Err(format!("`{key}` does not apply to a {}", shape_name(shape))) } else { Ok(()) }
        };
        match shape {
            ShapeKind::Quad => {
                extra("radius", o.radius.is_some())?;
                extra("segments", o.segments.is_some() || o.rings.is_some())?;
                let [w, h] = o.size.map_or([2.0, 2.0], |s| s.0);
                Ok(shapes::quad(name, w, h, Vec2::ONE))
            }
            ShapeKind::Cube => {
                extra("radius", o.radius.is_some())?;
                extra("segments", o.segments.is_some() || o.rings.is_some())?;
                let [s, t] = o.size.map_or([2.0, 2.0], |s| s.0);
                if s != t {
                    return Err("a cube's `size` is one number (its edge)".into());
                }
                Ok(shapes::cube(name, s))
            }
            ShapeKind::Sphere => {
                extra("size", o.size.is_some())?;
                Ok(shapes::uv_sphere(name, o.radius.unwrap_or(1.0), o.segments.unwrap_or(64), o.rings.unwrap_or(32)))
            }
        }
    }

    /// The object's mesh after its uv changes, with tangents when its material needs them
    /// and a second uv set (a copy of the first) when it reads one the mesh lacks — the
    /// built-in shapes and OBJ files have one set only. Unchanged meshes are shared.
    fn prepare(
        &mut self,
        mesh: &Arc<Mesh>,
        projector: Option<Projector>,
        uv_repeat: Option<[f32; 2]>,
        material: &Material,
    ) -> crate::Result<Arc<Mesh>> {
        let needs_tangents = material.needs_tangents() && mesh.tangents.is_empty();
        let needs_uv1 = material.needs_uv1() && mesh.uvs1.is_empty();
        let edit_uvs = projector.is_some() || uv_repeat.is_some();
        if !edit_uvs && !needs_tangents && !needs_uv1 {
            return Ok(mesh.clone());
        }
        let key = (Arc::as_ptr(mesh) as usize, needs_tangents, needs_uv1);
        if !edit_uvs {
            if let Some(m) = self.derived_meshes.get(&key) {
                return Ok(m.clone());
            }
        }
        let mut m = match projector {
            Some(p) => {
                p.validate()?;
                p.apply(mesh)?
            }
            None => (**mesh).clone(),
        };
        if let Some(r) = uv_repeat {
            m.uvs.iter_mut().for_each(|uv| *uv *= Vec2::from_array(r));
        }
        if edit_uvs {
            m.tangents.clear();
        }
        if material.needs_uv1() && m.uvs1.is_empty() {
            m.uvs1 = m.uvs.clone();
        }
        if material.needs_tangents() && m.tangents.is_empty() {
            m = m.with_tangents()?;
        }
        let m = Arc::new(m);
        if !edit_uvs {
            self.derived_meshes.insert(key, m.clone());
        }
        Ok(m)
    }
}

fn shape_name(s: ShapeKind) -> &'static str {
    match s {
        ShapeKind::Quad => "quad",
        ShapeKind::Sphere => "sphere",
        ShapeKind::Cube => "cube",
    }
}

/// The index of the scene's default material, added on first use.
fn default_material(materials: &mut Vec<Material>) -> usize {
    const NAME: &str = "default (scene file)";
    if let Some(i) = materials.iter().position(|m| m.name == NAME) {
        return i;
    }
    materials.push(Material::named(NAME));
    materials.len() - 1
}

fn unknown_material(name: &str, named: &HashMap<String, usize>, mtl: Option<&HashMap<String, usize>>) -> String {
    let mut known: Vec<&str> = named.keys().chain(mtl.into_iter().flat_map(|m| m.keys())).map(String::as_str).collect();
    known.sort_unstable();
    format!("unknown material `{name}` (known: {})", if known.is_empty() { "none".into() } else { known.join(", ") })
}

/// `T · Rz · Ry · Rx · S`: rotation about X first, then Y, then Z.
fn transform(o: &ObjectDef) -> Result<Mat4, String> {
    let t = Vec3::from_array(o.translate.unwrap_or([0.0; 3]));
    let [rx, ry, rz] = o.rotate_deg.unwrap_or([0.0; 3]).map(f32::to_radians);
    let s = Vec3::from_array(o.scale.map_or([1.0; 3], |s| s.0));
    if s.cmpeq(Vec3::ZERO).any() {
        return Err(format!("scale {s} has a zero component"));
    }
    let m = Mat4::from_translation(t)
        * Mat4::from_rotation_z(rz)
        * Mat4::from_rotation_y(ry)
        * Mat4::from_rotation_x(rx)
        * Mat4::from_scale(s);
    if !m.is_finite() {
        return Err("translate, rotate_deg and scale must be finite".into());
    }
    Ok(m)
}

/// A camera framing the world-space bounds of `objects`.
fn framing_camera_for(objects: &[Object]) -> Camera {
    let (lo, hi) = objects
        .iter()
        .map(|o| {
            let (a, b) = o.mesh.bounds();
            (0..8)
                .map(|c| {
                    o.transform.transform_point3(Vec3::select(
                        glam::BVec3::new(c & 1 != 0, c & 2 != 0, c & 4 != 0),
                        b,
                        a,
                    ))
                })
                .fold(EMPTY_BOUNDS, |acc, p| union(acc, (p, p)))
        })
        .fold(EMPTY_BOUNDS, union);
    framing_camera(lo, hi)
}
