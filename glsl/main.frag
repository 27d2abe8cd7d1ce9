#version 450
#extension GL_EXT_control_flow_attributes : require
// lamina's general fragment shader: the shading equation of docs/ARCHITECTURE.md,
//     I = k_e + sum_i g_i v_i [ L_d k_d max(0, n·l_i) + L_s k_s spec(n, l_i, v)^alpha ] + k_a L_a + k_d L_map
// (g_i attenuation and spot cone, v_i shadow visibility (shadow.glsl), L_map the light map's
// baked light)
// with every map optional (HAS_* defines of the variant, or run-time flags in the uber-shader),
// then environment reflection / refraction and the alpha mode.

#include "bindings.glsl"
#include "uv.glsl"
#include "normal_mapping.glsl"
#include "bump_mapping.glsl"
#include "lighting.glsl"
#include "environment.glsl"

// The ambient light and light i: uniforms, or flat varyings (their slots: bindings.glsl).
#if FLAT_LIGHTS
layout(location = FLAT_LIGHTS_LOCATION) flat in vec4 v_flat[FLAT_SLOTS];
#if NUM_DIRECTIONAL > 0
#define AMBIENT_LIGHT vec3(v_flat[0].w, v_flat[1].w, v_flat[2].w)
#else
#define AMBIENT_LIGHT v_flat[FLAT_AMBIENT_SLOT].xyz
#endif
// i is a constant at every call (the light loops are unrolled), so each branch but one folds
// away and every slot index is a constant.
Light scene_light(int i) {
    if (i < NUM_DIRECTIONAL) {
        int s = 3 * i;
        return Light(vec4(0.0), vec4(v_flat[s].xyz, 0.0), vec4(v_flat[s + 1].xyz, 0.0),
                     vec4(v_flat[s + 2].xyz, 0.0), vec4(0.0), vec4(0.0));
    }
    bool spot = i >= NUM_DIRECTIONAL + NUM_POINT;
    int s = spot ? FLAT_SPOT_SLOT + 5 * (i - NUM_DIRECTIONAL - NUM_POINT) : FLAT_POINT_SLOT + 3 * (i - NUM_DIRECTIONAL);
    vec4 attenuation = vec4(v_flat[s].w, v_flat[s + 1].w, v_flat[s + 2].w, 0.0);
    vec4 direction = spot ? vec4(v_flat[s + 3].xyz, 0.0) : vec4(0.0);
    vec4 cone = spot ? vec4(v_flat[s + 3].w, v_flat[s + 4].x, 0.0, 0.0) : vec4(1.0, 1.0, 0.0, 0.0);
    return Light(vec4(v_flat[s].xyz, 1.0), direction, vec4(v_flat[s + 1].xyz, 0.0), vec4(v_flat[s + 2].xyz, 0.0),
                 attenuation, cone);
}
#define SCENE_LIGHT(i) scene_light(i)
#else
#define AMBIENT_LIGHT frame.ambient_light.rgb
#define SCENE_LIGHT(i) frame.lights[i]
#endif
#if FLAT_SHADOWS
#define VIEW_FORWARD v_flat[FLAT_VIEW_FORWARD_SLOT].xyz
#else
#define VIEW_FORWARD frame.view_forward.xyz
#endif

#if HAS_SHADOWS
#include "shadow.glsl"
#endif

// The colour factors k_d, k_a, k_s: the material's, or the constant 1 when the variant knows
// the factor is 1 (so the shader reads no uniform for it).
#if UNIT_FACTORS & 1
#define DIFFUSE_FACTOR vec3(1.0)
#else
#define DIFFUSE_FACTOR material.diffuse_color.rgb
#endif
#if UNIT_FACTORS & 2
#define SPECULAR_FACTOR vec3(1.0)
#else
#define SPECULAR_FACTOR material.specular_color.rgb
#endif
#if UNIT_FACTORS & 4
#define AMBIENT_FACTOR vec3(1.0)
#else
#define AMBIENT_FACTOR material.ambient_color.rgb
#endif

// The interpolated inputs (in_*), and the values at the sample this invocation shades (v_*,
// set by at_sample(): the same, unless the pipeline shades every sample; bindings.glsl).
layout(location = 0) in vec3 in_world;
layout(location = 0, component = 3) in float in_uv_s;   // the uv shares the position's and the
layout(location = 1) in vec3 in_normal;                 // normal's slots (main.vert)
layout(location = 1, component = 3) in float in_uv_t;
vec3 v_world;
vec3 v_normal;
vec2 v_uv;
#if HAS_TANGENTS
layout(location = 3) in vec4 in_tangent;
vec4 v_tangent;
#endif
#if HAS_UV1
layout(location = 4) in vec2 in_uv1;
vec2 v_uv1;
#endif

void at_sample() {
    v_world = AT_SAMPLE(in_world);
    v_normal = AT_SAMPLE(in_normal);
    v_uv = AT_SAMPLE(vec2(in_uv_s, in_uv_t));
#if HAS_TANGENTS
    v_tangent = AT_SAMPLE(in_tangent);
#endif
#if HAS_UV1
    v_uv1 = AT_SAMPLE(in_uv1);
#endif
}
#if HAS_OBJECT_NORMAL_MAP
layout(location = 5) flat in mat3 v_normal_matrix;
#endif
#if HAS_SHADOWS
layout(location = 8) flat in float v_receives_shadows;   // 1: the object receives shadows
#endif

#include "output.glsl"

#include "surface.glsl"

// Parallax mapping needs the height map and the tangent frame; PARALLAX_MODE says whether
// this material uses it (a constant, or the uber-shader's per-material flag).
#define PARALLAX_ON (HAS_BUMP_MAP && HAS_TANGENTS)
#if PARALLAX_ON
#include "parallax.glsl"
#endif

// The spread sigma of the normals the normal map's filtered texel averages (its alpha holds
// 1 - sigma, made with the mip chain: scene::mipmap), for specular anti-aliasing; 0 without.
float normal_spread = 0.0;

// The shading normal: geometric, then the tangent-space or the object-space map (validation
// allows one of the two), then the bump map as detail on top (MTL files often carry both
// `norm` and `bump`); all in the front face's frame.
vec3 shading_normal(vec3 n) {
#if HAS_NORMAL_MAP
    if (enabled(MAP_NORMAL)) {
        // MikkTSpace exactly, as the bakers assume: the interpolated N and T are used as they
        // are (not normalised, no Gram-Schmidt), B = w cross(N, T), and only the result is
        // normalised. That makes decoding the exact inverse of baking.
        vec3 N = v_normal;
        vec3 t = v_tangent.xyz;
        vec3 b = bitangent(N, t, v_tangent.w);
        vec4 texel = MAP_AT(normal_map, MAP_NORMAL);
        normal_spread = 1.0 - texel.a;
        n = tangent_to_world(decode_normal_map(texel.rgb, NORMAL_GREEN_DOWN, NORMAL_ENCODING), t, b, N);
    }
#endif
#if HAS_OBJECT_NORMAL_MAP
    if (enabled(MAP_OBJECT_NORMAL)) {
        vec4 texel = MAP_AT(object_normal_map, MAP_OBJECT_NORMAL);
        normal_spread = 1.0 - texel.a;
        vec3 n_obj = decode_normal(texel.rgb);
        n = safe_normalize(v_normal_matrix * n_obj, n);   // a texel with no direction keeps n
    }
#endif
#if HAS_BUMP_MAP
    // With parallax (or displacement) and a normal map, the height map only moves the lookup
    // (the surface): the normal map alone gives the normal (no relief twice). Without a normal
    // map it gives both.
    bool height_for_parallax_only =
        (PARALLAX_MODE != PARALLAX_NONE || HAS_DISPLACEMENT == 1) && HAS_NORMAL_MAP == 1 && enabled(MAP_NORMAL);
    if (enabled(MAP_BUMP) && !height_for_parallax_only) {
        float k = material.params.x;
        if (BUMP_MODE == BUMP_SURFACE_GRADIENT) {
            n = bump_surface_gradient(bump_map, uv_for(MAP_BUMP), k, v_world, n);
        }
#if HAS_TANGENTS
        if (BUMP_MODE == BUMP_TEXEL) {
            vec3 t = safe_normalize(v_tangent.xyz, vec3(0.0));
            vec3 b = bitangent(n, t, v_tangent.w);
            n = tangent_to_world(bump_texel_differences(bump_map, uv_for(MAP_BUMP), k), t, b, n);
        }
#endif
    }
#endif
    return n;
}

// v_i, the visibility of light slot i: its shadow map's, for objects that receive shadows.
#if HAS_SHADOWS
#define VISIBILITY(i) (v_receives_shadows > 0.5 ? shadow_visibility(i, v_world, n_geom, view_depth) : 1.0)
#else
#define VISIBILITY(i) 1.0
#endif

vec3 specular_term(vec3 n, vec3 l, vec3 v, vec3 ks, float alpha, vec3 Ls) {
    if (HAS_SPECULAR == 0) {
        // A matte material (k_s = 0, no specular map): nothing to compute.
        return vec3(0.0);
    }
    if (SPECULAR_MODEL == SPECULAR_PHONG) {
        return phong_specular(n, l, v, ks, alpha, Ls);
    }
    return blinn_phong_specular(n, l, v, ks, alpha, Ls);
}

void main() {
    at_sample();
    // The interpolated normal; where it vanishes (opposite vertex normals meeting), facing the
    // eye (v_world is world-aligned with the eye at the origin).
    vec3 n = safe_normalize(v_normal, normalize(-v_world));
    surface_uv0 = v_uv;
    bool clipped = false;      // parallax left the uv square [0, 1]^2 (PARALLAX_CLIP)
    float parallax_d = 0.0;    // the hit's depth below the surface, uv units
    float shadow_d = 0.0;      // where the self-shadow's rays leave: the height field at the hit
#if PARALLAX_ON
    // Parallax: move the base uv to where the view ray meets the height field. Derivatives
    // and the frame are taken here, in uniform control flow.
    vec3 p_n = n;   // the frame's normal: n itself is perturbed by the normal map later
    vec3 p_t = safe_normalize(v_tangent.xyz, vec3(0.0));   // none: no sideways shift
    vec3 p_b = bitangent(p_n, p_t, v_tangent.w);
    vec2 p_dx = dFdx(parallax_map_uv(v_uv)) * SAMPLE_FOOTPRINT;   // bindings.glsl
    vec2 p_dy = dFdy(parallax_map_uv(v_uv)) * SAMPLE_FOOTPRINT;
    bool parallax = PARALLAX_MODE != PARALLAX_NONE && enabled(MAP_BUMP) && gl_FrontFacing;
    if (parallax) {
        vec3 to_eye = normalize(-v_world);
        vec3 v_ts = vec3(dot(to_eye, p_t), dot(to_eye, p_b), dot(to_eye, p_n));
        vec3 hit = parallax_hit(v_uv, v_ts, PARALLAX_MODE, material.parallax, p_dx, p_dy);
        surface_uv0 = hit.xy;
        parallax_d = hit.z;
        // The self-shadow's rays leave from the height field at the hit's uv, not from the
        // mode's depth: steep parallax stops up to a layer below the surface, and a ray
        // starting inside the field would shadow the bricks' own faces (acne).
        if (PARALLAX_SHADOW) {
            shadow_d = parallax_depth(surface_uv0, p_dx, p_dy);
        }
        clipped = PARALLAX_CLIP && (any(lessThan(hit.xy, vec2(0.0))) || any(greaterThan(hit.xy, vec2(1.0))));
    }
#define PARALLAX_LIGHT(l) (parallax && PARALLAX_SHADOW \
    ? parallax_self_shadow(surface_uv0, shadow_d, vec3(dot(l, p_t), dot(l, p_b), dot(l, p_n)), material.parallax, p_dx, p_dy) : 1.0)
#else
#define PARALLAX_LIGHT(l) 1.0
#endif
#if HAS_SHADOWS
    // Taken here, in uniform control flow: the triangle's own plane (the shadow lookups'
    // normal offset and receiver plane), facing the side the interpolated normal is on.
    vec3 n_geom = safe_normalize(cross(dFdx(v_world), dFdy(v_world)), n);
    n_geom = dot(n_geom, v_normal) < 0.0 ? -n_geom : n_geom;
    float view_depth = dot(v_world, VIEW_FORWARD);
#endif

    // Opacity: factor x diffuse alpha x alpha map; the mask mode discards below the cutoff.
    vec3 albedo;
    float opacity = surface_opacity(albedo);
    // The alpha test is decided here but carried out last: derivatives (implicit mip selection,
    // the surface-gradient bump) need every pixel of a 2x2 quad alive until they are taken.
#if ALPHA_TO_COVERAGE
    // Multisampled target: the test becomes coverage. The opacity's distance to the cutoff
    // in pixels (over its screen-space derivative), a one-pixel ramp centred on the cutoff,
    // is the fraction of the pixel's samples the fragment covers, so the mask's edge is
    // antialiased like a silhouette instead of a staircase. The hardware turns alpha into a
    // sample mask (alpha-to-one then stores 1).
    float opacity_width = fwidth(opacity);
    float coverage = ALPHA_MODE == ALPHA_MASK
        ? clamp((opacity - material.emission_color.a) / max(opacity_width, 1e-4) + 0.5, 0.0, 1.0)
        : 1.0;
    bool masked_out = clipped;
#else
    float coverage = 1.0;
    bool masked_out = (ALPHA_MODE == ALPHA_MASK && opacity < material.emission_color.a) || clipped;
#endif

    n = shading_normal(n);
#if DOUBLE_SIDED
    if (!gl_FrontFacing) {
        // Double-sided back faces: the whole perturbed frame flips (as in glTF), so they are
        // lit as front faces with the same relief. (Single-sided pipelines cull back faces.)
        n = -n;
    }
#endif
    vec3 v = normalize(-v_world);   // v_world is eye space: the eye is the origin

    vec3 kd = DIFFUSE_FACTOR * albedo;
    vec3 ka = AMBIENT_FACTOR * albedo;
#if HAS_AMBIENT_MAP
    if (enabled(MAP_AMBIENT)) {
        ka = AMBIENT_FACTOR * MAP_AT(ambient_map, MAP_AMBIENT).rgb;
    }
#endif
    vec3 ks = SPECULAR_FACTOR;
    float alpha = material.specular_color.a;
#if SPECULAR_IN_DIFFUSE_ALPHA
    ks *= packed_diffuse_alpha;
#elif HAS_SPECULAR_MAP
    if (enabled(MAP_SPECULAR)) {
        vec4 texel = MAP_AT(specular_map, MAP_SPECULAR);
        ks *= texel.rgb;
#if GLOSS_IN_ALPHA == 2
        alpha = gloss_to_exponent(texel.a);   // the gloss map rides in its alpha
#endif
    }
#endif
#if GLOSS_IN_ALPHA == 1
    alpha = gloss_to_exponent(packed_diffuse_alpha);
#elif HAS_GLOSS_MAP
    if (enabled(MAP_GLOSS)) {
        alpha = gloss_to_exponent(MAP_AT(gloss_map, MAP_GLOSS).r);
    }
#endif
#if HAS_NORMAL_MAP || HAS_OBJECT_NORMAL_MAP
    if (SPECULAR_AA) {
        // Toksvig: normals spread by sigma (sigma^2 = (1 - |m|)/|m|, |m| their mean's length)
        // widen the lobe to the exponent alpha / (1 + k alpha sigma^2), k = 1 for n.h and 4
        // for Phong's r.v (its angle is twice the normal's); (1 + alpha')/(1 + alpha) keeps
        // the unnormalised lobe's integral, so a rough patch dims its highlight as it widens.
        float k = SPECULAR_MODEL == SPECULAR_PHONG ? 4.0 : 1.0;
        float aa_alpha = alpha / (1.0 + k * alpha * normal_spread * normal_spread);
        ks *= (1.0 + aa_alpha) / (1.0 + alpha);
        alpha = aa_alpha;
    }
#endif
    vec3 ke = HAS_EMISSION == 1 ? material.emission_color.rgb : vec3(0.0);
#if HAS_EMISSION_MAP
    if (enabled(MAP_EMISSION)) {
        ke *= MAP_AT(emission_map, MAP_EMISSION).rgb;
    }
#endif

    vec3 diffuse = vec3(0.0);
    vec3 specular = vec3(0.0);
    // [[unroll]]: the variant's light counts are constants, so each light's index is one too
    // (SCENE_LIGHT picks flat varyings by it).
    [[unroll]] for (int i = 0; i < NUM_DIRECTIONAL; ++i) {
        Light light = SCENE_LIGHT(i);
        vec3 l = -light.direction.xyz;
        float vis = VISIBILITY(i) * PARALLAX_LIGHT(l);
        diffuse += vis * lambert(n, l, kd, light.diffuse.rgb);
        specular += vis * specular_term(n, l, v, ks, alpha, light.specular.rgb);
    }
    [[unroll]] for (int i = NUM_DIRECTIONAL; i < NUM_DIRECTIONAL + NUM_POINT + NUM_SPOT; ++i) {
        Light light = SCENE_LIGHT(i);
        vec3 to_light = light.position.xyz - v_world;
        float d = length(to_light);
        vec3 l = to_light / max(d, 1e-6);
        float g = attenuation(light.attenuation.xyz, d);
        if (i >= NUM_DIRECTIONAL + NUM_POINT) {
            g *= spot_cone(light.direction.xyz, l, light.cone.xy);
        }
        g *= VISIBILITY(i) * PARALLAX_LIGHT(l);
        diffuse += g * lambert(n, l, kd, light.diffuse.rgb);
        specular += g * specular_term(n, l, v, ks, alpha, light.specular.rgb);
    }
    vec3 color = ke + ambient(ka, AMBIENT_LIGHT) + diffuse + specular;
#if HAS_LIGHT_MAP
    if (enabled(MAP_LIGHT)) {
        // The lecture's "pre-computed incident flux": baked light arriving at the surface,
        // reflected diffusely like any other incident light:  + k_d L_map
        color += baked_light(kd, MAP_AT(light_map, MAP_LIGHT).rgb);
    }
#endif

#if HAS_ENVIRONMENT
    if (ENV_MODE == ENV_REFLECT) {
        color = environment_reflect(color, n, v, material.ambient_color.a, material.params.y);
    } else if (ENV_MODE == ENV_REFRACT) {
        color = environment_refract(color, n, v, material.ambient_color.a, material.params.y);
    }
#endif

    if (masked_out) {
        discard;
    }
    float out_alpha = ALPHA_MODE == ALPHA_BLEND ? opacity : coverage;
#if DEBUG_PARALLAX_UV
    // Test hook (RenderOptions::debug_parallax_uv): the base uv the maps were read at and the
    // parallax hit's depth, for comparison with the exact ray–height-field hit.
    color = vec3(surface_uv0, parallax_d);
#endif
#if DEBUG_SHADING_NORMAL
    // Test hook (RenderOptions::debug_shading_normal): the shading normal, eye space.
    color = n;
    out_alpha = 1.0;
#endif
    write_output(vec4(color, out_alpha));
}
