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
//! casts_shadows = true               # default false: a shadow map with the defaults below
//! shadow = { size = 2048, filter = "pcf3", bias_texels = 1.5, normal_offset_texels = 1.0, cascades = 1 }
//! #   (implies casts_shadows; every key optional, these are the defaults). filter: "hardware"
//! #   (one 2×2 compare lookup), "pcf3"/"pcf5"/"pcf7" (N×N lookups), "poisson" (16 rotated
//! #   taps); biases in shadow-map texels; cascades 1..=4, directional lights only.
//! #   Point lights render a cube (six faces), spot lights one perspective map.
//!
//! [environment]                      # a cube map: reflected, refracted, and the sky
//! faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"]  # +X −X +Y −Y +Z −Z
//! # cross = "cross.png"              # or one horizontal (4:3) / vertical (3:4) cross
//! sky = true                         # draw it as the background (default false)
//!
//! [quality]
//! anisotropy = 16                    # 1..16, for maps with filter = "anisotropic" (default 16)
//! lod_bias = -0.75                   # levels added to every mipmapped map's level of detail,
//!                                    # -2..=2 (default -0.75: as sharp as the pixel's own average)
//! pack_maps = true                   # a gloss or grey specular map rides in the diffuse map's
//!                                    # free alpha (gloss: or the specular map's), sampled the
//!                                    # same way: one fetch for both
//! srgb_storage = "auto"              # colour maps on the GPU: "srgb8" (decoded by the sampler),
//!                                    # "linear16" (decoded once, 16-bit), "auto" (default:
//!                                    # linear16 on a CPU device such as lavapipe, else srgb8)
//! texel_aa = true                    # maps with filter = "nearest" keep crisp texels but blend
//!                                    # two across an edge by the pixel's coverage (default
//!                                    # true; false: plain nearest, one texel a pixel)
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
//! casts_shadows = true               # default true: drawn into shadow maps
//! receives_shadows = true            # default true: shadowed by them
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
//! normal_two_channel = false         # true: the same as normal_encoding = "xy"
//! normal_encoding = "xyz"            # "xy" (z rebuilt) or "octahedral"
//! normal_format = "rgb8"             # store the loaded map as rgb8, rg8, rg16, oct16 or
//!                                    #   oct24 (converted on load; sets normal_encoding)
//! specular_aa = "toksvig"            # the normal maps' spread widens the highlight; or "off"
//! bump_mode = "texel"                # or "surface-gradient"
//! bump_scale = 1.0
//! environment = { reflect = 0.5 }    # or { refract = 0.8 }
//! double_sided = false
//! parallax = { mode = "occlusion", scale = 0.05, min_layers = 8, max_layers = 32, refine = 1,
//!              self_shadow = false, clip = false }
//! #   needs a bump map (the height field); every key optional, these are the defaults. mode:
//! #   "offset", "steep", "occlusion", "relief"; scale: the deepest point's depth in uv units;
//! #   refine: secant (occlusion, default 1) or bisection (relief, default 5) steps; clip: discard where the
//! #   displaced uv leaves [0, 1]² (silhouettes). With a normal map too, the height map only
//! #   moves the lookup and the normal map gives the normal.
//! displacement = { scale = 0.05, max_level = 32, edge_px = 8 }
//! #   needs a bump map: the mesh is tessellated (each edge into about edge_px-pixel pieces,
//! #   at most max_level) and moved along its normal by scale · (h − 1) object units.
//!
//! [materials.brick.maps.diffuse]     # diffuse ambient specular gloss emission normal
//! file = "brick.png"                 #   object_normal bump alpha light
//! wrap = "repeat"                    # mirrored-repeat, clamp-to-edge, clamp-to-border
//! filter = "mipmapped"               # nearest, linear, anisotropic (level 0: nearest,
//!                                    #   linear; nearest level: nearest-mipmap-nearest,
//!                                    #   linear-mipmap-nearest)
//! scale = [1, 1]                     # uv' = R(rotate) · (uv · scale) + offset, in lamina's
//! offset = [0, 0]                    #   uv space (v = 0 at the image top)
//! rotate_deg = 0
//! uv_set = 0                         # light maps default to 1
//! depth = false                      # bump map only: texels are depths (bright = deep)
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

mod builder;
mod schema;

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use builder::Builder;
use schema::SceneDef;

use super::obj::{self, ObjOptions, ObjScene};
use super::warnings::Warnings;
use super::{Camera, Light, Object, Scene};
use crate::Error;

/// Loads `FILE.obj` with [`scene_from_obj`] and anything else with [`load_scene`]: what the
/// CLI's `--scene` accepts.
pub fn load(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let is_obj = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if is_obj { scene_from_obj(path, opts) } else { load_scene(path, opts) }
}

/// Loads a TOML scene file (see the module docs for the schema) and validates the scene.
pub fn load_scene(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let open = |e: std::io::Error| Error::input(path, format!("cannot open scene file: {e}"));
    let text = String::from_utf8(crate::scene::read_input(path).map_err(open)?).map_err(|_| {
        open(std::io::Error::new(std::io::ErrorKind::InvalidData, "stream did not contain valid UTF-8"))
    })?;
    let def: SceneDef = toml::from_str(&text).map_err(|e| {
        let place = e.span().map(|s| line_col(&text, s.start)).map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default();
        Error::input(format!("{}{place}", path.display()), e.message().trim_end())
    })?;
    Builder::new(path, &text, opts).scene(def)
}

/// A scene showing one OBJ file: its MTL materials (and `refl` environment), a camera that
/// frames its bounds ([`framing_camera`]), one white directional light from the upper left
/// front and ambient light 0.1. With [`ObjOptions::uv_projector`] every mesh gets its uvs
/// from that projector fitted to the model's bounds; without it, a mesh lacking uvs under a
/// textured material is a warning.
pub fn scene_from_obj(path: &Path, opts: &ObjOptions) -> crate::Result<Scene> {
    let mut obj = obj::load_obj(path, opts)?;
    let mut warnings = Warnings::new(opts.strict);
    warnings.extend(std::mem::take(&mut obj.warnings));
    let (lo, hi) = obj.bounds();
    let projector = opts.uv_projector.map(|kind| kind.fit(lo, hi));
    let mut objects = Vec::with_capacity(obj.meshes.len());
    for m in obj.meshes.iter() {
        let material = &obj.materials[m.material];
        let mesh = match projector {
            Some(p) => {
                let mut projected = p.apply(&m.mesh).map_err(|e| Error::input(path, e.to_string()))?;
                projected.tangents.clear();
                if material.needs_tangents() {
                    projected = projected.with_tangents().map_err(|e| Error::input(path, e.to_string()))?;
                }
                projected
            }
            None => {
                obj::warn_missing_uvs(path, &m.mesh, m.has_uvs, material, &mut warnings)?;
                m.mesh.clone()
            }
        };
        objects.push(Object::new(Arc::new(mesh), m.material, Mat4::IDENTITY));
    }
    let ObjScene { materials, environment, .. } = obj;
    let scene = Scene {
        name: file_name(path),
        camera: framing_camera(lo, hi),
        lights: vec![Light::Directional {
            direction: Vec3::new(1.0, -1.0, -1.0).normalize(),
            diffuse: Vec3::ONE,
            specular: Vec3::ONE,
            shadow: None,
        }],
        ambient_light: Vec3::splat(0.1),
        background: Vec3::new(0.02, 0.025, 0.035),
        materials,
        objects,
        environment,
        sky: false,
        anisotropy: DEFAULT_ANISOTROPY,
        lod_bias: crate::scene::DEFAULT_LOD_BIAS,
        pack_maps: true,
        srgb_storage: Default::default(),
        texel_aa: true,
        warnings: warnings.into_vec(),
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
    Camera { fov_y, near: (distance - radius) * 0.1, ..Camera::looking_at(eye, center) }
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

/// A camera framing the world-space bounds of `objects`.
fn framing_camera_for(objects: &[Object]) -> Camera {
    let (lo, hi) = objects
        .iter()
        .map(|o| {
            let (a, b) = o.mesh.bounds();
            (0..8)
                .map(|c| {
                    o.transform
                        .transform_point3(
                            Vec3::select(glam::BVec3::new(c & 1 != 0, c & 2 != 0, c & 4 != 0), b, a).as_dvec3(),
                        )
                        .as_vec3()
                })
                .fold(EMPTY_BOUNDS, |acc, p| union(acc, (p, p)))
        })
        .fold(EMPTY_BOUNDS, union);
    framing_camera(lo, hi)
}
