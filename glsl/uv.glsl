// Texture coordinates per map: the corresponder step of the lecture's texture mapping.
// Each map picks a uv set and applies its own transform before the sampler's wrap mode:
//     uv' = R(theta) * (uv * scale) + offset

//
// (Pure maths first, the material lookup after it: with MATHS_ONLY defined, as in the
// numerical-stability harness `stress.comp`, only the maths is compiled.)

// uv' = R(theta) (uv * scale) + offset, with rotation = (cos theta, sin theta).
vec2 uv_transform(vec2 uv, vec4 scale_offset, vec2 rotation) {
    vec2 s = uv * scale_offset.xy;
    vec2 r = vec2(rotation.x * s.x - rotation.y * s.y, rotation.y * s.x + rotation.x * s.y);
    return r + scale_offset.zw;
}

#ifndef MATHS_ONLY
vec2 map_uv(int kind, vec2 uv0, vec2 uv1) {
    UvTransform t = material.uv[kind];
    return uv_transform(t.rotation_set.z > 0.5 ? uv1 : uv0, t.scale_offset, t.rotation_set.xy);
}
#endif
