// Shadow-map lookups: the visibility v_i of a light at a surface point, in [0, 1].
//
// Each light that casts shadows has a depth map in set 2 at the binding of its packed slot:
// directional lights a 2D array (one layer per cascade), spot lights a 2D array of one layer,
// point lights a cube. frame.shadows[slot] holds each layer's projection (eye space -> clip,
// depth 0 at the map's near plane), the cascades' split depths, the world size of a texel and
// the biases. SHADOW_FILTER_<slot> (a variant constant) is the filter, or SHADOW_NONE.
//
// Bias, in texels, so it holds at every map size, cascade and distance:
//   1. normal offset: the lookup point moves normal_offset texels along the geometric normal;
//   2. the receiver plane: the surface's plane is projected into the map, giving the depth
//      change per texel step (g). Every tap of a kernel compares against the plane's own depth
//      at that tap (so wide kernels add no acne), and the reference moves bias x (|g.x| + |g.y|)
//      toward the light: the most a 2x2 hardware lookup's texels can differ from the reference
//      on a plane is (|g.x| + |g.y|), so bias >= 1 keeps a planar receiver clear at any angle,
//      and the shadow's edge moves by about bias texels (bounded peter-panning).

#define SHADOW_MAP_SET 2

#if SHADOW_FILTER_0 != SHADOW_NONE
#if SHADOW_CUBE_0
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_0_BINDING) uniform samplerCubeShadow shadow_map_0;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_0_BINDING) uniform sampler2DArrayShadow shadow_map_0;
#endif
#endif
#if SHADOW_FILTER_1 != SHADOW_NONE
#if SHADOW_CUBE_1
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_1_BINDING) uniform samplerCubeShadow shadow_map_1;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_1_BINDING) uniform sampler2DArrayShadow shadow_map_1;
#endif
#endif
#if SHADOW_FILTER_2 != SHADOW_NONE
#if SHADOW_CUBE_2
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_2_BINDING) uniform samplerCubeShadow shadow_map_2;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_2_BINDING) uniform sampler2DArrayShadow shadow_map_2;
#endif
#endif
#if SHADOW_FILTER_3 != SHADOW_NONE
#if SHADOW_CUBE_3
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_3_BINDING) uniform samplerCubeShadow shadow_map_3;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_3_BINDING) uniform sampler2DArrayShadow shadow_map_3;
#endif
#endif
#if SHADOW_FILTER_4 != SHADOW_NONE
#if SHADOW_CUBE_4
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_4_BINDING) uniform samplerCubeShadow shadow_map_4;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_4_BINDING) uniform sampler2DArrayShadow shadow_map_4;
#endif
#endif
#if SHADOW_FILTER_5 != SHADOW_NONE
#if SHADOW_CUBE_5
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_5_BINDING) uniform samplerCubeShadow shadow_map_5;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_5_BINDING) uniform sampler2DArrayShadow shadow_map_5;
#endif
#endif
#if SHADOW_FILTER_6 != SHADOW_NONE
#if SHADOW_CUBE_6
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_6_BINDING) uniform samplerCubeShadow shadow_map_6;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_6_BINDING) uniform sampler2DArrayShadow shadow_map_6;
#endif
#endif
#if SHADOW_FILTER_7 != SHADOW_NONE
#if SHADOW_CUBE_7
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_7_BINDING) uniform samplerCubeShadow shadow_map_7;
#else
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_7_BINDING) uniform sampler2DArrayShadow shadow_map_7;
#endif
#endif

// Eye-space p through a layer's projection: (u, v) in the map (v = 0 at its top row, as the
// pass's flipped viewport wrote it) and the depth.
vec3 shadow_project(mat4 m, vec3 p) {
    vec4 c = m * vec4(p, 1.0);
    return vec3(0.5 + 0.5 * c.x / c.w, 0.5 - 0.5 * c.y / c.w, c.z / c.w);
}

// The receiver plane through q (normal n) in map space: the depth change per texel step in u
// and in v, from two more points of the plane one texel (w, world units) away.
vec2 shadow_receiver_slope(mat4 m, vec3 q, vec3 n, float w, vec3 s, float size) {
    vec3 t = normalize(cross(n, abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 b = cross(n, t);
    vec3 s1 = shadow_project(m, q + t * w) - s;
    vec3 s2 = shadow_project(m, q + b * w) - s;
    float det = s1.x * s2.y - s2.x * s1.y;
    if (abs(det) <= 1e-4 * length(s1.xy) * length(s2.xy)) {
        // The plane is edge-on to the light: no slope to speak of, and n·l is ~0 anyway.
        return vec2(0.0);
    }
    return vec2(s1.z * s2.y - s2.z * s1.y, s1.x * s2.z - s2.x * s1.z) / (det * size);
}

// One hardware lookup (a 2x2 bilinear compare) at map position uv of a layer, against ref.
// (range is for cubes.)
float shadow_tap(sampler2DArrayShadow map, float layer, vec2 uv, float ref, vec2 range) {
    // Explicit zero gradients: lookups happen in non-uniform control flow (cascades), and the
    // map has one level.
    return textureGrad(map, vec4(uv, layer, ref), vec2(0.0), vec2(0.0));
}

// The same on face `face` of a cube: face coordinates back to a direction. A tap of a wide
// kernel near a face's edge reads the neighbouring face, whose depths are measured along
// another axis: ref (depth along this face's axis) is re-expressed along the axis the tap
// lands on. range = (near, far) of the faces' projections.
float shadow_tap(samplerCubeShadow map, float face, vec2 uv, float ref, vec2 range) {
    int f = int(face);
    vec3 d = CUBE_FACE_AXIS[f] + CUBE_FACE_S[f] * (2.0 * uv.x - 1.0) + CUBE_FACE_T[f] * (2.0 * uv.y - 1.0);
    vec3 a = abs(d);
    float major = max(a.x, max(a.y, a.z));
    if (major > 1.0) {
        // depth = far / (far - near) * (1 - near / z): z along this face's axis, scaled by major.
        float k = range.y / (range.y - range.x);
        float z = range.x / max(1.0 - ref / k, 1e-6);
        ref = k * (1.0 - range.x / (z * major));
    }
    return textureGrad(map, vec4(d, ref), vec3(0.0), vec3(0.0));
}

// Interleaved gradient noise (Jimenez 2014): a per-pixel angle for the Poisson disk, a
// function of the pixel alone (the same at every run and thread count).
float shadow_noise() {
    return fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
}

const vec2 POISSON_DISK[16] = vec2[](
    vec2(-0.94201624, -0.39906216), vec2(0.94558609, -0.76890725), vec2(-0.09418410, -0.92938870),
    vec2(0.34495938, 0.29387760), vec2(-0.91588581, 0.45771432), vec2(-0.81544232, -0.87912464),
    vec2(-0.38277543, 0.27676845), vec2(0.97484398, 0.75648379), vec2(0.44323325, -0.97511554),
    vec2(0.53742981, -0.47373420), vec2(-0.26496911, -0.41893023), vec2(0.79197514, 0.19090188),
    vec2(-0.24188840, 0.99706507), vec2(-0.81409955, 0.91437590), vec2(0.19984126, 0.78641367),
    vec2(0.14383161, -0.14100790));

// The filter kernels, once for each map type (the sampler type is part of a GLSL function's
// signature): s = (u, v, depth) of the lookup point, g the receiver slope per texel.
#define SHADOW_FILTER_FUNCTION(SAMPLER)                                                           \
    float shadow_filter(SAMPLER map, int kernel, float layer, vec3 s, vec2 g, float bias, float size, vec2 range) { \
        if (kernel == SHADOW_HARDWARE) {                                                          \
            return shadow_tap(map, layer, s.xy, s.z - bias, range);                               \
        }                                                                                         \
        if (kernel == SHADOW_POISSON) {                                                           \
            float a = 6.2831853 * shadow_noise();                                                 \
            mat2 r = mat2(cos(a), sin(a), -sin(a), cos(a));                                       \
            float sum = 0.0;                                                                      \
            for (int k = 0; k < 16; ++k) {                                                        \
                vec2 o = r * POISSON_DISK[k] * 2.5;                                               \
                sum += shadow_tap(map, layer, s.xy + o / size, s.z + dot(g, o) - bias, range);    \
            }                                                                                     \
            return sum / 16.0;                                                                    \
        }                                                                                         \
        int k = kernel == SHADOW_PCF3 ? 1 : (kernel == SHADOW_PCF5 ? 2 : 3);                      \
        float sum = 0.0;                                                                          \
        for (int j = -k; j <= k; ++j) {                                                           \
            for (int i = -k; i <= k; ++i) {                                                       \
                vec2 o = vec2(i, j);                                                              \
                sum += shadow_tap(map, layer, s.xy + o / size, s.z + dot(g, o) - bias, range);    \
            }                                                                                     \
        }                                                                                         \
        return sum / float((2 * k + 1) * (2 * k + 1));                                            \
    }

SHADOW_FILTER_FUNCTION(sampler2DArrayShadow)
SHADOW_FILTER_FUNCTION(samplerCubeShadow)

// Layer `layer` of a slot's map at eye-space point p with geometric normal n.
#define SHADOW_LAYER_FUNCTION(SAMPLER)                                                            \
    float shadow_layer(SAMPLER map, int slot, int layer, int kernel, vec3 p, vec3 n) {            \
        mat4 m = frame.shadows[slot].view_proj[layer];                                            \
        vec4 params = frame.shadows[slot].params;                                                 \
        float w = frame.shadows[slot].texel[min(layer, 3)] * (m * vec4(p, 1.0)).w;                \
        vec3 q = p + n * (params.y * w);                                                          \
        vec3 s = shadow_project(m, q);                                                            \
        vec2 g = shadow_receiver_slope(m, q, n, w, s, params.z);                                  \
        return shadow_filter(map, kernel, float(layer), s, g, params.x * (abs(g.x) + abs(g.y)), params.z, \
                             frame.shadows[slot].splits.xy);                                      \
    }

SHADOW_LAYER_FUNCTION(sampler2DArrayShadow)
SHADOW_LAYER_FUNCTION(samplerCubeShadow)

// A directional light's cascades (or a spot light's one layer): the cascade the view depth
// falls in, blended into the next over the last tenth of its range so seams do not show.
float shadow_2d(sampler2DArrayShadow map, int slot, int kernel, vec3 p, vec3 n, float depth) {
    int layers = int(frame.shadows[slot].params.w);
    int c = 0;
    while (c < layers - 1 && depth > frame.shadows[slot].splits[c]) {
        ++c;
    }
    if (depth > frame.shadows[slot].splits[c]) {
        return 1.0;   // beyond the last cascade: nothing receives shadows there
    }
    float v = shadow_layer(map, slot, c, kernel, p, n);
    if (c < layers - 1) {
        float end = frame.shadows[slot].splits[c];
        float band = 0.1 * (end - (c > 0 ? frame.shadows[slot].splits[c - 1] : 0.0));
        float t = (depth - (end - band)) / band;
        if (t > 0.0) {
            v = mix(v, shadow_layer(map, slot, c + 1, kernel, p, n), t);
        }
    }
    return v;
}

// A point light's cube: the face the (offset) point lies in.
int shadow_face(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return d.x >= 0.0 ? 0 : 1;
    }
    if (a.y >= a.z) {
        return d.y >= 0.0 ? 2 : 3;
    }
    return d.z >= 0.0 ? 4 : 5;
}

float shadow_cube(samplerCubeShadow map, int slot, int kernel, vec3 p, vec3 n) {
    return shadow_layer(map, slot, shadow_face(p - frame.lights[slot].position.xyz), kernel, p, n);
}

// v_i for light slot i (1 for lights that cast no shadows). p: eye-space position, n: unit
// geometric normal on the viewer's side, depth: view depth along the camera's axis.
float shadow_visibility(int i, vec3 p, vec3 n, float depth) {
#if SHADOW_FILTER_0 != SHADOW_NONE
    if (i == 0) {
#if SHADOW_CUBE_0
        return shadow_cube(shadow_map_0, 0, SHADOW_FILTER_0, p, n);
#else
        return shadow_2d(shadow_map_0, 0, SHADOW_FILTER_0, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_1 != SHADOW_NONE
    if (i == 1) {
#if SHADOW_CUBE_1
        return shadow_cube(shadow_map_1, 1, SHADOW_FILTER_1, p, n);
#else
        return shadow_2d(shadow_map_1, 1, SHADOW_FILTER_1, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_2 != SHADOW_NONE
    if (i == 2) {
#if SHADOW_CUBE_2
        return shadow_cube(shadow_map_2, 2, SHADOW_FILTER_2, p, n);
#else
        return shadow_2d(shadow_map_2, 2, SHADOW_FILTER_2, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_3 != SHADOW_NONE
    if (i == 3) {
#if SHADOW_CUBE_3
        return shadow_cube(shadow_map_3, 3, SHADOW_FILTER_3, p, n);
#else
        return shadow_2d(shadow_map_3, 3, SHADOW_FILTER_3, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_4 != SHADOW_NONE
    if (i == 4) {
#if SHADOW_CUBE_4
        return shadow_cube(shadow_map_4, 4, SHADOW_FILTER_4, p, n);
#else
        return shadow_2d(shadow_map_4, 4, SHADOW_FILTER_4, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_5 != SHADOW_NONE
    if (i == 5) {
#if SHADOW_CUBE_5
        return shadow_cube(shadow_map_5, 5, SHADOW_FILTER_5, p, n);
#else
        return shadow_2d(shadow_map_5, 5, SHADOW_FILTER_5, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_6 != SHADOW_NONE
    if (i == 6) {
#if SHADOW_CUBE_6
        return shadow_cube(shadow_map_6, 6, SHADOW_FILTER_6, p, n);
#else
        return shadow_2d(shadow_map_6, 6, SHADOW_FILTER_6, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_7 != SHADOW_NONE
    if (i == 7) {
#if SHADOW_CUBE_7
        return shadow_cube(shadow_map_7, 7, SHADOW_FILTER_7, p, n);
#else
        return shadow_2d(shadow_map_7, 7, SHADOW_FILTER_7, p, n, depth);
#endif
    }
#endif
    return 1.0;
}
