// Texture coordinates per map: the corresponder step of the lecture's texture mapping.
// Each map picks a uv set and applies its own transform before the sampler's wrap mode:
//     uv' = R(theta) * (uv * scale) + offset

vec2 map_uv(int kind, vec2 uv0, vec2 uv1) {
    UvTransform t = material.uv[kind];
    vec2 uv = t.rotation_set.z > 0.5 ? uv1 : uv0;
    vec2 s = uv * t.scale_offset.xy;
    vec2 r = vec2(t.rotation_set.x * s.x - t.rotation_set.y * s.y, t.rotation_set.y * s.x + t.rotation_set.x * s.y);
    return r + t.scale_offset.zw;
}
