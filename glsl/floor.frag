#version 450
// The floor shader of the benchmarks: the same geometry and passes as a real variant, but one
// texture fetch and no lighting — the cheapest a frame can be.

#include "bindings.glsl"

layout(location = 2) VARYING vec2 v_uv;   // floor.vert's

#include "output.glsl"

void main() {
#if HAS_DIFFUSE_MAP
    vec3 c = texture(diffuse_map, v_uv).rgb;
#else
    vec3 c = material.diffuse_color.rgb;
#endif
    write_output(vec4(c, 1.0));
}
