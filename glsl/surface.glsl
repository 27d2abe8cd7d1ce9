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

// Opacity: the factor x the diffuse texel's alpha x the alpha map; `albedo` gets the diffuse
// texel's colour (white without a diffuse map). Called before the specular and gloss maps are
// read (main.frag), which the diffuse alpha may carry.
float surface_opacity(out vec3 albedo) {
    float opacity = material.diffuse_color.a;
    albedo = vec3(1.0);
#if HAS_DIFFUSE_MAP
    if (enabled(MAP_DIFFUSE)) {
        vec4 t = MAP_TEXTURE(diffuse_map, uv_for(MAP_DIFFUSE));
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
        opacity *= MAP_TEXTURE(alpha_map, uv_for(MAP_ALPHA)).r;
    }
#endif
    return opacity;
}
