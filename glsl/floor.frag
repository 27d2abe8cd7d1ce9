#version 450
// The floor shader of the benchmarks: the same geometry and passes as a real variant, but one
// texture fetch and no lighting — the cheapest a frame can be.

#include "bindings.glsl"

layout(location = 0, component = 3) in float v_uv_s;   // main.vert's packed uv
layout(location = 1, component = 3) in float v_uv_t;

#include "output.glsl"

void main() {
#if HAS_DIFFUSE_MAP
    vec3 c = texture(diffuse_map, vec2(v_uv_s, v_uv_t)).rgb;
#else
    vec3 c = material.diffuse_color.rgb;
#endif
    write_output(vec4(c, 1.0));
}
