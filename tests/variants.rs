//! Skipping what a scene doesn't need: variants, vertex streams, passes, draws — read from
//! the stats, as a benchmark or a test suite would — and the uber-shader as the check that
//! specialisation changes speed, not pictures.

mod common;

use lamina::scene::{MapKind, builtin};
use lamina::{DrawOptions, RenderOptions, Shading};

#[test]
fn a_scene_without_normal_maps_uses_no_normal_variant_and_uploads_no_tangents() {
    let Some(mut r) = common::renderer("no_normals") else { return };
    let mut scene = builtin::build("diffuse").unwrap();
    assert!(scene.materials.iter().all(|m| !m.needs_tangents()), "the diffuse scene needs no tangents");
    let f = common::render_checked(&mut r, &scene, 160, 120);
    assert!(f.stats.variants.iter().all(|v| !v.contains("+normal")), "{:?}", f.stats.variants);
    assert!(f.stats.vertex_streams.iter().all(|s| !s.starts_with("tangent")), "{:?}", f.stats.vertex_streams);
    assert_eq!(f.stats.passes, vec!["main"], "no sky pass without an environment");
    // The same scene with a normal map on one material gains exactly that stream and variant.
    let n = lamina::scene::procedural::normal_map_from_height("n", &[0.0, 1.0, 1.0, 0.0], 2, 2, 1.0).unwrap();
    scene.materials[0] = scene.materials[0].clone().with_map(MapKind::Normal, std::sync::Arc::new(n));
    for o in &mut scene.objects {
        o.mesh = std::sync::Arc::new((*o.mesh).clone().with_tangents().unwrap());
    }
    let g = common::render_checked(&mut r, &scene, 160, 120);
    assert!(g.stats.variants.iter().any(|v| v.contains("+normal")), "{:?}", g.stats.variants);
    assert!(g.stats.vertex_streams.iter().any(|s| s.starts_with("tangent")), "{:?}", g.stats.vertex_streams);
}

#[test]
fn the_sky_pass_runs_only_when_the_scene_has_a_visible_environment() {
    let Some(mut r) = common::renderer("sky_pass") else { return };
    let mut scene = builtin::build("envmap-reflect").unwrap();
    let f = common::render_checked(&mut r, &scene, 128, 96);
    assert_eq!(f.stats.passes, vec!["main", "sky"]);
    scene.sky = false;
    let g = common::render_checked(&mut r, &scene, 128, 96);
    assert_eq!(g.stats.passes, vec!["main"]);
}

#[test]
fn specialised_and_uber_renders_of_every_builtin_scene_agree() {
    let Some(mut r) = common::renderer("uber") else { return };
    for info in builtin::list() {
        let scene = builtin::build(info.name).unwrap();
        let (w, h) = (160, 120);
        let spec = r.render_offscreen(&scene, &RenderOptions::new(w, h)).unwrap();
        let uber = r.render_offscreen(&scene, &RenderOptions::new(w, h).shading(Shading::Uber)).unwrap();
        common::assert_clean(&r);
        let c = lamina::metrics::compare(&spec.rgba8, &uber.rgba8, w, h).unwrap();
        assert!(c.flip_mean <= 0.001, "{}: specialised vs uber {c:?}", info.name);
        assert!(uber.stats.variants.iter().all(|v| v.starts_with("uber")), "{:?}", uber.stats.variants);
    }
}

#[test]
fn lights_reach_the_fragment_shader_as_flat_varyings_only_for_materials_on_few_triangles() {
    // On a CPU device a material drawn with few triangles reads the ambient light and the
    // lights from flat varyings (llvmpipe reads a fragment shader's uniforms lane by lane);
    // one drawn with many reads them as uniforms. Both must render the same picture: the
    // scene with a big sphere of each material added behind the camera (culled, but still the
    // material's triangles) crosses the limit, and what is visible must not change. Every
    // light type, with and without a directional light (which carries the ambient light), and
    // every kind of shadow map (the sun's cascades, a cube, a spot light's layer).
    use glam::{DVec3, Vec3};
    use lamina::scene::Light;
    let Some(mut r) = common::renderer("flat_lights") else { return };
    if !r.device_info().is_cpu() {
        return;
    }
    let base = builtin::build("showcase").unwrap();
    let point = Light::Point {
        position: base.camera.eye + DVec3::new(1.5, 1.0, 0.0),
        diffuse: Vec3::new(0.5, 0.3, 0.1),
        specular: Vec3::new(0.2, 0.4, 0.6),
        attenuation: Vec3::new(1.0, 0.1, 0.02),
        shadow: None,
    };
    let spot = Light::Spot {
        position: base.camera.eye + DVec3::new(-1.0, 0.5, 0.0),
        direction: (base.camera.target - base.camera.eye).as_vec3(),
        diffuse: Vec3::new(0.2, 0.6, 0.3),
        specular: Vec3::new(0.7, 0.2, 0.5),
        attenuation: Vec3::new(1.0, 0.05, 0.01),
        inner: 0.2,
        outer: 0.35,
        shadow: None,
    };
    let big = std::sync::Arc::new(lamina::scene::shapes::uv_sphere("big", 0.1, 128, 72).with_tangents().unwrap());
    assert!(big.triangle_count() > 16_384);
    let (w, h) = (160, 120);
    for with_directional in [true, false] {
        let mut scene = base.clone();
        // Colours that tell every slot and channel apart: a swap or a lost channel shows.
        scene.ambient_light = Vec3::new(0.25, 0.1, 0.05);
        for light in &mut scene.lights {
            if let Light::Directional { diffuse, specular, .. } = light {
                (*diffuse, *specular) = (Vec3::new(0.9, 0.7, 0.4), Vec3::new(0.3, 0.6, 1.0));
            }
        }
        let shadow = lamina::scene::Shadow { size: 512, ..Default::default() };
        if with_directional {
            // The sun's map in two cascades (flat: 3 + 3 + 5 light slots and 1 + 11 shadow
            // slots, all 23) and the point light's cube (uniforms).
            let sun = scene.lights[0].with_shadow(Some(lamina::scene::Shadow { cascades: 2, ..shadow }));
            scene.lights = vec![sun, point.with_shadow(Some(shadow)), spot];
        } else {
            // The sun goes; the point light casts a cube and the spot light a layer instead.
            scene.lights = vec![point.with_shadow(Some(shadow)), spot.with_shadow(Some(shadow))];
        }
        let mut crowded = scene.clone();
        let behind = scene.camera.eye + (scene.camera.eye - scene.camera.target) * 2.0;
        for material in 0..scene.materials.len() {
            let transform = glam::DMat4::from_translation(behind);
            crowded.objects.push(lamina::scene::Object {
                mesh: big.clone(),
                material,
                transform,
                ..scene.objects[0].clone()
            });
        }
        let few = common::render_checked(&mut r, &scene, w, h);
        let many = common::render_checked(&mut r, &crowded, w, h);
        assert!(few.stats.variants.iter().all(|v| v.contains("+flat-lights")), "{:?}", few.stats.variants);
        // A cascaded map's uniforms come flat too, the others' do not.
        let flat_shadows = few.stats.variants.iter().any(|v| v.contains("+flat-shadows"));
        assert_eq!(flat_shadows, with_directional, "{:?}", few.stats.variants);
        assert!(many.stats.variants.iter().all(|v| !v.contains("flat")), "{:?}", many.stats.variants);
        assert!(many.stats.objects_culled > 0, "the spheres are behind the camera");
        let c = lamina::metrics::compare(&few.rgba8, &many.rgba8, w, h).unwrap();
        assert!(c.max_abs_error <= 1, "directional {with_directional}: flat varyings vs uniforms: {c:?}");
    }
}

#[test]
fn the_lecture_shader_and_the_general_path_render_the_lecture_scene_alike() {
    let Some(mut r) = common::renderer("lecture") else { return };
    let scene = builtin::build("lecture").unwrap();
    let (w, h) = (320, 240);
    let general = r.render_offscreen(&scene, &RenderOptions::new(w, h)).unwrap();
    let lecture = r
        .render_offscreen(&scene, &RenderOptions::new(w, h).shading(Shading::Lecture))
        .unwrap_or_else(|e| panic!("the lecture shader must render its own scene: {e}"));
    assert!(lecture.stats.variants.iter().all(|v| v.starts_with("lecture")), "{:?}", lecture.stats.variants);
    assert!(lecture.stats.variants.iter().any(|v| v.contains("+normal")), "{:?}", lecture.stats.variants);
    let c = lamina::metrics::compare(&general.rgba8, &lecture.rgba8, w, h).unwrap();
    assert!(c.flip_mean < 0.01, "lecture vs general: {c:?}");
    // ... and the normal map matters: without it the image is far from both.
    let mut flat = scene.clone();
    flat.materials.iter_mut().for_each(|m| m.set_map(lamina::scene::MapKind::Normal, None));
    let no_map = r.render_offscreen(&flat, &RenderOptions::new(w, h).shading(Shading::Lecture)).unwrap();
    let d = lamina::metrics::compare(&lecture.rgba8, &no_map.rgba8, w, h).unwrap();
    assert!(d.flip_mean > 5.0 * c.flip_mean.max(0.002), "normal map on vs off: {d:?} (paths: {c:?})");
    common::assert_clean(&r);
}

#[test]
fn the_lecture_shader_refuses_only_what_is_drawn() {
    let Some(mut r) = common::renderer("lecture_refusal") else { return };
    // A scene with a feature the lecture never had is refused with a reason, not drawn wrong.
    let env = builtin::build("envmap-reflect").unwrap();
    let err = r.render_offscreen(&env, &RenderOptions::new(64, 48).shading(Shading::Lecture)).unwrap_err();
    assert!(err.to_string().contains("lecture shader"), "{err}");
    // A material nothing draws does not count.
    let mut scene = builtin::build("lecture").unwrap();
    scene.materials.push(lamina::scene::Material {
        alpha_mode: lamina::scene::AlphaMode::Blend,
        ..lamina::scene::Material::named("unused, blended")
    });
    r.render_offscreen(&scene, &RenderOptions::new(64, 48).shading(Shading::Lecture)).unwrap();
    common::assert_clean(&r);
}

#[test]
fn sorting_and_instancing_collapse_many_objects_into_few_draws_and_cull_the_hidden() {
    let Some(mut r) = common::renderer("many") else { return };
    let scene = lamina::scene::many_objects::many_objects().unwrap();
    let on = r.render_offscreen(&scene, &RenderOptions::new(128, 96)).unwrap();
    let off = r
        .render_offscreen(
            &scene,
            &RenderOptions::new(128, 96).draw(DrawOptions { sort: false, instancing: false, ..DrawOptions::default() }),
        )
        .unwrap();
    common::assert_clean(&r);
    assert!(scene.objects.len() >= 1000);
    assert_eq!(on.stats.objects_culled, 512, "the objects behind the camera are culled");
    assert_eq!(on.stats.objects_drawn, off.stats.objects_drawn);
    assert_eq!(off.stats.draws, off.stats.objects_drawn, "unsorted, uninstanced: one draw per object");
    assert!(on.stats.draws * 10 < off.stats.draws, "instanced draws {} vs {}", on.stats.draws, off.stats.draws);
    // Same picture either way (opaque scene: order cannot change it).
    let c = lamina::metrics::compare(&on.rgba8, &off.rgba8, 128, 96).unwrap();
    assert!(c.flip_mean < 1e-4, "{c:?}");
}
