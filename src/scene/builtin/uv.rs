//! Teaching scenes for texture coordinates: the four projector scenes (`uv-planar`,
//! `uv-spherical`, `uv-cylindrical`, `uv-box`), which give meshes without authored uvs a
//! uv grid, and `wrap-modes`, one texture read outside [0, 1] through each wrap mode.

use glam::{Mat4, Vec2, Vec3};

use super::helpers::{add_material, add_object, base_scene, camera, generated_call, sun, tilt, translate};
use super::meshes::{blob, cylinder, without_uvs};
use crate::scene::projector::Projector;
use crate::scene::{Filter, MapKind, Material, Mesh, Scene, TextureMap, UvTransform, Wrap, shapes};

/// Planar projection along −Z, one grid tile over a 2.2 × 2.2 square in object space: a sphere
/// (left) and a tilted cube (right). The cube's side faces fall inside grid cells (not on
/// the grid's border line), so their streaks show the cells' colours.
pub(super) fn uv_planar() -> crate::Result<Scene> {
    let p = Projector::Planar { origin: Vec3::new(-1.1, 1.1, 0.0), u_axis: Vec3::X * 2.2, v_axis: Vec3::NEG_Y * 2.2 };
    let (sphere, cube) = (p, p);
    projected_pair(
        "uv-planar",
        Vec3::new(0.0, 0.6, 6.0),
        [
            (sphere.apply(&without_uvs(shapes::uv_sphere("planar sphere", 1.0, 64, 32)))?, Vec3::new(-1.4, 0.0, 0.0)),
            (cube.apply(&without_uvs(shapes::cube("planar cube", 1.5)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Spherical projection about +Y on a lumpy blob (left) and a tilted cube (right), seen a
/// little from above so the top pole shows.
pub(super) fn uv_spherical() -> crate::Result<Scene> {
    let p = Projector::Spherical { center: Vec3::ZERO, axis: Vec3::Y };
    projected_pair(
        "uv-spherical",
        Vec3::new(0.0, 1.6, 5.6),
        [
            (p.apply(&without_uvs(blob("spherical blob")))?, Vec3::new(-1.4, 0.0, 0.0)),
            (p.apply(&without_uvs(shapes::cube("spherical cube", 1.5)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Cylindrical projection about the Y axis on a capped cylinder (left) and a lumpy blob
/// (right), seen from above so the caps show. The projector's axis reaches a little past
/// the 3-unit column, so the caps (all at one height, one v) smear a row of coloured cells
/// rather than the grid's border line.
pub(super) fn uv_cylindrical() -> crate::Result<Scene> {
    let column = Projector::Cylindrical { a_b: Vec3::new(0.0, -1.6, 0.0), a_t: Vec3::new(0.0, 1.6, 0.0) };
    let lump = Projector::Cylindrical { a_b: Vec3::new(0.0, -1.0, 0.0), a_t: Vec3::new(0.0, 1.0, 0.0) };
    projected_pair(
        "uv-cylindrical",
        Vec3::new(0.0, 1.8, 6.0),
        [
            (column.apply(&without_uvs(cylinder("cylindrical column", 0.6, 3.0, 64, 6)))?, Vec3::new(-1.3, 0.0, 0.0)),
            (lump.apply(&without_uvs(blob("cylindrical blob")))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Box projection on a cube (left, one tile per face) and a sphere (right).
pub(super) fn uv_box() -> crate::Result<Scene> {
    let cube = Projector::Box { center: Vec3::ZERO, size: 1.8 };
    let sphere = Projector::Box { center: Vec3::ZERO, size: 2.0 };
    projected_pair(
        "uv-box",
        Vec3::new(0.0, 1.5, 5.8),
        [
            (cube.apply(&without_uvs(shapes::cube("box cube", 1.8)))?, Vec3::new(-1.4, 0.0, 0.0)),
            (sphere.apply(&without_uvs(shapes::uv_sphere("box sphere", 1.0, 64, 32)))?, Vec3::new(1.4, 0.0, 0.0)),
        ],
    )
}

/// Two projector-mapped meshes with the uv grid, each turned by the same rotation (the
/// projection is in object space, so it turns with them) and lit from the upper left.
fn projected_pair(name: &str, eye: Vec3, meshes: [(Mesh, Vec3); 2]) -> crate::Result<Scene> {
    let mut scene = base_scene(name, camera(eye, Vec3::ZERO));
    scene.lights.push(sun(Vec3::new(0.45, -0.5, -0.74), Vec3::splat(0.85)));
    scene.ambient_light = Vec3::splat(0.2);
    let grid = add_material(
        &mut scene,
        Material { diffuse_color: Vec3::ONE, ..Material::named("uv grid") }
            .with_map(MapKind::Diffuse, generated_call!(uv_grid(512))?),
    );
    for (mesh, at) in meshes {
        add_object(&mut scene, mesh, grid, Mat4::from_translation(at) * tilt(30.0, 15.0));
    }
    Ok(scene)
}

/// The four wrap modes side by side, each quad showing uv −0.5..1.5 of one asymmetric 16²
/// texture with nearest filtering, each labelled below; a headlight plus ambient adding to
/// 1 shows the texels' own colours.
pub(super) fn wrap_modes() -> crate::Result<Scene> {
    let mut scene = base_scene("wrap-modes", camera(Vec3::new(0.0, 0.0, 7.0), Vec3::new(0.0, -0.1, 0.0)));
    scene.lights.push(sun(Vec3::NEG_Z, Vec3::splat(0.8)));
    scene.ambient_light = Vec3::splat(0.2);
    let image = generated_call!(wrap_test(16))?;
    let widen = UvTransform { scale: Vec2::splat(2.0), offset: Vec2::splat(-0.5), rotation: 0.0 };
    let modes = [
        (Wrap::Repeat, &["PLAIN", "REPEAT"][..]),
        (Wrap::MirroredRepeat, &["MIRRORED", "REPEAT"][..]),
        (Wrap::ClampToEdge, &["CLAMP TO", "EDGE"][..]),
        (Wrap::ClampToBorder, &["CLAMP TO", "BORDER"][..]),
    ];
    for (i, (wrap, label)) in modes.into_iter().enumerate() {
        let x = -2.7 + 1.8 * i as f32;
        let mut m = Material::named(format!("{wrap:?}"));
        m.diffuse_color = Vec3::ONE;
        m.set_map(
            MapKind::Diffuse,
            Some(TextureMap::new(image.clone()).wrap(wrap).filter(Filter::Nearest).transform(widen)),
        );
        let quad = add_material(&mut scene, m);
        add_object(
            &mut scene,
            shapes::quad(&format!("{wrap:?} quad"), 1.7, 1.7, Vec2::ONE),
            quad,
            translate(x, 0.25, 0.0),
        );
        let text = generated_call!(text_label(
            &format!("{wrap:?} label"),
            256,
            64,
            label,
            Vec3::splat(0.95),
            Vec3::splat(0.12)
        ))?;
        let tag = add_material(
            &mut scene,
            Material { diffuse_color: Vec3::ONE, ..Material::named(format!("{wrap:?} label")) }
                .with_map(MapKind::Diffuse, text),
        );
        add_object(
            &mut scene,
            shapes::quad(&format!("{wrap:?} label"), 1.7, 0.425, Vec2::ONE),
            tag,
            translate(x, -1.0, 0.0),
        );
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use crate::scene::builtin::build;
    use crate::scene::{Filter, MapKind, TextureMap, Wrap};

    #[test]
    fn wrap_modes_shows_each_mode_over_minus_half_to_one_and_a_half() {
        let scene = build("wrap-modes").unwrap();
        let quads: Vec<&TextureMap> = scene
            .materials
            .iter()
            .filter_map(|m| m.map(MapKind::Diffuse))
            .filter(|m| m.filter == Filter::Nearest)
            .collect();
        let wraps: Vec<Wrap> = quads.iter().map(|m| m.wrap).collect();
        assert_eq!(wraps, [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder]);
        for m in quads {
            assert_eq!(m.transform.apply(Vec2::ZERO), Vec2::splat(-0.5));
            assert_eq!(m.transform.apply(Vec2::ONE), Vec2::splat(1.5));
        }
    }

    #[test]
    fn projector_scenes_have_real_uvs() {
        for name in ["uv-planar", "uv-spherical", "uv-cylindrical", "uv-box"] {
            let scene = build(name).unwrap();
            for o in &scene.objects {
                let spread = o.mesh.uvs.iter().fold((Vec2::MAX, Vec2::MIN), |(lo, hi), uv| (lo.min(*uv), hi.max(*uv)));
                assert!((spread.1 - spread.0).min_element() > 0.3, "{name}: `{}` uvs span {spread:?}", o.mesh.name);
            }
        }
    }
}
