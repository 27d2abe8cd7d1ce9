#version 450
// The shadow pass: casters' positions into one layer of a light's map (a cascade, a cube
// face, a spot light's map). Depth only; masked casters also pass their uvs on to
// shadow.frag, which discards where they are see-through.

#include "bindings.glsl"
#define OBJECTS_MODEL_ONLY
#include "objects.glsl"

layout(location = LOCATION_POSITION) in vec3 in_position;
#if SHADOW_MASKED
layout(location = LOCATION_UV) in vec2 in_uv;
layout(location = 2) out vec2 v_uv;
#if HAS_UV1
layout(location = LOCATION_UV1) in vec2 in_uv1;
layout(location = 4) out vec2 v_uv1;
#endif
#endif

// The layer's projection: eye space -> the map's clip space (depth 0 at its near plane).
layout(push_constant) uniform ShadowPass {
    mat4 view_proj;
} pass;

void main() {
    gl_Position = pass.view_proj * vec4(eye_position(in_position), 1.0);
#if SHADOW_MASKED
    v_uv = in_uv;
#if HAS_UV1
    v_uv1 = in_uv1;
#endif
#endif
}
