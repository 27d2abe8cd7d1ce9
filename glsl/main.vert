#version 450
#extension GL_EXT_control_flow_attributes : require
// lamina's general vertex shader: world-space position, normal and (when a map needs them)
// the tangent frame and the second uv set. Lighting happens per fragment in world space, so
// every normal source (tangent-space map, object-space map, bump) and every light type share
// one path. The lecture's tangent-space version is lecture_bump.vert.

#include "bindings.glsl"
#include "objects.glsl"

layout(location = LOCATION_POSITION) in vec3 in_position;
layout(location = LOCATION_NORMAL) in vec3 in_normal;
layout(location = LOCATION_UV) in vec2 in_uv;
#if HAS_TANGENTS
layout(location = LOCATION_TANGENT) in vec4 in_tangent;   // xyz: tangent, w: handedness (+1 / -1)
#endif
#if HAS_UV1
layout(location = LOCATION_UV1) in vec2 in_uv1;
#endif

// The uv travels in the fourth components of the position's and the normal's slots: a
// varying costs a whole 4-component slot in the rasterizer (per vertex, and per triangle for
// its plane equations), so 12 floats fill 3 slots, not 4. Interpolation is per component:
// the values are exactly those of separate varyings.
layout(location = 0) out vec3 v_world;
layout(location = 0, component = 3) out float v_uv_s;
layout(location = 1) out vec3 v_normal;
layout(location = 1, component = 3) out float v_uv_t;
#if HAS_TANGENTS
layout(location = 3) out vec4 v_tangent;
#endif
#if HAS_UV1
layout(location = 4) out vec2 v_uv1;
#endif
#if HAS_OBJECT_NORMAL_MAP
layout(location = 5) flat out mat3 v_normal_matrix;   // the object's, for object-space normals
#endif
#if HAS_SHADOWS
layout(location = 8) flat out float v_receives_shadows;
#endif
#if FLAT_LIGHTS
layout(location = FLAT_LIGHTS_LOCATION) flat out vec4 v_flat[FLAT_SLOTS];   // bindings.glsl
#endif
#if FLAT_SHADOWS
// Light slot k's shadow uniforms into its flat slots from b (m projections).
void flat_shadow_slot(int k, int b, int m) {
    [[unroll]] for (int c = 0; c < 4; ++c) {
        if (c < m) {
            mat4 vp = frame.shadows[k].view_proj[c];
            v_flat[b + 4 * c] = vp[0];
            v_flat[b + 4 * c + 1] = vp[1];
            v_flat[b + 4 * c + 2] = vp[2];
            v_flat[b + 4 * c + 3] = vp[3];
        }
    }
    v_flat[b + 4 * m] = frame.shadows[k].texel;
    v_flat[b + 4 * m + 1] = frame.shadows[k].params;
    v_flat[b + 4 * m + 2] = frame.shadows[k].splits;
}
#define FLAT_SHADOW_SLOT(k) flat_shadow_slot(k, FLAT_SHADOW_BASE_##k, FLAT_SHADOW_MATRICES(k))
#endif

void main() {
    vec3 world = eye_position(in_position);   // eye space: the eye is the origin
    gl_Position = frame.view_proj * vec4(world, 1.0);
    v_world = world;
    v_normal = mat3(in_normal_matrix) * in_normal;
    v_uv_s = in_uv.x;
    v_uv_t = in_uv.y;
#if HAS_OBJECT_NORMAL_MAP
    v_normal_matrix = mat3(in_normal_matrix);
#endif
#if HAS_SHADOWS
    v_receives_shadows = in_normal_matrix[3][0];
#endif
#if HAS_TANGENTS
    // A mirroring transform (negative determinant) flips cross(N, T), so the handedness sign
    // flips with it to keep B pointing along the texture's up.
    v_tangent = vec4(mat3(in_model) * in_tangent.xyz, in_tangent.w * in_normal_matrix[3][3]);
#endif
#if HAS_UV1
    v_uv1 = in_uv1;
#endif
#if FLAT_LIGHTS
    // The slots of bindings.glsl, light by light.
    vec3 ambient = frame.ambient_light.rgb;
    [[unroll]] for (int i = 0; i < NUM_DIRECTIONAL; ++i) {
        Light l = frame.lights[i];
        vec3 w = i == 0 ? ambient : vec3(0.0);
        v_flat[3 * i] = vec4(l.direction.xyz, w.r);
        v_flat[3 * i + 1] = vec4(l.diffuse.rgb, w.g);
        v_flat[3 * i + 2] = vec4(l.specular.rgb, w.b);
    }
    [[unroll]] for (int i = 0; i < NUM_POINT + NUM_SPOT; ++i) {
        Light l = frame.lights[NUM_DIRECTIONAL + i];
        bool spot = i >= NUM_POINT;
        int s = spot ? FLAT_SPOT_SLOT + 5 * (i - NUM_POINT) : FLAT_POINT_SLOT + 3 * i;
        v_flat[s] = vec4(l.position.xyz, l.attenuation.x);
        v_flat[s + 1] = vec4(l.diffuse.rgb, l.attenuation.y);
        v_flat[s + 2] = vec4(l.specular.rgb, l.attenuation.z);
        if (spot) {
            v_flat[s + 3] = vec4(l.direction.xyz, l.cone.x);
            v_flat[s + 4] = vec4(l.cone.y, 0.0, 0.0, 0.0);
        }
    }
#if NUM_DIRECTIONAL == 0
    v_flat[FLAT_AMBIENT_SLOT] = vec4(ambient, 0.0);
#endif
#endif
#if FLAT_SHADOWS
    v_flat[FLAT_VIEW_FORWARD_SLOT] = frame.view_forward;
    if (FLAT_SHADOW_SIZE(0) > 0) {
        FLAT_SHADOW_SLOT(0);
    }
    if (FLAT_SHADOW_SIZE(1) > 0) {
        FLAT_SHADOW_SLOT(1);
    }
    if (FLAT_SHADOW_SIZE(2) > 0) {
        FLAT_SHADOW_SLOT(2);
    }
    if (FLAT_SHADOW_SIZE(3) > 0) {
        FLAT_SHADOW_SLOT(3);
    }
    if (FLAT_SHADOW_SIZE(4) > 0) {
        FLAT_SHADOW_SLOT(4);
    }
    if (FLAT_SHADOW_SIZE(5) > 0) {
        FLAT_SHADOW_SLOT(5);
    }
    if (FLAT_SHADOW_SIZE(6) > 0) {
        FLAT_SHADOW_SLOT(6);
    }
    if (FLAT_SHADOW_SIZE(7) > 0) {
        FLAT_SHADOW_SLOT(7);
    }
#endif
}
