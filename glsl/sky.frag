#version 450
// The sky pass: the environment cube map seen along each pixel's view ray.

#include "bindings.glsl"

layout(location = 0) in vec2 in_ndc;
#include "output.glsl"

void main() {
    // The point on the near plane (depth 1 with reversed Z) under this pixel, relative to
    // the eye: the direction of the pixel's view ray.
    vec2 v_ndc = AT_SAMPLE(in_ndc);   // at the sample shaded (bindings.glsl)
    vec4 near = frame.inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 dir = normalize(near.xyz / near.w);
    vec3 c = MAP_TEXTURE(environment_map, dir).rgb;
    write_output(vec4(c, 1.0));
}
