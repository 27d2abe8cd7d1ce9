// Shadow-map lookups: the visibility v_i of a light at a surface point, in [0, 1].
//
// Each light that casts shadows has a depth map in set 2 at the binding of its packed slot, a
// 2D array: directional lights one layer per cascade, spot lights one layer, point lights six
// (the faces of a cube, each rendered with a field of view a few texels wider than 90 degrees,
// so a kernel near a face's edge stays inside the face: no cube sampler, no seams).
// frame.shadows[slot] holds each layer's projection (eye space -> clip,
// depth 0 at the map's near plane), the cascades' split depths, the world size of a texel and
// the biases. SHADOW_FILTER_<slot> (a variant constant) is the filter, or SHADOW_NONE, and
// SHADOW_LAYERS_<slot> the map's layer count (cascades; 1 for a spot light, 6 for a cube).
//
// Cost notes (measured on lavapipe, 1024x768): the uniform arrays are only ever indexed by
// constants -- a per-pixel index (the cascade, the cube face) into a uniform array compiles to a
// per-lane gather, which cost more than the 3x3 kernel itself -- so a layer's values are
// picked by a constant-bound loop of selects; and taps use texture(), not textureGrad(): the
// map has one level and the same filter for minification and magnification, so the implicit
// LOD (undefined in non-uniform control flow) cannot change the result, and explicit
// gradients take the driver's slower per-pixel path (about 1 ms per tap here). The PCF kernels
// gather (four compares, no filtering) instead of looking up each tap: a lookup costs the
// driver about what a gather does, so 3x3 / 5x5 / 7x7 went from 9 / 25 / 49 lookups to 4 / 9 / 16
// gathers (shadow-directional's main pass: 30.7 / 58.7 / 85.6 -> 21.1 / 26.8 / 34.4 ms).
//
// Bias, in texels, so it holds at every map size, cascade and distance:
//   1. normal offset: the lookup point moves normal_offset texels along the geometric normal;
//   2. the receiver plane: the surface's plane is projected into the map, giving the depth
//      change per texel step (g). Every tap of a kernel compares against the plane's own depth
//      at that tap (so wide kernels add no acne), and the reference moves bias x (|g.x| + |g.y|)
//      toward the light: the most a 2x2 hardware lookup's texels can differ from the reference
//      on a plane is (|g.x| + |g.y|), so bias >= 1 keeps a planar receiver clear at any angle,
//      and the shadow's edge moves by about bias texels (bounded peter-panning).

// A slot's uniforms: frame.shadows, or with FLAT_SHADOWS (for a cascaded slot) the flat
// varyings main.vert wrote from them (slots: bindings.glsl). slot and layer are constants at
// every call, so each choice folds away.
#if FLAT_SHADOWS
int flat_shadow_size(int slot) {
    return slot == 0 ? FLAT_SHADOW_SIZE(0) : slot == 1 ? FLAT_SHADOW_SIZE(1) : slot == 2 ? FLAT_SHADOW_SIZE(2)
         : slot == 3 ? FLAT_SHADOW_SIZE(3) : slot == 4 ? FLAT_SHADOW_SIZE(4) : slot == 5 ? FLAT_SHADOW_SIZE(5)
         : slot == 6 ? FLAT_SHADOW_SIZE(6) : FLAT_SHADOW_SIZE(7);
}
int flat_shadow_base(int slot) {
    return slot == 0 ? FLAT_SHADOW_BASE_0 : slot == 1 ? FLAT_SHADOW_BASE_1 : slot == 2 ? FLAT_SHADOW_BASE_2
         : slot == 3 ? FLAT_SHADOW_BASE_3 : slot == 4 ? FLAT_SHADOW_BASE_4 : slot == 5 ? FLAT_SHADOW_BASE_5
         : slot == 6 ? FLAT_SHADOW_BASE_6 : FLAT_SHADOW_BASE_7;
}
int flat_shadow_matrices(int slot) {
    return slot == 0 ? FLAT_SHADOW_MATRICES(0) : slot == 1 ? FLAT_SHADOW_MATRICES(1) : slot == 2 ? FLAT_SHADOW_MATRICES(2)
         : slot == 3 ? FLAT_SHADOW_MATRICES(3) : slot == 4 ? FLAT_SHADOW_MATRICES(4) : slot == 5 ? FLAT_SHADOW_MATRICES(5)
         : slot == 6 ? FLAT_SHADOW_MATRICES(6) : FLAT_SHADOW_MATRICES(7);
}
mat4 shadow_slot_view_proj(int slot, int layer) {
    int b = flat_shadow_base(slot) + 4 * layer;
    return mat4(v_flat[b], v_flat[b + 1], v_flat[b + 2], v_flat[b + 3]);
}
#define SHADOW_FLAT(slot) (flat_shadow_size(slot) > 0)
#define SHADOW_SLOT_VALUE(slot, i) v_flat[flat_shadow_base(slot) + 4 * flat_shadow_matrices(slot) + (i)]
#define SHADOW_VIEW_PROJ(slot, layer) \
    (SHADOW_FLAT(slot) ? shadow_slot_view_proj(slot, layer) : frame.shadows[slot].view_proj[layer])
#define SHADOW_TEXEL(slot) (SHADOW_FLAT(slot) ? SHADOW_SLOT_VALUE(slot, 0) : frame.shadows[slot].texel)
#define SHADOW_PARAMS(slot) (SHADOW_FLAT(slot) ? SHADOW_SLOT_VALUE(slot, 1) : frame.shadows[slot].params)
#define SHADOW_SPLITS(slot) (SHADOW_FLAT(slot) ? SHADOW_SLOT_VALUE(slot, 2) : frame.shadows[slot].splits)
#else
#define SHADOW_VIEW_PROJ(slot, layer) frame.shadows[slot].view_proj[layer]
#define SHADOW_TEXEL(slot) frame.shadows[slot].texel
#define SHADOW_PARAMS(slot) frame.shadows[slot].params
#define SHADOW_SPLITS(slot) frame.shadows[slot].splits
#endif

// Eye-space p through a layer's projection: (u, v) in the map (v = 0 at its top row, as the
// pass's flipped viewport wrote it) and the depth.
vec3 shadow_project(mat4 m, vec3 p) {
    vec4 c = m * vec4(p, 1.0);
    return vec3(0.5 + 0.5 * c.x / c.w, 0.5 - 0.5 * c.y / c.w, c.z / c.w);
}

// How shadow_project moves from the point whose clip position is c to that point plus d:
//     delta(x/w) = (dx w - x dw) / (w (w + dw)),   (dx, dy, dz, dw) = m (d, 0)
// from the clip-space difference, which involves no translation, rather than as the
// difference of two projections: those are rounded at the size of s and of m's translation
// (tens of units), and a texel step of a large map is a few ulps of that (found by the
// stress harness: at 8192 texels, 50 units from the eye, a receiver slope 40x too steep).
vec3 shadow_project_delta(mat4 m, vec4 c, vec3 d) {
    vec4 dc = m * vec4(d, 0.0);
    vec3 r = (dc.xyz * c.w - c.xyz * dc.w) / (c.w * (c.w + dc.w));
    return vec3(0.5 * r.x, -0.5 * r.y, r.z);
}

// The receiver plane through q (clip position c, normal n) in map space: the depth change per
// texel step in u and in v, from two more points of the plane one texel (w, world units) away.
vec2 shadow_receiver_slope(mat4 m, vec4 c, vec3 n, float w, float size) {
    vec3 t = normalize(cross(n, abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 b = cross(n, t);
    vec3 s1 = shadow_project_delta(m, c, t * w);
    vec3 s2 = shadow_project_delta(m, c, b * w);
    float det = s1.x * s2.y - s2.x * s1.y;
    if (abs(det) <= 1e-4 * length(s1.xy) * length(s2.xy)) {
        // The plane is edge-on to the light: no slope to speak of, and n·l is ~0 anyway.
        return vec2(0.0);
    }
    return vec2(s1.z * s2.y - s2.z * s1.y, s1.x * s2.z - s2.x * s1.z) / (det * size);
}

// The receiver at eye-space point p (unit geometric normal n) in a layer whose projection is
// m (texel: a texel's world size per unit of clip w; params: the slot's (bias, normal offset,
// map size)): the lookup point s = (u, v, depth) after the normal offset, the receiver
// plane's depth slope per texel g, and the bias toward the light that the reference depth
// gets, bias x (|g.x| + |g.y|). False where p lies on or behind the light's plane (clip
// w <= 1e-6: a spot light's cone is 0 there, and a cube face's w, its major axis, is
// positive): the map holds nothing about it, and the projection would divide by ~0.
bool shadow_receiver(mat4 m, float texel, vec4 params, vec3 p, vec3 n, out vec3 s, out vec2 g, out float bias) {
    float clip_w = (m * vec4(p, 1.0)).w;
    s = vec3(0.0);
    g = vec2(0.0);
    bias = 0.0;
    if (!(clip_w > 1e-6)) {
        return false;
    }
    float w = texel * clip_w;
    vec4 c = m * vec4(p + n * (params.y * w), 1.0);
    s = vec3(0.5 + 0.5 * c.x / c.w, 0.5 - 0.5 * c.y / c.w, c.z / c.w);
    g = shadow_receiver_slope(m, c, n, w, params.z);
    bias = params.x * (abs(g.x) + abs(g.y));
    return true;
}

// Everything below samples the maps (left out with MATHS_ONLY: the harness `stress.comp`).
#ifndef MATHS_ONLY
#define SHADOW_MAP_SET 2

#if SHADOW_FILTER_0 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_0_BINDING) uniform sampler2DArrayShadow shadow_map_0;
#endif
#if SHADOW_FILTER_1 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_1_BINDING) uniform sampler2DArrayShadow shadow_map_1;
#endif
#if SHADOW_FILTER_2 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_2_BINDING) uniform sampler2DArrayShadow shadow_map_2;
#endif
#if SHADOW_FILTER_3 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_3_BINDING) uniform sampler2DArrayShadow shadow_map_3;
#endif
#if SHADOW_FILTER_4 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_4_BINDING) uniform sampler2DArrayShadow shadow_map_4;
#endif
#if SHADOW_FILTER_5 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_5_BINDING) uniform sampler2DArrayShadow shadow_map_5;
#endif
#if SHADOW_FILTER_6 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_6_BINDING) uniform sampler2DArrayShadow shadow_map_6;
#endif
#if SHADOW_FILTER_7 != SHADOW_NONE
layout(set = SHADOW_MAP_SET, binding = SHADOW_MAP_7_BINDING) uniform sampler2DArrayShadow shadow_map_7;
#endif

// One hardware lookup (a 2x2 bilinear compare) at map position uv of a layer, against ref.
float shadow_tap(sampler2DArrayShadow map, float layer, vec2 uv, float ref) {
    return texture(map, vec4(uv, layer, ref));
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

// The light's kernel at s = (u, v, depth) of the lookup point, g the receiver slope per texel.
float shadow_filter(sampler2DArrayShadow map, int kernel, float layer, vec3 s, vec2 g, float bias, float size) {
    if (kernel == SHADOW_HARDWARE) {
        return shadow_tap(map, layer, s.xy, s.z - bias);
    }
    if (kernel == SHADOW_POISSON) {
        float a = 6.2831853 * shadow_noise();
        mat2 r = mat2(cos(a), sin(a), -sin(a), cos(a));
        float sum = 0.0;
        for (int k = 0; k < 16; ++k) {
            vec2 o = r * POISSON_DISK[k] * 2.5;
            sum += shadow_tap(map, layer, s.xy + o / size, s.z + dot(g, o) - bias);
        }
        return sum / 16.0;
    }
    // N x N, N = 2k + 1: what N x N lookups one texel apart weigh, the (N + 1)^2 texels under
    // them (per axis 1 - f, 1, ..., 1, f at the lookups' common fraction f; the sum over the
    // lookups of each one's bilinear weights), fetched and compared four at a time: (k + 1)^2
    // gathers, each 2x2 block against the receiver plane's depth at the block's centre, which
    // is within (|g.x| + |g.y|) / 2 of each of its texels' own (a third of the default bias).
    // On lavapipe a lookup costs about what a gather does, so this is the kernel at under
    // half the fetches (N^2 lookups each against the plane at the lookup point were 9, 25
    // and 49).
    int k = kernel == SHADOW_PCF3 ? 1 : (kernel == SHADOW_PCF5 ? 2 : 3);
    vec2 t = s.xy * size - 0.5;
    vec2 base = floor(t);
    vec2 f = t - base;
    float sum = 0.0;
    [[unroll]] for (int y = 0; y <= k; ++y) {
        [[unroll]] for (int x = 0; x <= k; ++x) {
            // The block of texels base + (2x - k, 2y - k) + {0, 1}^2, around the corner o
            // texels from the lookup point.
            vec2 b = vec2(2 * x - k, 2 * y - k);
            vec2 o = b + 0.5 - f;
            vec4 c = textureGather(map, vec3((base + b + 1.0) / size, layer), s.z + dot(g, o) - bias);
            // Gather order: x (0, 1), y (1, 1), z (1, 0), w (0, 0) of the block.
            vec2 w0 = vec2(x == 0 ? 1.0 - f.x : 1.0, y == 0 ? 1.0 - f.y : 1.0);
            vec2 w1 = vec2(x == k ? f.x : 1.0, y == k ? f.y : 1.0);
            sum += dot(c, vec4(w0.x * w1.y, w1.x * w1.y, w1.x * w0.y, w0.x * w0.y));
        }
    }
    return sum / float((2 * k + 1) * (2 * k + 1));
}

// Layer `layer` (of `layers`, a constant) of a slot's projections, by constant indices only.
mat4 shadow_view_proj(int slot, int layer, int layers) {
    mat4 m = SHADOW_VIEW_PROJ(slot, 0);
    [[unroll]] for (int c = 1; c < layers; ++c) {
        if (c == layer) {
            m = SHADOW_VIEW_PROJ(slot, c);
        }
    }
    return m;
}

// A texel's world size per unit of clip w in layer `layer`.
float shadow_texel(int slot, int layer) {
    vec4 t = SHADOW_TEXEL(slot);
    return layer == 1 ? t.y : (layer == 2 ? t.z : (layer == 3 ? t.w : t.x));
}

// Layer `layer` of a slot's map, whose projection is m, at eye-space point p with geometric
// normal n; texel: a texel's world size per unit of clip w.
float shadow_lookup(sampler2DArrayShadow map, int slot, int layer, mat4 m, float texel, int kernel, vec3 p, vec3 n) {
    vec4 params = SHADOW_PARAMS(slot);
    vec3 s;
    vec2 g;
    float bias;
    if (!shadow_receiver(m, texel, params, p, n, s, g, bias)) {
        return 1.0;
    }
    return shadow_filter(map, kernel, float(layer), s, g, bias, params.z);
}

float shadow_layer(sampler2DArrayShadow map, int slot, int layer, int layers, int kernel, vec3 p, vec3 n) {
    mat4 m = shadow_view_proj(slot, layer, layers);
    return shadow_lookup(map, slot, layer, m, shadow_texel(slot, layer), kernel, p, n);
}

// A directional light's cascades (or a spot light's one layer): the cascade the view depth
// falls in, blended into the next over the last tenth of its range so seams do not show.
float shadow_2d(sampler2DArrayShadow map, int slot, int layers, int kernel, vec3 p, vec3 n, float depth) {
    vec4 splits = SHADOW_SPLITS(slot);
    int c = 0;
    // The cascade: how many splits lie before depth (a constant-bound loop, no indexing).
    float end = splits.x, start = 0.0;
    for (int k = 1; k < layers; ++k) {
        if (depth > end) {
            c = k;
            start = end;
            end = k == 1 ? splits.y : (k == 2 ? splits.z : splits.w);
        }
    }
    if (depth > end) {
        return 1.0;   // beyond the last cascade: nothing receives shadows there
    }
    // In the last tenth of a cascade, blend into the next.
    float t = 0.0;
    if (layers > 1 && c < layers - 1) {
        float band = 0.1 * (end - start);
        t = clamp((depth - (end - band)) / band, 0.0, 1.0);
    }
    if (kernel == SHADOW_PCF7 || kernel == SHADOW_POISSON) {
        // The big kernels: one call site in a loop whose trip count (1 or 2) is not a
        // constant, so their unrolled code exists once, not twice (on lavapipe 7x7 PCF over
        // three cascades: 192 -> 106 ms; the small kernels are faster inlined twice).
        int count = t > 0.0 ? 2 : 1;
        float v = 0.0;
        for (int k = 0; k < count; ++k) {
            v += (k == 0 ? 1.0 - t : t) * shadow_layer(map, slot, c + k, layers, kernel, p, n);
        }
        return v;
    }
    float v = shadow_layer(map, slot, c, layers, kernel, p, n);
    if (t > 0.0) {
        v = mix(v, shadow_layer(map, slot, c + 1, layers, kernel, p, n), t);
    }
    return v;
}

// A point light's cube. The face is the major axis of the direction from the light (as a cube
// map chooses), and its projection is rebuilt here from the face's axes and the slot's depth
// constants (splits = a, b, tan(fov/2): depth = a + b / z along the axis) rather than picked
// from the six matrices, which would take a per-pixel index (or 6 x 16 selects).
float shadow_cube(sampler2DArrayShadow map, int slot, int kernel, vec3 p, vec3 n) {
    vec3 light = SCENE_LIGHT(slot).position.xyz;
    vec3 d = p - light;
    vec3 a = abs(d);
    // Axis, s and t directions of the face, in Vulkan's cube-map table.
    int face;
    vec3 axis, s_dir, t_dir;
    if (a.x >= a.y && a.x >= a.z) {
        face = d.x >= 0.0 ? 0 : 1;
        axis = vec3(sign(d.x), 0.0, 0.0);
        s_dir = vec3(0.0, 0.0, -axis.x);
        t_dir = vec3(0.0, -1.0, 0.0);
    } else if (a.y >= a.z) {
        face = d.y >= 0.0 ? 2 : 3;
        axis = vec3(0.0, sign(d.y), 0.0);
        s_dir = vec3(1.0, 0.0, 0.0);
        t_dir = vec3(0.0, 0.0, axis.y);
    } else {
        face = d.z >= 0.0 ? 4 : 5;
        axis = vec3(0.0, 0.0, sign(d.z));
        s_dir = vec3(axis.z, 0.0, 0.0);
        t_dir = vec3(0.0, -1.0, 0.0);
    }
    vec4 k = SHADOW_SPLITS(slot);
    vec3 sh = s_dir / k.z, th = t_dir / k.z;
    // Rows (s / half, -t / half, a * axis, axis), each translated by -light; GLSL is column-major.
    mat4 m = transpose(mat4(vec4(sh, -dot(sh, light)), vec4(-th, dot(th, light)),
                            vec4(axis * k.x, k.y - k.x * dot(axis, light)), vec4(axis, -dot(axis, light))));
    return shadow_lookup(map, slot, face, m, SHADOW_TEXEL(slot).x, kernel, p, n);
}

// v_i for light slot i (1 for lights that cast no shadows). p: eye-space position, n: unit
// geometric normal on the viewer's side, depth: view depth along the camera's axis.
float shadow_visibility(int i, vec3 p, vec3 n, float depth) {
#if SHADOW_FILTER_0 != SHADOW_NONE
    if (i == 0) {
#if SHADOW_CUBE_0
        return shadow_cube(shadow_map_0, 0, SHADOW_FILTER_0, p, n);
#else
        return shadow_2d(shadow_map_0, 0, SHADOW_LAYERS_0, SHADOW_FILTER_0, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_1 != SHADOW_NONE
    if (i == 1) {
#if SHADOW_CUBE_1
        return shadow_cube(shadow_map_1, 1, SHADOW_FILTER_1, p, n);
#else
        return shadow_2d(shadow_map_1, 1, SHADOW_LAYERS_1, SHADOW_FILTER_1, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_2 != SHADOW_NONE
    if (i == 2) {
#if SHADOW_CUBE_2
        return shadow_cube(shadow_map_2, 2, SHADOW_FILTER_2, p, n);
#else
        return shadow_2d(shadow_map_2, 2, SHADOW_LAYERS_2, SHADOW_FILTER_2, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_3 != SHADOW_NONE
    if (i == 3) {
#if SHADOW_CUBE_3
        return shadow_cube(shadow_map_3, 3, SHADOW_FILTER_3, p, n);
#else
        return shadow_2d(shadow_map_3, 3, SHADOW_LAYERS_3, SHADOW_FILTER_3, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_4 != SHADOW_NONE
    if (i == 4) {
#if SHADOW_CUBE_4
        return shadow_cube(shadow_map_4, 4, SHADOW_FILTER_4, p, n);
#else
        return shadow_2d(shadow_map_4, 4, SHADOW_LAYERS_4, SHADOW_FILTER_4, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_5 != SHADOW_NONE
    if (i == 5) {
#if SHADOW_CUBE_5
        return shadow_cube(shadow_map_5, 5, SHADOW_FILTER_5, p, n);
#else
        return shadow_2d(shadow_map_5, 5, SHADOW_LAYERS_5, SHADOW_FILTER_5, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_6 != SHADOW_NONE
    if (i == 6) {
#if SHADOW_CUBE_6
        return shadow_cube(shadow_map_6, 6, SHADOW_FILTER_6, p, n);
#else
        return shadow_2d(shadow_map_6, 6, SHADOW_LAYERS_6, SHADOW_FILTER_6, p, n, depth);
#endif
    }
#endif
#if SHADOW_FILTER_7 != SHADOW_NONE
    if (i == 7) {
#if SHADOW_CUBE_7
        return shadow_cube(shadow_map_7, 7, SHADOW_FILTER_7, p, n);
#else
        return shadow_2d(shadow_map_7, 7, SHADOW_LAYERS_7, SHADOW_FILTER_7, p, n, depth);
#endif
    }
#endif
    return 1.0;
}
#endif
