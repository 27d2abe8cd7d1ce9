// What the main pass and the shadow pass both read of a surface: where each map is sampled,
// and the opacity. Included after the stage declares its v_uv (and v_uv1 with HAS_UV1).

// The base uv (set 0) every map on uv set 0 starts from: v_uv, or where parallax mapping
// found the view ray's hit (main.frag sets it before any map is read).
vec2 surface_uv0;

// The material's grey specular map or its gloss map rides in its diffuse map's alpha
// (render/packing.rs: the diffuse texels are opaque, so that alpha is no opacity):
// surface_opacity keeps it here, and one fetch serves both maps.
#define DIFFUSE_ALPHA_PACKED (SPECULAR_IN_DIFFUSE_ALPHA || GLOSS_IN_ALPHA == 1)
#if DIFFUSE_ALPHA_PACKED
float packed_diffuse_alpha;
#endif

// The uv map `kind` is sampled at. A map on uv set 0 with the identity transform (bit
// `kind` of PLAIN_UV_MASK, a constant of the variant) reads the base uv as it is; `kind` is
// a constant at every call, so the test folds away.
vec2 uv_for(int kind) {
#ifndef UBER
    if ((PLAIN_UV_MASK & (1u << kind)) != 0u) {
        return surface_uv0;
    }
#endif
#if HAS_UV1
    return map_uv(kind, surface_uv0, v_uv1);
#else
    return map_uv(kind, surface_uv0, surface_uv0);
#endif
}

// Nearest texels with anti-aliased edges (VariantKey::smooth_texels, Scene::texel_aa): the
// map's sampler is bilinear at level 0, and the lookup moves to the nearest texel centre
// except within the pixel's footprint of an edge, across which the two texels blend by the
// share of the footprint on either side. In texel units t, the nearest edge is e = round(t),
// the footprint fwidth(t) = |dt/dx| + |dt/dy| (the pixel's extent along each axis), and
//     t' = e + clamp((t - e) / fwidth(t), -1/2, 1/2)
// which the bilinear filter turns into the coverage ramp of a box filter across a step: what
// `truth`'s samples average, where one sample a pixel takes whichever texel its centre is
// in. Where the footprint spans more than a texel it blends the two texels nearest. Shading
// every sample, a sample's footprint is SAMPLE_EDGE_FOOTPRINT (1/n) of the pixel's: across an
// edge the n samples of the standard locations lie 1/n apart, so their boxes tile the pixel.
bool smooth_texels(int kind) {
#ifdef UBER
    return (material.flags.z & (1u << kind)) != 0u;
#else
    return (SMOOTH_TEXEL_MASK & (1u << kind)) != 0u;
#endif
}

vec2 smooth_texel_uv(vec2 uv, vec2 size) {
    vec2 t = uv * size;
    vec2 edge = floor(t + 0.5);
    vec2 footprint = max(fwidth(t) * SAMPLE_EDGE_FOOTPRINT, vec2(1.0 / 65536.0));
    return (edge + clamp((t - edge) / footprint, -0.5, 0.5)) / size;
}

// Map `kind`'s texel through its sampler `map`, at its uv (uv_for), its texel edges smoothed
// where smooth_texels says; `kind` is a constant at every call. A variant without such maps
// (HAS_SMOOTH_TEXELS 0) compiles the plain lookup alone.
#if defined(UBER) || HAS_SMOOTH_TEXELS
#define MAP_AT(map, kind) MAP_TEXTURE(map, smooth_texels(kind) \
    ? smooth_texel_uv(uv_for(kind), vec2(textureSize(map, 0))) : uv_for(kind))
#else
#define MAP_AT(map, kind) MAP_TEXTURE(map, uv_for(kind))
#endif

// Opacity: the factor x the diffuse texel's alpha x the alpha map; `albedo` gets the diffuse
// texel's colour (white without a diffuse map). Called before the specular and gloss maps are
// read (main.frag), which the diffuse alpha may carry.
float surface_opacity(out vec3 albedo) {
    float opacity = material.diffuse_color.a;
    albedo = vec3(1.0);
#if HAS_DIFFUSE_MAP
    if (enabled(MAP_DIFFUSE)) {
        vec4 t = MAP_AT(diffuse_map, MAP_DIFFUSE);
        albedo = t.rgb;
#if DIFFUSE_ALPHA_PACKED
        packed_diffuse_alpha = t.a;
#else
        opacity *= t.a;
#endif
    }
#endif
#if HAS_ALPHA_MAP
    if (enabled(MAP_ALPHA)) {
        opacity *= MAP_AT(alpha_map, MAP_ALPHA).r;
    }
#endif
    return opacity;
}
