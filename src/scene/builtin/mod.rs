//! Scenes that ship with lamina, built entirely in code (procedural textures, primitive
//! meshes), so a render needs no asset files and is byte-for-byte reproducible.
//!
//! A built-in scene is a complete [`Scene`]: camera, lights and materials are fixed, and the
//! camera is framed for a 4:3 image. Colours are linear RGB; texture bytes are sRGB (colour
//! maps) or linear (data maps) as their [`ColorSpace`](super::ColorSpace) says.
//!
//! Besides the default `showcase`, which combines most maps, there is one *teaching scene*
//! per technique — `lecture` (the lecture's bump-shader set-up), `diffuse`, `ambient`, `emission`, `specular`, `gloss`, `normal-tangent`,
//! `normal-object`, `bump`, `specular-aa`, `alpha-mask`, `alpha-blend`, `lightmap`, `envmap-reflect`,
//! `envmap-refract`, the four `uv-*` projector scenes, `wrap-modes`, the five `shadow-*`
//! scenes (directional, spot, point, alpha-tested casters, cascades), `parallax` (the four
//! modes on one wall) and `displacement` (normal map vs parallax occlusion vs displacement) — each with a
//! one-line description of what to look at ([`list`]).
//!
//! # What a renderer needs for them
//!
//! * `alpha-mask` materials and the `alpha-blend` panes are `double_sided` (no back-face
//!   culling). The blended panes overlap in depth and must be drawn after the opaque
//!   objects, sorted back to front (by object distance to the eye).
//! * `lightmap` has **no lights** and no ambient light: all light is baked into light maps
//!   read through uv set 1, so a surface shows the light map's term `k_d × L_map` alone.
//!   The floor and walls share one float atlas, the sphere has an sRGB one.
//! * `showcase`, `envmap-reflect` and `envmap-refract` have an environment cube map and
//!   `sky = true` (the sky pass draws the background).
//! * `wrap-modes` needs the four wrap modes with `Filter::Nearest` and per-map uv
//!   transforms; `showcase` maps its emission sign once across a wall whose other maps
//!   tile, also through a per-map transform.

mod alpha;
mod helpers;
mod lighting;
mod maps;
mod meshes;
mod normals;
mod shadows;
mod showcase;
mod uv;

use alpha::{alpha_blend, alpha_mask};
use lighting::{ambient, envmap_reflect, envmap_refract, lightmap};
use maps::{diffuse, emission, gloss, specular};
use normals::{bump, lecture, normal_object, normal_tangent, specular_aa};
use shadows::{displacement, parallax, shadow_alpha, shadow_cascades, shadow_directional, shadow_point, shadow_spot};
use showcase::showcase;
use uv::{uv_box, uv_cylindrical, uv_planar, uv_spherical, wrap_modes};

use super::Scene;
use crate::Error;

/// One built-in scene: the name typed on the command line, a one-line description of what
/// to look at, the code that builds it, and how far (mean FLIP) a render may drift from its
/// golden image before the golden test fails. [`list`] is the one table of them; the CLI,
/// the golden tests and the benchmarks all read it.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// The name [`build`] accepts.
    pub name: &'static str,
    /// What the scene shows and what to look at.
    pub description: &'static str,
    /// The golden test's mean-FLIP threshold. lavapipe is deterministic, so a render on the
    /// same driver matches to ~0; the margin absorbs other drivers' rounding of filtering and
    /// sRGB encoding while still catching a wrong map, light or convention.
    pub golden_flip: f32,
    builder: fn() -> crate::Result<Scene>,
}

impl Builtin {
    const fn new(
        name: &'static str,
        description: &'static str,
        builder: fn() -> crate::Result<Scene>,
        golden_flip: f32,
    ) -> Self {
        Self { name, description, golden_flip, builder }
    }

    /// Builds and validates the scene.
    pub fn build(&self) -> crate::Result<Scene> {
        let t0 = std::time::Instant::now();
        let scene = (self.builder)()?;
        scene.validate()?;
        log::info!("built-in `{}` built in {:.1} ms", self.name, t0.elapsed().as_secs_f64() * 1e3);
        Ok(scene)
    }
}

/// The scene rendered when none is named.
pub const DEFAULT: &str = "showcase";

static BUILTINS: &[Builtin] = &[
    Builtin::new(
        "showcase",
        "brick wall (colour, normal, specular maps, a neon emission sign) and a dimpled enamel sphere \
         (normal + gloss maps, Fresnel sky reflection) under a warm sun: bevels lit on their upper left",
        showcase,
        0.01,
    ),
    Builtin::new(
        "diffuse",
        "colour maps only, a brick quad and a planet sphere under one sun: texture detail with Lambert \
         shading, no relief, no highlights",
        diffuse,
        0.01,
    ),
    Builtin::new(
        "ambient",
        "ambient light alone in two identical room corners with a ball: left with an ambient-occlusion \
         map (dark corners, a contact shadow, a round ball), right without (flat colours, a disc)",
        ambient,
        0.01,
    ),
    Builtin::new(
        "emission",
        "emission maps on dark objects lit from behind: the glowing letters are as bright on the unlit \
         front as on the lit rim, since k_e ignores lights",
        emission,
        0.01,
    ),
    Builtin::new(
        "specular",
        "a specular-colour map (white-glazed and gold tiles, dull grout) on two spheres, Phong left and \
         Blinn-Phong right at one exponent: highlights stop at the grout, gold glints gold, Blinn's is wider",
        specular,
        0.01,
    ),
    Builtin::new(
        "gloss",
        "a gloss map of 8 bands on a cylinder, each band's exponent (2 to 1024) printed on it: the \
         vertical highlight narrows and sharpens band by band",
        gloss,
        0.01,
    ),
    Builtin::new(
        "lecture",
        "the lecture's bump-shader set-up: one sun, a diffuse and a tangent-space normal map, Phong, on a \
         brick wall and a dimpled sphere; `--shading lecture` renders it with the lecture's own shader",
        lecture,
        0.01,
    ),
    Builtin::new(
        "normal-tangent",
        "a tangent-space normal map of bevelled tiles on a cube and a sphere: every tile bulges \
         outward, lit on its upper-left edges, on every face",
        normal_tangent,
        0.01,
    ),
    Builtin::new(
        "normal-object",
        "an object-space normal map (left, no tangents) and the tangent-space map of the same dimples \
         (right): the two spheres should look identical",
        normal_object,
        0.01,
    ),
    Builtin::new(
        "bump",
        "a height map of raised letters, TexelDifferences (left, tangent frame) vs SurfaceGradient \
         (right, screen derivatives): both show raised letters lit from the upper left",
        bump,
        0.01,
    ),
    Builtin::new(
        "specular-aa",
        "peened metal to the horizon under two low suns ahead, Toksvig specular anti-aliasing off (left) \
         and on (right): near, both glitter bump by bump; far, the left's streak narrows into a bright \
         mirror-like line, the right's keeps the glitter's width as a dimmer glow",
        specular_aa,
        0.01,
    ),
    Builtin::new(
        "alpha-mask",
        "alpha-tested cut-outs in front of a brick wall: a chain-link fence (alpha map) and leaves \
         (diffuse alpha), double-sided; hard edges, the wall shows through the holes",
        alpha_mask,
        0.01,
    ),
    Builtin::new(
        "alpha-blend",
        "three overlapping translucent panes (red, green, blue, 50 % opaque) in front of an opaque \
         sphere: overlaps mix both tints; needs back-to-front sorting",
        alpha_blend,
        0.01,
    ),
    Builtin::new(
        "lightmap",
        "a room corner lit only by baked light maps on uv set 1 (a float atlas for floor and walls, \
         sRGB for the sphere): soft sphere shadow, darker corners, no dynamic lights",
        lightmap,
        0.01,
    ),
    Builtin::new(
        "envmap-reflect",
        "environment reflection of the procedural sky: a chrome-like sphere (left, high ior, \
         Fresnel ~0.85) and red lacquer (right, ior 1.5, reflects mostly at the rim)",
        envmap_reflect,
        0.01,
    ),
    Builtin::new(
        "envmap-refract",
        "environment refraction at ior 1.5: a glass sphere shows sky and ground grid upside down, a \
         glass cube shifts them (only the environment is refracted)",
        envmap_refract,
        0.01,
    ),
    Builtin::new(
        "uv-planar",
        "planar projector (along -Z) on a sphere and a cube without authored uvs: faces toward the \
         projector read the grid cleanly, faces along it smear into streaks",
        uv_planar,
        0.01,
    ),
    Builtin::new(
        "uv-spherical",
        "spherical projector on a lumpy blob and a cube: labels upright, cells pinch toward the poles, \
         one clean seam at the back (split vertices, no zipper)",
        uv_spherical,
        0.01,
    ),
    Builtin::new(
        "uv-cylindrical",
        "cylindrical projector on a capped cylinder and a blob: an undistorted grid on the side, \
         radial smears on the caps, the seam at the back",
        uv_cylindrical,
        0.01,
    ),
    Builtin::new(
        "uv-box",
        "box projector on a cube (one upright grid per face) and a sphere (six planar patches meeting \
         at visible seams)",
        uv_box,
        0.01,
    ),
    Builtin::new(
        "wrap-modes",
        "one asymmetric 'F' texture at uv -0.5..1.5 with Repeat, MirroredRepeat, ClampToEdge and \
         ClampToBorder, left to right, nearest filtering: copies, mirrors, smears, black border",
        wrap_modes,
        0.005,
    ),
    Builtin::new(
        "shadow-directional",
        "a sun's shadow map (orthographic, fitted to the receivers, texel-snapped, PCF 3×3): a cube, a \
         sphere and a leaning slab shadow the tiled floor and each other; shadows touch their casters, \
         no acne on the slab's grazing face",
        shadow_directional,
        0.01,
    ),
    Builtin::new(
        "shadow-spot",
        "a spot light's perspective shadow map (rotated Poisson disk): three pillars and a ball throw \
         shadows that fan outward inside the cone",
        shadow_spot,
        0.01,
    ),
    Builtin::new(
        "shadow-point",
        "a point light's cube shadow map (six faces, PCF 5×5) in a room corner: six small cubes around \
         the lamp, one per face, throw shadows onto the floor and both walls",
        shadow_point,
        0.01,
    ),
    Builtin::new(
        "shadow-alpha",
        "alpha-tested casters: a chain-link fence and a leaf cast shadows cut out hole by hole by their \
         alpha, beside a solid panel's plain shadow",
        shadow_alpha,
        0.01,
    ),
    Builtin::new(
        "shadow-cascades",
        "a colonnade under a low sun with three shadow cascades: sharp pillar shadows near the camera, \
         complete ones far away, no visible seam along the floor",
        shadow_cascades,
        0.01,
    ),
    Builtin::new(
        "parallax",
        "parallax mapping on one brick wall seen at a grazing angle, a mode per quadrant: offset (top \
         left: bricks slide but do not occlude), steep (top right: layered steps), occlusion and relief \
         (bottom: bricks hide the mortar behind them, with self-shadows)",
        parallax,
        0.01,
    ),
    Builtin::new(
        "displacement",
        "one brick wall three times, seen at a grazing angle: normal map (top), parallax occlusion \
         (middle), tessellated displacement (bottom); only displacement crenellates the silhouette",
        displacement,
        0.01,
    ),
    Builtin::new(
        "many-objects",
        "benchmark: 1,536 small objects (512 behind the camera), 4 shared meshes, 24 materials; \
         sorting and instancing collapse 1,024 visible objects into a few dozen draws",
        super::many_objects::many_objects,
        0.01,
    ),
];

/// All built-in scenes, the default first.
pub fn list() -> &'static [Builtin] {
    BUILTINS
}

/// The built-in scene called `name`, or an error listing the known ones.
pub fn find(name: &str) -> crate::Result<&'static Builtin> {
    list().iter().find(|b| b.name == name).ok_or_else(|| {
        let known: Vec<String> = list().iter().map(|b| format!("`{}`", b.name)).collect();
        let msg = format!("unknown built-in scene `{name}` (known: {}); `lamina scenes` lists them", known.join(", "));
        Error::invalid("scene", msg)
    })
}

/// Builds the built-in scene called `name`; an unknown name is an error listing the known
/// ones.
pub fn build(name: &str) -> crate::Result<Scene> {
    find(name)?.build()
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;
    use crate::scene::{AlphaMode, BumpMode, EnvironmentMode, MapKind, Material, Object, SpecularModel};

    fn all_scenes() -> Vec<Scene> {
        list().iter().map(|i| build(i.name).unwrap_or_else(|e| panic!("{}: {e}", i.name))).collect()
    }

    /// Every texture of `scene` (each material's maps, then the environment).
    fn textures(scene: &Scene) -> Vec<std::sync::Arc<crate::scene::Texture>> {
        let maps = scene.materials.iter().flat_map(|m| m.maps.iter().flatten().map(|t| t.texture.clone()));
        maps.chain(scene.environment.clone()).collect()
    }

    /// Generated or read back from the procedural-texture cache, every built-in scene gets the
    /// same textures texel for texel (so no two generator calls share a key but not their
    /// output), and a second build with the cache filled generates nothing.
    #[test]
    fn cached_procedural_textures_are_the_generated_ones() {
        use helpers::{TEST_CACHE_DIR, TEST_CACHE_HITS};
        let dir = std::env::temp_dir().join(format!("lamina-procedural-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let fresh = all_scenes();
        TEST_CACHE_DIR.with(|d| *d.borrow_mut() = Some(dir.clone()));
        let filling = all_scenes();
        TEST_CACHE_HITS.with(|c| c.set((0, 0)));
        let cached = all_scenes();
        let (hits, misses) = TEST_CACHE_HITS.with(|c| c.get());
        TEST_CACHE_DIR.with(|d| *d.borrow_mut() = None);
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(misses, 0, "a filled cache still generated {misses} textures");
        assert!(hits > 30, "only {hits} textures came from the cache");
        let fields = |t: &crate::scene::Texture| {
            let pixels = (t.rgba8.clone(), t.rgba32f.clone());
            (t.name.clone(), t.width, t.height, t.layers, t.color_space, t.mips, t.unorm16, pixels)
        };
        for ((a, b), c) in fresh.iter().zip(&filling).zip(&cached) {
            let (ta, tb, tc) = (textures(a), textures(b), textures(c));
            assert_eq!(ta.len(), tc.len(), "{}", a.name);
            for ((x, y), z) in ta.iter().zip(&tb).zip(&tc) {
                assert!(fields(x) == fields(y) && fields(x) == fields(z), "{}: texture `{}` differs", a.name, x.name);
            }
        }
    }

    #[test]
    fn showcase_is_valid_and_the_default() {
        let scene = build(DEFAULT).unwrap();
        scene.validate().unwrap();
        assert_eq!(list()[0].name, DEFAULT);
        assert_eq!(scene.objects.len(), 2);
        assert!(scene.objects.iter().all(|o| !o.mesh.tangents.is_empty()));
        assert!(scene.sky && scene.environment.as_ref().is_some_and(|e| e.is_cube()));
        let used: usize = scene.materials.iter().map(|m| m.maps.iter().flatten().count()).sum();
        assert!(used >= 7, "showcase uses most maps, got {used}");
    }

    #[test]
    fn names_are_unique_and_descriptions_one_line() {
        let names: Vec<&str> = list().iter().map(|b| b.name).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "duplicate names");
        for b in list() {
            assert!(!b.description.is_empty() && !b.description.contains('\n'), "{}", b.name);
            assert!(!b.description.contains("  "), "{}: description has a double space", b.name);
            assert!(b.golden_flip > 0.0 && b.golden_flip <= 0.02, "{}: golden threshold {}", b.name, b.golden_flip);
        }
    }

    #[test]
    fn every_listed_scene_builds_and_validates() {
        for (info, scene) in list().iter().zip(all_scenes()) {
            scene.validate().unwrap();
            assert_eq!(scene.name, info.name);
            assert!(!scene.objects.is_empty(), "{}", info.name);
        }
    }

    #[test]
    fn unknown_name_is_an_error_naming_it() {
        let message = build("nope").unwrap_err().to_string();
        assert!(message.contains("nope"), "{message}");
        assert!(message.contains("showcase"), "{message}");
    }

    /// Every object's centre is in front of the camera and on screen at 4:3; for the
    /// objects meant to be seen whole (not backdrops or the room), every vertex too.
    #[test]
    fn every_scene_frames_its_objects_at_4_3() {
        let mut cut = Vec::new();
        // many-objects puts a third of its objects behind the camera on purpose (culling);
        // shadow-cascades' colonnade runs past the camera and beyond the frame (its shadows
        // come from casters the camera does not see); specular-aa's floor runs to the horizon
        // and past both sides of the frame.
        let framed = |s: &Scene| !["many-objects", "shadow-cascades", "specular-aa"].contains(&s.name.as_str());
        for scene in all_scenes().into_iter().filter(framed) {
            let view = scene.camera.view();
            let clip = scene.camera.projection(4.0 / 3.0) * view;
            for (i, o) in scene.objects.iter().enumerate() {
                let (lo, hi) = o.mesh.bounds();
                let centre = o.transform.as_mat4().transform_point3((lo + hi) * 0.5);
                assert!(view.transform_point3(centre).z < -scene.camera.near, "{} object {i} is behind", scene.name);
                let p = clip.project_point3(centre);
                assert!(p.x.abs() < 1.0 && p.y.abs() < 1.0, "{} object {i} centre at {p}", scene.name);
                let backdrop = (hi - lo).max_element() > 4.5;
                if scene.name != "lightmap" && !backdrop {
                    let ndc = o
                        .mesh
                        .positions
                        .iter()
                        .map(|v| clip.project_point3(o.transform.as_mat4().transform_point3(*v)));
                    let extent = ndc.fold(Vec2::ZERO, |e, p| e.max(p.truncate().abs()));
                    if extent.max_element() > 0.98 {
                        cut.push(format!("{} `{}` reaches {extent}", scene.name, o.mesh.name));
                    }
                }
            }
        }
        assert!(cut.is_empty(), "cut off at the frame edge: {cut:#?}");
    }

    #[test]
    fn textures_stay_modest() {
        for scene in all_scenes() {
            for m in &scene.materials {
                for map in m.maps.iter().flatten() {
                    let t = &map.texture;
                    assert!(
                        t.width * t.height <= 512 * 512,
                        "{}: `{}` is {}x{}",
                        scene.name,
                        t.name,
                        t.width,
                        t.height
                    );
                    assert!(t.width <= 512 && t.height <= 512, "{}: `{}`", scene.name, t.name);
                }
            }
            if let Some(env) = &scene.environment {
                assert!(env.is_cube() && env.width <= 256, "{}: environment {}", scene.name, env.width);
            }
        }
    }

    fn materials_of(name: &str) -> Vec<Material> {
        build(name).unwrap().materials
    }

    #[test]
    fn each_scene_exercises_its_technique() {
        let has = |name: &str, kind: MapKind| materials_of(name).iter().any(|m| m.map(kind).is_some());
        assert!(has("diffuse", MapKind::Diffuse));
        assert!(has("emission", MapKind::Emission));
        assert!(
            materials_of("emission")
                .iter()
                .all(|m| m.emission_color == Vec3::ONE && m.diffuse_color.max_element() < 0.2)
        );
        assert!(has("specular", MapKind::Specular));
        let models: Vec<SpecularModel> = materials_of("specular").iter().map(|m| m.specular_model).collect();
        assert!(models.contains(&SpecularModel::Phong) && models.contains(&SpecularModel::BlinnPhong));
        assert!(has("gloss", MapKind::Gloss));
        assert!(has("normal-tangent", MapKind::Normal));
        assert!(has("normal-object", MapKind::ObjectNormal) && has("normal-object", MapKind::Normal));
        let bump = materials_of("bump");
        assert!(bump.iter().all(|m| m.map(MapKind::Bump).is_some()));
        assert!(bump.iter().any(|m| m.bump_mode == BumpMode::TexelDifferences));
        assert!(bump.iter().any(|m| m.bump_mode == BumpMode::SurfaceGradient));
        let mask = materials_of("alpha-mask");
        assert!(mask.iter().any(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. }) && m.map(MapKind::Alpha).is_some()));
        assert!(mask.iter().filter(|m| matches!(m.alpha_mode, AlphaMode::Mask { .. })).all(|m| m.double_sided));
        let blend = build("alpha-blend").unwrap();
        let panes: Vec<&Object> =
            blend.objects.iter().filter(|o| blend.materials[o.material].alpha_mode == AlphaMode::Blend).collect();
        assert_eq!(panes.len(), 3);
        assert!(blend.objects.iter().any(|o| blend.materials[o.material].alpha_mode == AlphaMode::Opaque));
        let reflect = build("envmap-reflect").unwrap();
        assert!(reflect.sky && reflect.environment.is_some());
        assert!(reflect.materials.iter().any(|m| matches!(m.environment, Some(EnvironmentMode::Reflect { .. }))));
        let refract = build("envmap-refract").unwrap();
        assert!(
            refract.sky
                && refract.materials.iter().all(|m| matches!(m.environment, Some(EnvironmentMode::Refract { .. })))
        );
        assert!(refract.materials.iter().all(|m| (m.ior - 1.5).abs() < 0.1));
    }
}
