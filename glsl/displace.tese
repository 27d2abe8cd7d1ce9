#version 450
// Displacement mapping, tessellation evaluation: every generated vertex moves along the
// surface normal by the height field of the material's height (bump) map,
//     p' = p + n̂ · scale · (h(uv) − 1)
// the model parallax mapping imitates (the mesh surface is the top, h = 1; a depth map is
// read as 1 − texel). scale is in object units: the eye-space normal's length is 1 / the
// model's scale (it went through the inverse-transpose), so n / |n|² turns object units into
// eye-space ones. Normals come from the same height field in the fragment shader (the bump or
// normal map), so lighting follows the displaced relief.

#include "bindings.glsl"
#include "uv.glsl"

// (cw: with Vulkan's default upper-left domain origin, this keeps the input triangles' winding.)
layout(triangles, fractional_odd_spacing, cw) in;

layout(location = 0) in vec3 e_world[];
layout(location = 1) in vec3 e_normal[];
layout(location = 2) in vec2 e_uv[];
#if SHADOW_MASKED
layout(location = 2) out vec2 v_uv;   // shadow.frag's
#endif
#if !SHADOW_PASS
// main.frag's: the uv in the position's and the normal's slots (main.vert).
layout(location = 0) out vec3 v_world;
layout(location = 0, component = 3) out float v_uv_s;
layout(location = 1) out vec3 v_normal;
layout(location = 1, component = 3) out float v_uv_t;
#endif
#if HAS_TANGENTS
layout(location = 3) in vec4 e_tangent[];
#if !SHADOW_PASS
layout(location = 3) out vec4 v_tangent;
#endif
#endif
#if HAS_UV1
layout(location = 4) in vec2 e_uv1[];
#if !SHADOW_PASS || SHADOW_MASKED
layout(location = 4) out vec2 v_uv1;
#endif
#endif
#if HAS_OBJECT_NORMAL_MAP
layout(location = 5) in mat3 e_normal_matrix[];
#if !SHADOW_PASS
layout(location = 5) flat out mat3 v_normal_matrix;
#endif
#endif
#if HAS_SHADOWS
layout(location = 8) in float e_receives_shadows[];
#if !SHADOW_PASS
layout(location = 8) flat out float v_receives_shadows;
#endif
#endif

#if SHADOW_PASS
// The shadow layer's projection (as in shadow.vert).
layout(push_constant) uniform ShadowPass {
    mat4 view_proj;
} pass;
#endif

#define LERP3(a) (gl_TessCoord.x * a[0] + gl_TessCoord.y * a[1] + gl_TessCoord.z * a[2])

void main() {
    vec3 world = LERP3(e_world);
    vec3 normal = LERP3(e_normal);
    vec2 uv = LERP3(e_uv);
    float texel = textureLod(bump_map, map_uv(MAP_BUMP, uv, uv), 0.0).r;
    float h = material.params.z + material.params.w * texel;
    world += normal * (material.displacement.x * (h - 1.0) / max(dot(normal, normal), 1e-20));
#if SHADOW_PASS
    gl_Position = pass.view_proj * vec4(world, 1.0);
#else
    gl_Position = frame.view_proj * vec4(world, 1.0);
    v_world = world;
    v_normal = normal;
#endif
#if SHADOW_MASKED
    v_uv = uv;
#elif !SHADOW_PASS
    v_uv_s = uv.x;
    v_uv_t = uv.y;
#endif
#if !SHADOW_PASS || SHADOW_MASKED
#if HAS_UV1
    v_uv1 = LERP3(e_uv1);
#endif
#endif
#if !SHADOW_PASS
#if HAS_TANGENTS
    v_tangent = vec4(LERP3(e_tangent).xyz, e_tangent[0].w);
#endif
#if HAS_OBJECT_NORMAL_MAP
    v_normal_matrix = e_normal_matrix[0];
#endif
#if HAS_SHADOWS
    v_receives_shadows = e_receives_shadows[0];
#endif
#endif
}
