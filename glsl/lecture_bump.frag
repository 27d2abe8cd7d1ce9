#version 450
// The lecture's bump-mapping fragment shader, ported to Vulkan GLSL 450:
//     I = sum_i [ L_d k_d max(0, n·l_i) + L_s k_s max(0, r_i·v)^alpha ] + L_a k_a
// with n decoded from the normal map (n = 2*texel - 1) in tangent space.

#include "bindings.glsl"
#include "normal_mapping.glsl"
#include "lighting.glsl"

layout(location = 0) in vec2 in_uv;
#if !HAS_NORMAL_MAP
layout(location = 1) in vec3 in_normal;
#endif
layout(location = 2) in vec3 in_view;
#if NUM_DIRECTIONAL > 0
layout(location = 3) in vec3 in_light[NUM_DIRECTIONAL];
#endif

#include "output.glsl"

void main() {
    // The inputs at the sample shaded (bindings.glsl: the same unless every sample is shaded).
    vec2 v_uv = AT_SAMPLE(in_uv);
#if !HAS_NORMAL_MAP
    vec3 v_normal = AT_SAMPLE(in_normal);
#endif
    vec3 v_view = AT_SAMPLE(in_view);
#if HAS_NORMAL_MAP
    vec3 n = decode_normal(MAP_TEXTURE(normal_map, v_uv).rgb);
#else
    vec3 n = normalize(v_normal);
#endif
    vec3 v = normalize(v_view);
    // k_d = diffuse colour x diffuse map; k_a = ambient colour x the same texel, so ambient
    // light is tinted by the surface's albedo as the diffuse light is.
    vec3 albedo = vec3(1.0);
#if HAS_DIFFUSE_MAP
    albedo = MAP_TEXTURE(diffuse_map, v_uv).rgb;
#endif
    vec3 kd = material.diffuse_color.rgb * albedo;
    vec3 ka = material.ambient_color.rgb * albedo;
    vec3 ks = material.specular_color.rgb;
    float alpha = material.specular_color.w;
    vec3 color = ambient(ka, frame.ambient_light.rgb);
#if NUM_DIRECTIONAL > 0
    for (int i = 0; i < NUM_DIRECTIONAL; ++i) {
        vec3 l = normalize(AT_SAMPLE(in_light[i]));
        color += lambert(n, l, kd, frame.lights[i].diffuse.rgb);
        color += phong_specular(n, l, v, ks, alpha, frame.lights[i].specular.rgb);
    }
#endif
    write_output(vec4(color, 1.0));
}
