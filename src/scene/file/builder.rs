//! From the file's shape to a [`Scene`]: the [`Builder`] turns each table into lights,
//! materials, maps, the environment and objects, loading every OBJ and texture once,
//! preparing meshes (projected uvs, tangents, a second uv set) for their materials, and
//! placing every error at `FILE:LINE`.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DVec3, Mat4, Vec2, Vec3};
use toml::Spanned;

use super::schema::{
    AlphaDef, BumpDef, CameraDef, EncodingDef, EnvModeDef, EnvironmentDef, FilterDef, LightDef, LightKind, MapDef,
    MaterialDef, ObjectDef, ProjectorDef, SceneDef, ShapeKind, SpecularDef, WrapDef,
};
use super::{DEFAULT_ANISOTROPY, file_name, framing_camera_for, line_col};
use crate::Error;
use crate::scene::image_io::{self, TextureCache};
use crate::scene::obj::{self, MissingTextures, ObjOptions, ObjScene};
use crate::scene::projector::Projector;
use crate::scene::warnings::Warnings;
use crate::scene::{
    AlphaMode, BumpMode, Camera, ColorSpace, Displacement, EnvironmentMode, Filter, Light, MAX_LIGHTS, MapKind,
    Material, Mesh, NormalEncoding, NormalFormat, Object, Parallax, ParallaxMode, Scene, Shadow, ShadowFilter,
    SpecularAa, SpecularModel, Texture, TextureMap, UvTransform, Wrap, shapes,
};
use crate::scene::{DEFAULT_LOD_BIAS, SrgbStorage, lod_bias_fault};

/// An OBJ file loaded for the scene, and where its materials start in the scene's list.
struct LoadedObj {
    /// Each mesh, its material's index in the scene, and whether the file gave it uvs.
    meshes: Vec<(Arc<Mesh>, usize, bool)>,
    names: HashMap<String, usize>,
}

/// A mesh prepared for a material, and the mesh it was made from (held so that the cache key,
/// the source's address, cannot be reused by another mesh while the entry exists).
struct DerivedMesh {
    _source: Arc<Mesh>,
    mesh: Arc<Mesh>,
}

/// Builds the [`Scene`] of one scene file, holding what its tables share: the file and its
/// text (for errors), its directory (for paths), and the OBJs, textures and derived meshes
/// loaded so far.
pub(super) struct Builder<'a> {
    file: &'a Path,
    dir: PathBuf,
    text: &'a str,
    opts: ObjOptions,
    cache: TextureCache,
    objs: HashMap<PathBuf, Arc<LoadedObj>>,
    /// Input problems found so far.
    warnings: Warnings,
    /// Meshes given tangents or a second uv set, by (source mesh address, which was added).
    /// Each entry keeps its source mesh alive: an address is only an identity while the
    /// allocation behind it exists, and a dropped shape's address is soon reused by the next.
    derived_meshes: HashMap<(usize, bool, bool), DerivedMesh>,
}

/// An error `FILE:LINE: message`, the line being that of byte `span.start` of `text`.
fn error_at(file: &Path, text: &str, span: std::ops::Range<usize>, msg: impl fmt::Display) -> Error {
    let (line, _) = line_col(text, span.start);
    Error::input(format!("{}:{line}", file.display()), msg.to_string())
}

impl<'a> Builder<'a> {
    /// A builder for the scene file at `file`, whose text is `text`.
    pub(super) fn new(file: &'a Path, text: &'a str, opts: &ObjOptions) -> Self {
        Builder {
            file,
            dir: file.parent().unwrap_or(Path::new("")).to_path_buf(),
            text,
            opts: *opts,
            cache: TextureCache::default(),
            objs: HashMap::new(),
            warnings: Warnings::new(opts.strict),
            derived_meshes: HashMap::new(),
        }
    }
}

impl Builder<'_> {
    /// An error `FILE:LINE: message` at the start of `span`.
    fn at(&self, span: std::ops::Range<usize>, msg: impl fmt::Display) -> Error {
        error_at(self.file, self.text, span, msg)
    }

    /// `FILE:LINE` of the start of `span`, for warnings.
    fn place(&self, span: std::ops::Range<usize>) -> String {
        format!("{}:{}", self.file.display(), line_col(self.text, span.start).0)
    }

    pub(super) fn scene(&mut self, def: SceneDef) -> crate::Result<Scene> {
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
        let anisotropy = match def.quality.as_ref().and_then(|q| q.anisotropy.clone()) {
            Some(a) if !(1..=16).contains(a.get_ref()) => {
                return Err(self.at(a.span(), format!("anisotropy {} must be in 1..16", a.get_ref())));
            }
            Some(a) => a.into_inner(),
            None => DEFAULT_ANISOTROPY,
        };
        let lod_bias = match def.quality.as_ref().and_then(|q| q.lod_bias.clone()) {
            Some(b) => match lod_bias_fault(*b.get_ref()) {
                Some(fault) => return Err(self.at(b.span(), fault)),
                None => b.into_inner(),
            },
            None => DEFAULT_LOD_BIAS,
        };
        let srgb_storage = match def.quality.as_ref().and_then(|q| q.srgb_storage.as_ref()) {
            Some(s) => SrgbStorage::parse(s.get_ref()).map_err(|e| self.at(s.span(), e))?,
            None => SrgbStorage::Auto,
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
            lod_bias,
            pack_maps: def.quality.as_ref().and_then(|q| q.pack_maps).unwrap_or(true),
            srgb_storage,
            texel_aa: def.quality.as_ref().and_then(|q| q.texel_aa).unwrap_or(true),
            warnings: std::mem::take(&mut self.warnings).into_vec(),
        };
        scene.validate().map_err(|e| Error::input(self.file, e.to_string()))?;
        Ok(scene)
    }

    fn camera(&self, c: &Spanned<CameraDef>) -> crate::Result<Camera> {
        let d = c.get_ref();
        let cam = Camera {
            eye: DVec3::from_array(d.eye),
            target: DVec3::from_array(d.target),
            up: Vec3::from_array(d.up.unwrap_or([0.0, 1.0, 0.0])),
            fov_y: d.fov_deg.unwrap_or(45.0).to_radians(),
            near: d.near.unwrap_or(0.1),
        };
        match cam.fault() {
            Some(fault) => Err(self.at(c.span(), fault)),
            None => Ok(cam),
        }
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
        let need64 = |key: &str, v: Option<[f64; 3]>| {
            v.map(DVec3::from_array).ok_or_else(|| fail(format!("{kind} light needs `{key}`")))
        };
        let radiance = Vec3::from_array(l.color.unwrap_or([1.0; 3])) * l.intensity.unwrap_or(1.0);
        let diffuse = l.diffuse.map_or(radiance, Vec3::from_array);
        let specular = l.specular.map_or(radiance, Vec3::from_array);
        let attenuation = Vec3::from_array(l.attenuation.unwrap_or([1.0, 0.0, 0.05]));
        let light = match l.kind {
            LightKind::Directional => {
                Light::Directional { direction: need("direction", l.direction)?, diffuse, specular, shadow: None }
            }
            LightKind::Point => {
                Light::Point { position: need64("position", l.position)?, diffuse, specular, attenuation, shadow: None }
            }
            LightKind::Spot => {
                let angle = |key: &str, v: Option<f32>| {
                    v.map(f32::to_radians).ok_or_else(|| fail(format!("a spot light needs `{key}`")))
                };
                Light::Spot {
                    position: need64("position", l.position)?,
                    direction: need("direction", l.direction)?,
                    diffuse,
                    specular,
                    attenuation,
                    inner: angle("inner_deg", l.inner_deg)?,
                    outer: angle("outer_deg", l.outer_deg)?,
                    shadow: None,
                }
            }
        };
        let shadow = match (l.casts_shadows, &l.shadow) {
            (Some(false), Some(_)) => return Err(fail("`shadow` is given but `casts_shadows = false`".into())),
            (Some(false), None) | (None, None) => None,
            (_, Some(d)) => {
                let mut s = Shadow::default();
                s.size = d.size.unwrap_or(s.size);
                if let Some(f) = &d.filter {
                    s.filter = ShadowFilter::parse(f).map_err(|e| fail(e.to_string()))?;
                }
                s.bias_texels = d.bias_texels.unwrap_or(s.bias_texels);
                s.normal_offset_texels = d.normal_offset_texels.unwrap_or(s.normal_offset_texels);
                s.cascades = d.cascades.unwrap_or(s.cascades);
                Some(s)
            }
            (Some(true), None) => Some(Shadow::default()),
        };
        let light = light.with_shadow(shadow);
        if let Some(s) = light.shadow() {
            s.validate(i, l.kind == LightKind::Directional).map_err(|e| fail(e.to_string()))?;
        }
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
                self.warnings.warn(self.place(env.span()), format!("environment: {e}; using a checker cube"))?;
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
            normal_encoding: match (d.normal_encoding, d.normal_two_channel) {
                (Some(EncodingDef::Octahedral), _) => NormalEncoding::Octahedral,
                (Some(EncodingDef::Xy), _) | (None, Some(true)) => NormalEncoding::Xy,
                _ => NormalEncoding::Xyz,
            },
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
        if let Some(p) = &d.parallax {
            let mut out = match &p.mode {
                Some(mode) => {
                    Parallax::new(ParallaxMode::parse(mode).map_err(|e| self.at(spanned.span(), e.to_string()))?)
                }
                None => Parallax::default(),
            };
            out.scale = p.scale.unwrap_or(out.scale);
            out.min_layers = p.min_layers.unwrap_or(out.min_layers);
            out.max_layers = p.max_layers.unwrap_or(out.max_layers.max(out.min_layers));
            out.refine = p.refine.unwrap_or(out.refine);
            out.self_shadow = p.self_shadow.unwrap_or(out.self_shadow);
            out.clip = p.clip.unwrap_or(out.clip);
            m.parallax = Some(out);
        }
        if let Some(d) = &d.displacement {
            let base = Displacement::default();
            m.displacement = Some(Displacement {
                scale: d.scale.unwrap_or(base.scale),
                max_level: d.max_level.unwrap_or(base.max_level),
                edge_px: d.edge_px.unwrap_or(base.edge_px),
            });
        }
        if let Some(format) = &d.normal_format {
            // The loader's conversion: the map as loaded, stored in the format asked for.
            let f = NormalFormat::parse(format.get_ref()).map_err(|e| self.at(format.span(), e.to_string()))?;
            m.set_normal_format(f).map_err(|e| self.at(format.span(), e.to_string()))?;
        }
        if let Some(aa) = &d.specular_aa {
            let aa = SpecularAa::parse(aa.get_ref()).map_err(|e| self.at(aa.span(), e.to_string()))?;
            m.set_specular_aa(aa);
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
        let loaded = if matches!(kind, MapKind::Normal | MapKind::ObjectNormal) {
            self.cache.normal_map(&path)
        } else {
            self.cache.texture(&path, cs)
        };
        let texture = match loaded {
            Ok(t) => t,
            Err(e) if self.opts.missing_textures == MissingTextures::Checker => {
                let msg = format!("material `{material}`, {} map: {e}; using a checker", kind.name());
                self.warnings.warn(self.place(spanned.span()), msg)?;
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
            Some(FilterDef::NearestMipmapNearest) => Filter::NearestMipmapNearest,
            Some(FilterDef::LinearMipmapNearest) => Filter::LinearMipmapNearest,
        };
        let default_set = if kind == MapKind::LightMap { 1 } else { 0 };
        if d.depth.is_some() && kind != MapKind::Bump {
            let msg = format!("material `{material}`, {} map: `depth` applies to the bump (height) map", kind.name());
            return Err(self.at(spanned.span(), msg));
        }
        let mut map = TextureMap::new(texture)
            .wrap(wrap)
            .filter(filter)
            .transform(transform)
            .uv_set(d.uv_set.unwrap_or(default_set));
        map.depth = d.depth.unwrap_or(false);
        Ok(map)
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
                let obj_path = self.path(mesh_file);
                let mut parts = Vec::with_capacity(loaded.meshes.len());
                for (m, mat, has_uvs) in &loaded.meshes {
                    let material = own.unwrap_or(*mat);
                    if o.uv_projector.is_none() {
                        obj::warn_missing_uvs(&obj_path, m, *has_uvs, &materials[material], &mut self.warnings)?;
                    }
                    parts.push((m.clone(), material));
                }
                parts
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
            let mut object = Object::new_f64(mesh, material, transform);
            object.casts_shadows = o.casts_shadows.unwrap_or(true);
            object.receives_shadows = o.receives_shadows.unwrap_or(true);
            objects.push(object);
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
        let ObjScene { meshes, materials: mtl, environment: env, warnings } =
            obj::load_obj_cached(&path, &self.opts, &mut self.cache)?;
        self.warnings.extend(warnings);
        let offset = materials.len();
        let names = mtl.iter().enumerate().rev().map(|(j, m)| (m.name.clone(), offset + j)).collect();
        materials.extend(mtl);
        if environment.is_none() {
            *environment = env;
        }
        let meshes = meshes.into_iter().map(|m| (Arc::new(m.mesh), offset + m.material, m.has_uvs)).collect();
        let loaded = Arc::new(LoadedObj { meshes, names });
        self.objs.insert(path, loaded.clone());
        Ok(loaded)
    }

    /// A built-in shape with the object's size keys.
    fn shape(&self, shape: ShapeKind, name: &str, o: &ObjectDef) -> Result<Mesh, String> {
        let extra = |key: &str, given: bool| {
            if given { Err(format!("`{key}` does not apply to a {}", shape_name(shape))) } else { Ok(()) }
        };
        // A shape of no size has no surface to shade (`scale = 0` is refused alike); the
        // object's transform scales a shape, so a finite positive size is all it needs.
        let positive = |key: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(format!("`{key}` is {v}; it must be positive and finite"))
            }
        };
        match shape {
            ShapeKind::Quad => {
                extra("radius", o.radius.is_some())?;
                extra("segments", o.segments.is_some() || o.rings.is_some())?;
                let [w, h] = o.size.map_or([2.0, 2.0], |s| s.0);
                Ok(shapes::quad(name, positive("size", w)?, positive("size", h)?, Vec2::ONE))
            }
            ShapeKind::Cube => {
                extra("radius", o.radius.is_some())?;
                extra("segments", o.segments.is_some() || o.rings.is_some())?;
                let [s, t] = o.size.map_or([2.0, 2.0], |s| s.0);
                if s != t {
                    return Err("a cube's `size` is one number (its edge)".into());
                }
                Ok(shapes::cube(name, positive("size", s)?))
            }
            ShapeKind::Sphere => {
                extra("size", o.size.is_some())?;
                let radius = positive("radius", o.radius.unwrap_or(1.0))?;
                let (segments, rings) = (o.segments.unwrap_or(64), o.rings.unwrap_or(32));
                if !(3..=shapes::MAX_SPHERE_SEGMENTS).contains(&segments)
                    || !(2..=shapes::MAX_SPHERE_SEGMENTS).contains(&rings)
                    || u64::from(segments) * u64::from(rings) > shapes::MAX_SPHERE_QUADS
                {
                    return Err(format!(
                        "a sphere of {segments} segments and {rings} rings; segments are 3 to {m}, rings 2 to {m}, \
                         and segments × rings at most {}",
                        shapes::MAX_SPHERE_QUADS,
                        m = shapes::MAX_SPHERE_SEGMENTS
                    ));
                }
                Ok(shapes::uv_sphere(name, radius, segments, rings))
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
            if let Some(d) = self.derived_meshes.get(&key) {
                return Ok(d.mesh.clone());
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
            self.derived_meshes.insert(key, DerivedMesh { _source: mesh.clone(), mesh: m.clone() });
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
/// T · R · S, with the translation in f64 (positions far from the origin stay exact).
fn transform(o: &ObjectDef) -> Result<DMat4, String> {
    let t = DVec3::from_array(o.translate.unwrap_or([0.0; 3]));
    let [rx, ry, rz] = o.rotate_deg.unwrap_or([0.0; 3]).map(f32::to_radians);
    let s = Vec3::from_array(o.scale.map_or([1.0; 3], |s| s.0));
    if s.cmpeq(Vec3::ZERO).any() {
        return Err(format!("scale {s} has a zero component"));
    }
    let m = DMat4::from_translation(t)
        * (Mat4::from_rotation_z(rz) * Mat4::from_rotation_y(ry) * Mat4::from_rotation_x(rx) * Mat4::from_scale(s))
            .as_dmat4();
    if !m.is_finite() {
        return Err("translate, rotate_deg and scale must be finite".into());
    }
    Ok(m)
}
