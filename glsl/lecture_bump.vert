#version 450
// The lecture's bump-mapping vertex shader, ported to Vulkan GLSL 450: it builds the TBN
// basis per vertex and moves the light and view vectors into tangent space, so the fragment
// shader can light with the normal map's texel directly. This is the teaching path
// (`--shading lecture`): diffuse and normal maps, directional lights, Phong; main.vert is the
// general path, and the tests show both give the same image.

#include "bindings.glsl"
#include "objects.glsl"
#include "normal_mapping.glsl"

layout(location = LOCATION_POSITION) in vec3 in_position;
layout(location = LOCATION_NORMAL) in vec3 in_normal;
layout(location = LOCATION_UV) in vec2 in_uv;
#if HAS_NORMAL_MAP
layout(location = LOCATION_TANGENT) in vec4 in_tangent;   // xyz: tangent, w: handedness (+1 / -1)
#endif

layout(location = 0) out vec2 v_uv;
#if !HAS_NORMAL_MAP
layout(location = 1) out vec3 v_normal;    // world-space normal (the normal map replaces it)
#endif
layout(location = 2) out vec3 v_view;      // surface -> eye, in shading space
#if NUM_DIRECTIONAL > 0
layout(location = 3) out vec3 v_light[NUM_DIRECTIONAL];   // surface -> light, in shading space
#endif

void main() {
    vec3 world = eye_position(in_position);
    gl_Position = frame.view_proj * vec4(world, 1.0);   // world is eye space: the eye is the origin
    vec3 n = normalize(mat3(in_normal_matrix) * in_normal);
    vec3 view = -world;
    v_uv = in_uv;
#if HAS_NORMAL_MAP
    vec3 t = normalize(mat3(in_model) * in_tangent.xyz);
    vec3 b = bitangent(n, t, in_tangent.w * in_normal_matrix[3][3]);
    v_view = to_tangent_space(view, t, b, n);
#if NUM_DIRECTIONAL > 0
    for (int i = 0; i < NUM_DIRECTIONAL; ++i) {
        v_light[i] = to_tangent_space(-frame.lights[i].direction.xyz, t, b, n);
    }
#endif
#else
    v_normal = n;
    v_view = view;
#if NUM_DIRECTIONAL > 0
    for (int i = 0; i < NUM_DIRECTIONAL; ++i) {
        v_light[i] = -frame.lights[i].direction.xyz;
    }
#endif
#endif
}
