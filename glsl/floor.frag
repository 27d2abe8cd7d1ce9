#version 450
// The floor shader of the benchmarks: the same geometry and passes as a real variant, but one
// texture fetch and no lighting — the cheapest a frame can be.

#include "bindings.glsl"

layout(location = 2) in vec2 in_uv;   // floor.vert's

#include "output.glsl"

void main() {
#if HAS_DIFFUSE_MAP
    vec2 v_uv = AT_SAMPLE(in_uv);   // at the sample shaded (bindings.glsl)
    vec3 c = MAP_TEXTURE(diffuse_map, v_uv).rgb;
#else
    vec3 c = material.diffuse_color.rgb;
#endif
    write_output(vec4(c, 1.0));
}
