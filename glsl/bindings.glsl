// The descriptor-set convention (docs/ARCHITECTURE.md):
//   set 0  changes once per frame: camera, lights, environment map
//   set 1  changes per material: factors, and one binding per map kind
// Every binding number, map kind, mode value and vertex location comes from the generated
// include constants.glsl (written by src/render/constants.rs), so Rust and GLSL cannot drift.
// Per-draw data: each drawn object's model and normal matrix arrive as a per-instance vertex
// stream (objects.glsl) from the frame's object buffer, and firstInstance selects the draw's
// slice, so one draw call can place many copies of a mesh; there are no push constants.
//
// A specialised variant is compiled with every HAS_* / mode define set to a constant by the
// variant key, and declares only the bindings it reads. The uber-shader (UBER defined) declares
// everything and reads the same switches from the material's flags at run time.

#include "constants.glsl"

// A fragment shader's interpolated input v at the sample this invocation shades. With
// PER_SAMPLE (the pipeline shades every sample: RenderOptions::sample_shading) the inputs are
// interpolated at the pixel's centre and carried to the sample's position along their screen
// derivatives: exact for what varies linearly across the screen, and off by the curvature of
// perspective over half a pixel otherwise. (Declaring them `sample in` would be exact, but
// llvmpipe 22.3 interpolates such inputs wrongly under perspective: a floor seen at a grazing
// angle comes out smeared over several texels.) Read once at the top of main(), in uniform
// control flow, where the derivatives are defined; without PER_SAMPLE it is v itself.
#if defined(PER_SAMPLE) && PER_SAMPLE
#define AT_SAMPLE(v) ((v) + dFdx(v) * (gl_SamplePosition.x - 0.5) + dFdy(v) * (gl_SamplePosition.y - 0.5))
#else
#define AT_SAMPLE(v) (v)
#endif

// A map's texel at uv (or direction), filtered over the footprint of what this invocation
// shades. The derivatives the sampler takes its level of detail from are a pixel's; shading
// every sample, an invocation stands for one of SAMPLES samples, SAMPLE_FOOTPRINT
// (1/sqrt(SAMPLES)) of the pixel across, so its level is SAMPLE_LOD_BIAS = log2 of that lower
// (-1 for 4 samples). Without it each sample would read a whole pixel's footprint and their
// average would blur the map twice over. Explicit gradients (parallax) scale by the footprint.
#if defined(PER_SAMPLE) && PER_SAMPLE
#define MAP_TEXTURE(map, uv) texture(map, uv, SAMPLE_LOD_BIAS)
#else
#define SAMPLE_FOOTPRINT 1.0
#define SAMPLE_EDGE_FOOTPRINT 1.0
#define MAP_TEXTURE(map, uv) texture(map, uv)
#endif

// Map kinds (MAP_*) are a map's slot in material.uv and its bit in material.flags.x.

struct Light {
    vec4 position;     // xyz: position in eye space (point, spot)
    vec4 direction;    // xyz: unit direction the light travels (directional, spot)
    vec4 diffuse;      // rgb: L_d
    vec4 specular;     // rgb: L_s
    vec4 attenuation;  // xyz: (k_c, k_l, k_q)
    vec4 cone;         // x: cos(inner), y: cos(outer)
};

// Positions on the GPU are relative to the eye ("eye space" below: world axes, eye at the
// origin), composed in f64 on the CPU: a scene far from the world's origin keeps its
// precision, and a fragment's view vector is simply -position.
// A light's shadow map (see shadow.glsl): one projection per layer (cascades of a directional
// light, the six faces of a point light's cube, one for a spot), eye space -> the map's clip
// space with depth in [0, 1] (standard Z: near 0).
struct ShadowSlot {
    mat4 view_proj[6];
    vec4 splits;         // directional: the view depth where cascade c ends; spot: unused (max);
                         // point: the faces' depth constants a, b (depth = a + b / z), tan(fov / 2)
    vec4 texel;          // per layer: world size of one texel per unit of clip w
    vec4 params;         // x: bias (texels), y: normal offset (texels), z: size, w: layers
};

layout(set = 0, binding = FRAME_UNIFORMS_BINDING, std140) uniform FrameUniforms {
    mat4 view_proj;      // eye space -> clip (projection x view rotation)
    mat4 inv_view_proj;  // clip -> eye space, for the sky pass
    vec4 ambient_light;  // rgb: L_a
    uvec4 light_counts;  // directional, point, spot (packed in that order in `lights`)
    Light lights[MAX_LIGHTS];
    vec4 view_forward;   // xyz: the camera's forward axis (unit), for picking cascades
    vec4 viewport;       // xy: the target's size in pixels (tessellation levels)
    ShadowSlot shadows[MAX_LIGHTS];   // by light slot; read only for lights that cast shadows
} frame;

#if HAS_ENVIRONMENT
layout(set = 0, binding = ENVIRONMENT_BINDING) uniform samplerCube environment_map;
#endif

struct UvTransform {
    vec4 scale_offset;   // xy: scale (tiling), zw: offset
    vec4 rotation_set;   // x: cos, y: sin, z: uv set (0 or 1)
};

layout(set = 1, binding = MATERIAL_UNIFORMS_BINDING, std140) uniform MaterialUniforms {
    vec4 diffuse_color;   // rgb: k_d factor, a: opacity
    vec4 specular_color;  // rgb: k_s factor, a: shininess (alpha without a gloss map)
    vec4 ambient_color;   // rgb: k_a factor, a: index of refraction
    vec4 emission_color;  // rgb: k_e factor, a: alpha cutoff
    vec4 params;          // x: bump scale, y: environment strength, z + w * texel: height
    vec4 parallax;        // x: depth scale (uv units), y, z: min and max layers, w: refine steps
    vec4 displacement;    // x: depth scale (object units), y: max level, z: target edge, pixels
    uvec4 flags;          // x: map bits, y: modes (see UBER below), z: smooth_texels bits
    UvTransform uv[MAP_COUNT];
} material;

// FLAT_LIGHTS (VariantKey::flat_lights, CPU devices): main.vert hands the ambient light and
// the lights to main.frag as flat varyings from FLAT_LIGHTS_LOCATION, because llvmpipe reads every
// uniform a fragment shader loads lane by lane (a flat input is one broadcast). In the order
// of frame.lights, each light takes the slots of what main.frag reads of it:
//   directional: (direction, -) (L_d, -) (L_s, -), the ambient L_a in the w of the first's
//   point:       (position, k_c) (L_d, k_l) (L_s, k_q)
//   spot:        (position, k_c) (L_d, k_l) (L_s, k_q) (direction, cos inner) (cos outer, -, -, -)
// and without a directional light the ambient has a slot of its own, the last of theirs.
// With FLAT_SHADOWS the cascaded shadow maps' uniforms follow (shadow.glsl reads them): the
// camera's forward axis, then for each directional light slot k with two or more cascades, in
// slot order, its cascades' projections (four columns each), its texel sizes, its params and
// its splits: FLAT_SHADOW_SIZE(k) slots from FLAT_SHADOW_BASE_<k>. (Picking a cascade reads
// every cascade's matrix, twice where two blend, so these are most of a pixel's uniform
// reads; other maps keep theirs, which cost less than the rasteriser's setup of more inputs.)
#if FLAT_LIGHTS
#define FLAT_POINT_SLOT (3 * NUM_DIRECTIONAL)
#define FLAT_SPOT_SLOT (FLAT_POINT_SLOT + 3 * NUM_POINT)
#define FLAT_AMBIENT_SLOT (FLAT_SPOT_SLOT + 5 * NUM_SPOT)
#if NUM_DIRECTIONAL > 0
#define FLAT_LIGHT_SLOTS FLAT_AMBIENT_SLOT
#else
#define FLAT_LIGHT_SLOTS (FLAT_AMBIENT_SLOT + 1)
#endif
#if FLAT_SHADOWS
#define FLAT_VIEW_FORWARD_SLOT FLAT_LIGHT_SLOTS
#define FLAT_SHADOW_MATRICES(k) SHADOW_LAYERS_##k
#define FLAT_SHADOW_SIZE(k) \
    (SHADOW_FILTER_##k != SHADOW_NONE && k < NUM_DIRECTIONAL && SHADOW_LAYERS_##k > 1 ? 4 * SHADOW_LAYERS_##k + 3 : 0)
#define FLAT_SHADOW_BASE_0 (FLAT_VIEW_FORWARD_SLOT + 1)
#define FLAT_SHADOW_BASE_1 (FLAT_SHADOW_BASE_0 + FLAT_SHADOW_SIZE(0))
#define FLAT_SHADOW_BASE_2 (FLAT_SHADOW_BASE_1 + FLAT_SHADOW_SIZE(1))
#define FLAT_SHADOW_BASE_3 (FLAT_SHADOW_BASE_2 + FLAT_SHADOW_SIZE(2))
#define FLAT_SHADOW_BASE_4 (FLAT_SHADOW_BASE_3 + FLAT_SHADOW_SIZE(3))
#define FLAT_SHADOW_BASE_5 (FLAT_SHADOW_BASE_4 + FLAT_SHADOW_SIZE(4))
#define FLAT_SHADOW_BASE_6 (FLAT_SHADOW_BASE_5 + FLAT_SHADOW_SIZE(5))
#define FLAT_SHADOW_BASE_7 (FLAT_SHADOW_BASE_6 + FLAT_SHADOW_SIZE(6))
#define FLAT_SLOTS (FLAT_SHADOW_BASE_7 + FLAT_SHADOW_SIZE(7))
#else
#define FLAT_SLOTS FLAT_LIGHT_SLOTS
#endif
#endif

#ifdef UBER
// The uber-shader: every feature compiled in, switched by the material's flags.
#define enabled(kind) ((material.flags.x & (1u << (kind))) != 0u)
#define BUMP_MODE int((material.flags.y >> MODE_BUMP_SHIFT) & 3u)
#define SPECULAR_MODEL int((material.flags.y >> MODE_SPECULAR_SHIFT) & 3u)
#define ALPHA_MODE int((material.flags.y >> MODE_ALPHA_SHIFT) & 3u)
#define ENV_MODE int((material.flags.y >> MODE_ENV_SHIFT) & 3u)
#define NORMAL_GREEN_DOWN ((material.flags.y & (1u << MODE_GREEN_DOWN_BIT)) != 0u)
#define NORMAL_ENCODING int(((material.flags.y >> MODE_TWO_CHANNEL_BIT) & 1u) | (((material.flags.y >> MODE_OCTAHEDRAL_BIT) & 1u) << 1))
#define SPECULAR_AA ((material.flags.y & (1u << MODE_SPECULAR_AA_BIT)) != 0u)
#define PARALLAX_MODE int((material.flags.y >> MODE_PARALLAX_SHIFT) & 7u)
#define PARALLAX_SHADOW ((material.flags.y & (1u << MODE_PARALLAX_SHADOW_BIT)) != 0u)
#define PARALLAX_CLIP ((material.flags.y & (1u << MODE_PARALLAX_CLIP_BIT)) != 0u)
#define NUM_DIRECTIONAL int(frame.light_counts.x)
#define NUM_POINT int(frame.light_counts.y)
#define NUM_SPOT int(frame.light_counts.z)
#else
#define enabled(kind) true
#endif

#if HAS_DIFFUSE_MAP
layout(set = 1, binding = DIFFUSE_MAP_BINDING) uniform sampler2D diffuse_map;        // sRGB
#endif
#if HAS_AMBIENT_MAP
layout(set = 1, binding = AMBIENT_MAP_BINDING) uniform sampler2D ambient_map;        // sRGB
#endif
#if HAS_SPECULAR_MAP
layout(set = 1, binding = SPECULAR_MAP_BINDING) uniform sampler2D specular_map;       // sRGB
#endif
#if HAS_GLOSS_MAP
layout(set = 1, binding = GLOSS_MAP_BINDING) uniform sampler2D gloss_map;          // UNORM
#endif
#if HAS_EMISSION_MAP
layout(set = 1, binding = EMISSION_MAP_BINDING) uniform sampler2D emission_map;       // sRGB
#endif
#if HAS_NORMAL_MAP
layout(set = 1, binding = NORMAL_MAP_BINDING) uniform sampler2D normal_map;         // UNORM, never sRGB
#endif
#if HAS_OBJECT_NORMAL_MAP
layout(set = 1, binding = OBJECT_NORMAL_MAP_BINDING) uniform sampler2D object_normal_map;  // UNORM
#endif
#if HAS_BUMP_MAP
layout(set = 1, binding = BUMP_MAP_BINDING) uniform sampler2D bump_map;           // UNORM height
#endif
#if HAS_ALPHA_MAP
layout(set = 1, binding = ALPHA_MAP_BINDING) uniform sampler2D alpha_map;          // UNORM
#endif
#if HAS_LIGHT_MAP
layout(set = 1, binding = LIGHT_MAP_BINDING) uniform sampler2D light_map;         // sRGB or float
#endif
