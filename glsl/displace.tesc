#version 450
// Displacement mapping, tessellation control: passes the triangle's corners through and picks
// how finely to split it. Each edge's level is its length on screen over the material's
// target edge length (displacement.z pixels), clamped to [1, max level]: distant patches stay
// coarse. The level of an edge depends on its two end points alone (the length is symmetric),
// so the two triangles sharing an edge split it alike and the displaced surface has no cracks.
// The shadow pass runs the same stage with the same camera (set 0), so shadows are cast by
// exactly the surface the camera sees.

#include "bindings.glsl"

layout(vertices = 3) out;

layout(location = 0) in vec3 c_world[];
layout(location = 0, component = 3) in float c_uv_s[];   // main.vert's packed uv
layout(location = 1) in vec3 c_normal[];
layout(location = 1, component = 3) in float c_uv_t[];
layout(location = 0) out vec3 e_world[];
layout(location = 1) out vec3 e_normal[];
layout(location = 2) out vec2 e_uv[];
#if HAS_TANGENTS
layout(location = 3) in vec4 c_tangent[];
layout(location = 3) out vec4 e_tangent[];
#endif
#if HAS_UV1
layout(location = 4) in vec2 c_uv1[];
layout(location = 4) out vec2 e_uv1[];
#endif
#if HAS_OBJECT_NORMAL_MAP
layout(location = 5) in mat3 c_normal_matrix[];
layout(location = 5) out mat3 e_normal_matrix[];
#endif
#if HAS_SHADOWS
layout(location = 8) in float c_receives_shadows[];
layout(location = 8) out float e_receives_shadows[];
#endif

// The tessellation level of the edge from a to b (eye space).
float edge_level(vec3 a, vec3 b) {
    float top = min(material.displacement.y, float(gl_MaxTessGenLevel));
    vec4 ca = frame.view_proj * vec4(a, 1.0);
    vec4 cb = frame.view_proj * vec4(b, 1.0);
    if (ca.w <= 1e-6 || cb.w <= 1e-6) {
        return top;   // the edge reaches the eye's plane: as fine as allowed
    }
    vec2 pixels = (ca.xy / ca.w - cb.xy / cb.w) * 0.5 * frame.viewport.xy;
    return clamp(length(pixels) / material.displacement.z, 1.0, top);
}

void main() {
    e_world[gl_InvocationID] = c_world[gl_InvocationID];
    e_normal[gl_InvocationID] = c_normal[gl_InvocationID];
    e_uv[gl_InvocationID] = vec2(c_uv_s[gl_InvocationID], c_uv_t[gl_InvocationID]);
#if HAS_TANGENTS
    e_tangent[gl_InvocationID] = c_tangent[gl_InvocationID];
#endif
#if HAS_UV1
    e_uv1[gl_InvocationID] = c_uv1[gl_InvocationID];
#endif
#if HAS_OBJECT_NORMAL_MAP
    e_normal_matrix[gl_InvocationID] = c_normal_matrix[gl_InvocationID];
#endif
#if HAS_SHADOWS
    e_receives_shadows[gl_InvocationID] = c_receives_shadows[gl_InvocationID];
#endif
    if (gl_InvocationID == 0) {
        // Outer level i belongs to the edge opposite corner i.
        float l0 = edge_level(c_world[1], c_world[2]);
        float l1 = edge_level(c_world[2], c_world[0]);
        float l2 = edge_level(c_world[0], c_world[1]);
        gl_TessLevelOuter[0] = l0;
        gl_TessLevelOuter[1] = l1;
        gl_TessLevelOuter[2] = l2;
        gl_TessLevelInner[0] = max(l0, max(l1, l2));
    }
}
