#version 450
// The floor's vertex shader: positions and uvs in, the uv alone out. floor.frag reads nothing
// else, and on a CPU rasteriser every attribute passed on costs a plane equation per triangle
// (the million-triangle benchmark's floor went from 101 to 96 ms with one instead of three).

#define OBJECTS_MODEL_ONLY
#include "bindings.glsl"
#include "objects.glsl"

layout(location = LOCATION_POSITION) in vec3 in_position;
layout(location = LOCATION_UV) in vec2 in_uv;

layout(location = 2) out vec2 v_uv;

void main() {
    gl_Position = frame.view_proj * vec4(eye_position(in_position), 1.0);
    v_uv = in_uv;
}
