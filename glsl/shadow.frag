#version 450
// The shadow pass of alpha-tested casters: a texel of the map is covered only where the
// surface is, so a fence's shadow has its holes. The opacity is the main pass's
// (surface.glsl), against the same cutoff.

#include "bindings.glsl"
#include "uv.glsl"

layout(location = 2) in vec2 v_uv;
#if HAS_UV1
layout(location = 4) in vec2 v_uv1;
#endif

#include "surface.glsl"

void main() {
    surface_uv0 = v_uv;
    vec3 albedo;
    if (surface_opacity(albedo) < material.emission_color.a) {
        discard;
    }
}
