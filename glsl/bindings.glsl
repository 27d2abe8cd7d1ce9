// The descriptor-set convention (DESIGN.md), the single source of every binding number:
//   set 0  changes once per frame: camera, lights, object transforms, environment map
//   set 1  changes per material: factors (binding 0) and one binding per map kind (1 + kind)
// Per-draw data: instanced draws read their transforms from set 0's object buffer at
// gl_InstanceIndex (firstInstance selects the draw's slice), so one draw call can place many
// copies of a mesh; there are no push constants.
//
// A specialised variant is compiled with every HAS_* / mode define set to a constant by the
// variant key, and declares only the bindings it reads. The uber-shader (UBER defined) declares
// everything and reads the same switches from the material's flags at run time.

#define MAX_LIGHTS 8

// Map kinds: slot in material.uv and bit in material.flags.x; set-1 binding = kind + 1.
#define MAP_DIFFUSE 0
#define MAP_AMBIENT 1
#define MAP_SPECULAR 2
#define MAP_GLOSS 3
#define MAP_EMISSION 4
#define MAP_NORMAL 5
#define MAP_OBJECT_NORMAL 6
#define MAP_BUMP 7
#define MAP_ALPHA 8
#define MAP_LIGHT 9
#define MAP_COUNT 10

struct Light {
    vec4 position;     // xyz: world position (point, spot)
    vec4 direction;    // xyz: unit direction the light travels (directional, spot)
    vec4 diffuse;      // rgb: L_d
    vec4 specular;     // rgb: L_s
    vec4 attenuation;  // xyz: (k_c, k_l, k_q)
    vec4 cone;         // x: cos(inner), y: cos(outer)
};

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view;
    mat4 proj;
    mat4 inv_view_proj;  // clip -> world, for the sky pass
    vec4 camera_pos;     // xyz: eye in world space
    vec4 ambient_light;  // rgb: L_a
    uvec4 light_counts;  // directional, point, spot (packed in that order in `lights`)
    Light lights[MAX_LIGHTS];
} frame;

struct ObjectTransform {
    mat4 model;          // object -> world
    mat4 normal_matrix;  // inverse-transpose of model's upper 3x3 (in a mat4 for alignment)
};

layout(set = 0, binding = 1, std430) readonly buffer ObjectTransforms {
    ObjectTransform objects[];
} transforms;

#if HAS_ENVIRONMENT
layout(set = 0, binding = 2) uniform samplerCube environment_map;
#endif

struct UvTransform {
    vec4 scale_offset;   // xy: scale (tiling), zw: offset
    vec4 rotation_set;   // x: cos, y: sin, z: uv set (0 or 1)
};

layout(set = 1, binding = 0, std140) uniform MaterialUniforms {
    vec4 diffuse_color;   // rgb: k_d factor, a: opacity
    vec4 specular_color;  // rgb: k_s factor, a: shininess (alpha without a gloss map)
    vec4 ambient_color;   // rgb: k_a factor, a: index of refraction
    vec4 emission_color;  // rgb: k_e factor, a: alpha cutoff
    vec4 params;          // x: bump scale, y: environment strength
    uvec4 flags;          // x: map bits, y: modes (see UBER below)
    UvTransform uv[MAP_COUNT];
} material;

#ifdef UBER
// The uber-shader: every feature compiled in, switched by the material's flags.
#define enabled(kind) ((material.flags.x & (1u << (kind))) != 0u)
#define BUMP_MODE int(material.flags.y & 3u)
#define SPECULAR_MODEL int((material.flags.y >> 2) & 3u)
#define ALPHA_MODE int((material.flags.y >> 4) & 3u)
#define ENV_MODE int((material.flags.y >> 6) & 3u)
#define NORMAL_GREEN_DOWN ((material.flags.y & 256u) != 0u)
#define NORMAL_TWO_CHANNEL ((material.flags.y & 512u) != 0u)
#define NUM_DIRECTIONAL int(frame.light_counts.x)
#define NUM_POINT int(frame.light_counts.y)
#define NUM_SPOT int(frame.light_counts.z)
#else
#define enabled(kind) true
#endif

#if HAS_DIFFUSE_MAP
layout(set = 1, binding = 1) uniform sampler2D diffuse_map;        // sRGB
#endif
#if HAS_AMBIENT_MAP
layout(set = 1, binding = 2) uniform sampler2D ambient_map;        // sRGB
#endif
#if HAS_SPECULAR_MAP
layout(set = 1, binding = 3) uniform sampler2D specular_map;       // sRGB
#endif
#if HAS_GLOSS_MAP
layout(set = 1, binding = 4) uniform sampler2D gloss_map;          // UNORM
#endif
#if HAS_EMISSION_MAP
layout(set = 1, binding = 5) uniform sampler2D emission_map;       // sRGB
#endif
#if HAS_NORMAL_MAP
layout(set = 1, binding = 6) uniform sampler2D normal_map;         // UNORM, never sRGB
#endif
#if HAS_OBJECT_NORMAL_MAP
layout(set = 1, binding = 7) uniform sampler2D object_normal_map;  // UNORM
#endif
#if HAS_BUMP_MAP
layout(set = 1, binding = 8) uniform sampler2D bump_map;           // UNORM height
#endif
#if HAS_ALPHA_MAP
layout(set = 1, binding = 9) uniform sampler2D alpha_map;          // UNORM
#endif
#if HAS_LIGHT_MAP
layout(set = 1, binding = 10) uniform sampler2D light_map;         // sRGB or float
#endif

// Mode values (mirrored by src/render/variant.rs).
#define BUMP_TEXEL 0
#define BUMP_SURFACE_GRADIENT 1
#define SPECULAR_PHONG 0
#define SPECULAR_BLINN_PHONG 1
#define ALPHA_OPAQUE 0
#define ALPHA_MASK 1
#define ALPHA_BLEND 2
#define ENV_NONE 0
#define ENV_REFLECT 1
#define ENV_REFRACT 2
