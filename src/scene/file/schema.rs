//! The scene file's shape as serde sees it: one strict struct per TOML table (unknown keys
//! are errors), enums for the string choices, tables kept [`Spanned`] where an error must
//! name their line, and [`Splat`] for keys that take a number or an array.

use std::collections::BTreeMap;
use std::fmt;

use glam::Vec3;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use crate::scene::MapKind;
use crate::scene::projector::Projector;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneDef {
    pub(super) name: Option<String>,
    pub(super) camera: Option<Spanned<CameraDef>>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) ambient: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) background: Option<[f32; 3]>,
    #[serde(default)]
    pub(super) lights: Vec<Spanned<LightDef>>,
    pub(super) environment: Option<Spanned<EnvironmentDef>>,
    pub(super) quality: Option<QualityDef>,
    #[serde(default)]
    pub(super) objects: Vec<Spanned<ObjectDef>>,
    #[serde(default)]
    pub(super) materials: BTreeMap<String, Spanned<MaterialDef>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraDef {
    #[serde(deserialize_with = "exact")]
    pub(super) eye: [f64; 3],
    #[serde(deserialize_with = "exact")]
    pub(super) target: [f64; 3],
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) up: Option<[f32; 3]>,
    pub(super) fov_deg: Option<f32>,
    pub(super) near: Option<f32>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
pub(super) enum LightKind {
    Directional,
    Point,
    Spot,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LightDef {
    #[serde(rename = "type")]
    pub(super) kind: LightKind,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) direction: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) position: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) color: Option<[f32; 3]>,
    pub(super) intensity: Option<f32>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) diffuse: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) specular: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) attenuation: Option<[f32; 3]>,
    pub(super) inner_deg: Option<f32>,
    pub(super) outer_deg: Option<f32>,
    pub(super) casts_shadows: Option<bool>,
    pub(super) shadow: Option<ShadowDef>,
}

/// `shadow = { ... }` on a light: every key optional, defaults from [`crate::scene::Shadow`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ShadowDef {
    pub(super) size: Option<u32>,
    pub(super) filter: Option<String>,
    pub(super) bias_texels: Option<f32>,
    pub(super) normal_offset_texels: Option<f32>,
    pub(super) cascades: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct EnvironmentDef {
    pub(super) faces: Option<Vec<String>>,
    pub(super) cross: Option<String>,
    pub(super) sky: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct QualityDef {
    pub(super) anisotropy: Option<Spanned<u32>>,
    pub(super) lod_bias: Option<Spanned<f32>>,
    pub(super) pack_maps: Option<bool>,
    pub(super) srgb_storage: Option<Spanned<String>>,
    pub(super) texel_aa: Option<bool>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
pub(super) enum ShapeKind {
    Quad,
    Sphere,
    Cube,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectDef {
    pub(super) name: Option<String>,
    pub(super) mesh: Option<String>,
    pub(super) shape: Option<ShapeKind>,
    pub(super) size: Option<Splat<2>>,
    pub(super) radius: Option<f32>,
    pub(super) segments: Option<u32>,
    pub(super) rings: Option<u32>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) uv_repeat: Option<[f32; 2]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) translate: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) rotate_deg: Option<[f32; 3]>,
    pub(super) scale: Option<Splat<3>>,
    pub(super) uv_projector: Option<ProjectorDef>,
    pub(super) material: Option<String>,
    pub(super) casts_shadows: Option<bool>,
    pub(super) receives_shadows: Option<bool>,
}

fn zero3() -> [f32; 3] {
    [0.0; 3]
}

fn up3() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum ProjectorDef {
    Planar {
        #[serde(deserialize_with = "exact")]
        origin: [f32; 3],
        #[serde(deserialize_with = "exact")]
        u_axis: [f32; 3],
        #[serde(deserialize_with = "exact")]
        v_axis: [f32; 3],
    },
    Spherical {
        #[serde(default = "zero3")]
        #[serde(deserialize_with = "exact")]
        center: [f32; 3],
        #[serde(default = "up3")]
        #[serde(deserialize_with = "exact")]
        axis: [f32; 3],
    },
    Cylindrical {
        #[serde(deserialize_with = "exact")]
        a_b: [f32; 3],
        #[serde(deserialize_with = "exact")]
        a_t: [f32; 3],
    },
    Box {
        #[serde(default = "zero3")]
        #[serde(deserialize_with = "exact")]
        center: [f32; 3],
        size: f32,
    },
}

impl ProjectorDef {
    pub(super) fn projector(&self) -> Projector {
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
pub(super) enum SpecularDef {
    Phong,
    BlinnPhong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub(super) enum AlphaDef {
    Opaque,
    Blend,
    Mask(f32),
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(super) enum BumpDef {
    Texel,
    SurfaceGradient,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub(super) enum EnvModeDef {
    Reflect(f32),
    Refract(f32),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialDef {
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) diffuse: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) ambient: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) specular: Option<[f32; 3]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) emission: Option<[f32; 3]>,
    pub(super) shininess: Option<f32>,
    pub(super) opacity: Option<f32>,
    pub(super) ior: Option<f32>,
    pub(super) specular_model: Option<SpecularDef>,
    pub(super) alpha: Option<AlphaDef>,
    pub(super) normal_green_down: Option<bool>,
    pub(super) normal_two_channel: Option<bool>,
    pub(super) normal_encoding: Option<EncodingDef>,
    pub(super) normal_format: Option<Spanned<String>>,
    pub(super) specular_aa: Option<Spanned<String>>,
    pub(super) bump_mode: Option<BumpDef>,
    pub(super) bump_scale: Option<f32>,
    pub(super) environment: Option<EnvModeDef>,
    pub(super) double_sided: Option<bool>,
    pub(super) parallax: Option<ParallaxDef>,
    pub(super) displacement: Option<DisplacementDef>,
    #[serde(default)]
    pub(super) maps: MapsDef,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct MapsDef {
    pub(super) diffuse: Option<Spanned<MapDef>>,
    pub(super) ambient: Option<Spanned<MapDef>>,
    pub(super) specular: Option<Spanned<MapDef>>,
    pub(super) gloss: Option<Spanned<MapDef>>,
    pub(super) emission: Option<Spanned<MapDef>>,
    pub(super) normal: Option<Spanned<MapDef>>,
    pub(super) object_normal: Option<Spanned<MapDef>>,
    pub(super) bump: Option<Spanned<MapDef>>,
    pub(super) alpha: Option<Spanned<MapDef>>,
    pub(super) light: Option<Spanned<MapDef>>,
}

impl MapsDef {
    /// The maps given, with their kinds.
    pub(super) fn each(&self) -> impl Iterator<Item = (MapKind, &Spanned<MapDef>)> {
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
pub(super) enum WrapDef {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
    ClampToBorder,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub(super) enum EncodingDef {
    Xyz,
    Xy,
    Octahedral,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(super) enum FilterDef {
    Nearest,
    Linear,
    Mipmapped,
    Anisotropic,
    NearestMipmapNearest,
    LinearMipmapNearest,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MapDef {
    pub(super) file: String,
    pub(super) wrap: Option<WrapDef>,
    pub(super) filter: Option<FilterDef>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) scale: Option<[f32; 2]>,
    #[serde(default, deserialize_with = "exact_opt")]
    pub(super) offset: Option<[f32; 2]>,
    pub(super) rotate_deg: Option<f32>,
    pub(super) uv_set: Option<u8>,
    pub(super) depth: Option<bool>,
}

/// `displacement = { ... }` on a material: every key optional, defaults from
/// [`crate::scene::Displacement`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DisplacementDef {
    pub(super) scale: Option<f32>,
    pub(super) max_level: Option<u32>,
    pub(super) edge_px: Option<f32>,
}

/// `parallax = { ... }` on a material: every key optional, defaults from
/// [`crate::scene::Parallax`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ParallaxDef {
    pub(super) mode: Option<String>,
    pub(super) scale: Option<f32>,
    pub(super) min_layers: Option<u32>,
    pub(super) max_layers: Option<u32>,
    pub(super) refine: Option<u32>,
    pub(super) self_shadow: Option<bool>,
    pub(super) clip: Option<bool>,
}

/// A number a scene file gives: finite (TOML spells NaN and infinity `nan` and `inf`).
pub(super) trait Number: Copy + Default + for<'de> Deserialize<'de> + fmt::Display {
    fn finite(self) -> bool;
}

impl Number for f32 {
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Number for f64 {
    fn finite(self) -> bool {
        self.is_finite()
    }
}

/// An array of exactly `N` finite numbers: serde's own arrays, read from TOML, ignore
/// elements past the `N`th (`eye = [0, 0, 3, 7]` would read as `[0, 0, 3]`).
struct Exact<T, const N: usize>(std::marker::PhantomData<T>);

impl<'de, T: Number, const N: usize> Visitor<'de> for Exact<T, N> {
    type Value = [T; N];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of {N} finite numbers")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut out = [T::default(); N];
        for (i, o) in out.iter_mut().enumerate() {
            *o = seq.next_element::<T>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
            if !o.finite() {
                return Err(de::Error::invalid_value(de::Unexpected::Other(&format!("{o}")), &self));
            }
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(N + 1, &self));
        }
        Ok(out)
    }
}

/// Deserialises a key holding [`Exact`]ly `N` numbers.
pub(super) fn exact<'de, D: Deserializer<'de>, T: Number, const N: usize>(d: D) -> Result<[T; N], D::Error> {
    d.deserialize_seq(Exact::<T, N>(std::marker::PhantomData))
}

/// [`exact`] for an optional key (with `#[serde(default)]`: absent is `None`).
pub(super) fn exact_opt<'de, D: Deserializer<'de>, T: Number, const N: usize>(
    d: D,
) -> Result<Option<[T; N]>, D::Error> {
    exact(d).map(Some)
}

/// A number (every component the same) or an array of `N` numbers.
#[derive(Clone, Copy)]
pub(super) struct Splat<const N: usize>(pub(super) [f32; N]);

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
