#version 450
// The numerical-stability harness (`lamina stress`): evaluates the shading functions of the
// very include files main.frag uses, one input record per invocation, so their f32 results
// can be checked against f64 twins on the CPU (src/stress/). MATHS_ONLY leaves out what
// needs the material, samplers or derivatives; each such wrapper is a thin shell around a
// pure function evaluated here (bump_surface_gradient around surface_gradient_normal, ...).
//
// Records: pc.stride vec4s of input per invocation, two vec4s of output. pc.function picks
// the function; its F_* numbers are defines from the Rust side (src/stress/functions.rs).

#define MATHS_ONLY 1
#define HAS_ENVIRONMENT 0
#include "constants.glsl"
#include "normal_mapping.glsl"
#include "lighting.glsl"
#include "bump_mapping.glsl"
#include "environment.glsl"
#include "uv.glsl"

// parallax.glsl's height field: D(uv) = scale (1 - h(uv)) with an analytic h in [0, 1]
// (two crossed sinusoids), the same closed form as the f64 twin.
float harness_parallax_scale;
float parallax_depth(vec2 uv, vec2 dx, vec2 dy) {
    float h = 0.5 + 0.25 * sin(6.2831853 * 3.0 * uv.x) + 0.25 * cos(6.2831853 * 2.0 * uv.y);
    return harness_parallax_scale * (1.0 - h);
}
#include "parallax.glsl"
#include "shadow.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = STRESS_INPUTS_BINDING) readonly buffer Inputs {
    vec4 data[];
} inputs;

layout(std430, set = 0, binding = STRESS_OUTPUTS_BINDING) writeonly buffer Outputs {
    vec4 data[];
} outputs;

layout(push_constant) uniform Push {
    uint count;      // records in this dispatch
    uint function;   // F_*
    uint stride;     // vec4s per input record (1..8)
} pc;

vec4 arg(uint base, uint k) {
    return k < pc.stride ? inputs.data[base + k] : vec4(0.0);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    uint base = i * pc.stride;
    vec4 a = arg(base, 0u), b = arg(base, 1u), c = arg(base, 2u), d = arg(base, 3u);
    vec4 e = arg(base, 4u), f = arg(base, 5u), g = arg(base, 6u);
    vec4 r0 = vec4(0.0), r1 = vec4(0.0);
    switch (pc.function) {
    case F_DECODE_NORMAL:
        r0.xyz = decode_normal(a.xyz);
        break;
    case F_DECODE_NORMAL_MAP: {
        uint flags = uint(a.w);
        r0.xyz = decode_normal_map(a.xyz, (flags & 1u) != 0u, int(flags >> 1));
        break;
    }
    case F_TANGENT_TO_WORLD:
        // a: interpolated N and the handedness w; b: interpolated T; c: the tangent-space normal.
        r0.xyz = tangent_to_world(c.xyz, b.xyz, bitangent(a.xyz, b.xyz, a.w), a.xyz);
        break;
    case F_TO_TANGENT_SPACE:
        r0.xyz = to_tangent_space(a.xyz, b.xyz, c.xyz, d.xyz);
        break;
    case F_LAMBERT:
        r0.xyz = lambert(a.xyz, b.xyz, c.xyz, d.xyz);
        break;
    case F_PHONG:
        r0.xyz = phong_specular(a.xyz, b.xyz, c.xyz, d.xyz, d.w, e.xyz);
        break;
    case F_BLINN_PHONG:
        r0.xyz = blinn_phong_specular(a.xyz, b.xyz, c.xyz, d.xyz, d.w, e.xyz);
        break;
    case F_GLOSS_TO_EXPONENT:
        r0.x = gloss_to_exponent(a.x);
        break;
    case F_FRESNEL:
        r0.x = schlick_fresnel(a.x, a.y);
        break;
    case F_REFLECT_REFRACT:
        r0.xyz = reflection_direction(a.xyz, b.xyz);
        r1.xyz = refraction_direction(a.xyz, b.xyz, b.w);
        break;
    case F_ATTENUATION:
        r0.x = attenuation(a.xyz, a.w);
        break;
    case F_SPOT_CONE:
        r0.x = spot_cone(a.xyz, b.xyz, c.xy);
        break;
    case F_UV_TRANSFORM:
        r0.xy = uv_transform(a.xy, b, a.zw);
        break;
    case F_BUMP_DIFFERENCES:
        r0.xyz = bump_from_differences(a.x, a.y, a.z);
        break;
    case F_SURFACE_GRADIENT:
        // a.xyz s, b.xyz t, c.xyz n, (a.w, b.w) and (c.w, d.x) the uv derivatives in texels,
        // d.yz the height's derivatives, d.w k.
        r0.xyz = surface_gradient_normal(a.xyz, b.xyz, c.xyz, vec2(a.w, b.w), vec2(c.w, d.x), d.yz, d.w);
        break;
    case F_PARALLAX:
        // a.xy uv0, a.z mode, b.xyz v, c the material's parallax parameters.
        harness_parallax_scale = c.x;
        r0.xyz = parallax_hit(a.xy, b.xyz, int(a.z), c, vec2(0.0), vec2(0.0));
        break;
    case F_PARALLAX_SELF_SHADOW:
        // a.xy uv, a.z the hit's depth, b.xyz l, c the parallax parameters.
        harness_parallax_scale = c.x;
        r0.x = parallax_self_shadow(a.xy, a.z, b.xyz, c, vec2(0.0), vec2(0.0));
        break;
    case F_SHADOW_RECEIVER: {
        // a..d the projection's columns, e.x the texel size, f the params, g.xyz p, then
        // n in (e.yzw).
        vec3 s;
        vec2 slope;
        float bias;
        bool front = shadow_receiver(mat4(a, b, c, d), e.x, f, g.xyz, e.yzw, s, slope, bias);
        r0 = vec4(s, bias);
        r1.xyz = vec3(slope, front ? 1.0 : 0.0);
        break;
    }
    default:
        r0 = vec4(uintBitsToFloat(0x7fc00000u));   // an unknown function: NaN, never passes
        break;
    }
    outputs.data[2u * i] = r0;
    outputs.data[2u * i + 1u] = r1;
}
