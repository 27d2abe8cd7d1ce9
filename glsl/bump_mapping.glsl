// Bump mapping: perturbing the normal from a height field h(u, v).

// Texel-space central differences, along the tangent frame:
//     dh/du = (h(x+1) - h(x-1)) / 2,  dh/dv likewise (per texel)
//     n_ts = normalize(-k·dh/du, +k·dh/dv, 1)
// (+ for v because B points image-up while v grows downward). With the same k this equals
// the normal map derived from the same height by central differences.
vec3 bump_texel_differences(sampler2D height, vec2 uv, float k) {
    vec2 texel = 1.0 / vec2(textureSize(height, 0));
    float du = textureLod(height, uv + vec2(texel.x, 0.0), 0.0).r - textureLod(height, uv - vec2(texel.x, 0.0), 0.0).r;
    float dv = textureLod(height, uv + vec2(0.0, texel.y), 0.0).r - textureLod(height, uv - vec2(0.0, texel.y), 0.0).r;
    return normalize(vec3(-k * 0.5 * du, k * 0.5 * dv, 1.0));
}

// Surface gradient from screen-space derivatives (Mikkelsen, "Bump Mapping Unparametrized
// Surfaces on the GPU"): no tangents needed.
//     s = dP/dx, t = dP/dy, r1 = t x n, r2 = n x s, det = s · r1
//     grad = sign(det) (dh/dx r1 + dh/dy r2),   n' = normalize(|det| n - grad)
// The height H is in texel units; k · (world size of one texel), estimated from the same
// derivatives, scales its gradient to world units so k means the same as in
// bump_texel_differences. The scale multiplies the derivatives of H (not H itself), so its
// own variation across the screen adds no spurious slope.
vec3 bump_surface_gradient(sampler2D height, vec2 uv, float k, vec3 world_pos, vec3 n) {
    vec3 s = dFdx(world_pos);
    vec3 t = dFdy(world_pos);
    vec2 size = vec2(textureSize(height, 0));
    vec2 duv_x = dFdx(uv) * size;
    vec2 duv_y = dFdy(uv) * size;
    float texels_per_pixel = max(length(duv_x) + length(duv_y), 1e-8);
    float world_per_texel = (length(s) + length(t)) / texels_per_pixel;
    float h = texture(height, uv).r;
    vec3 r1 = cross(t, n);
    vec3 r2 = cross(n, s);
    float det = dot(s, r1);
    vec3 grad = sign(det) * k * world_per_texel * (dFdx(h) * r1 + dFdy(h) * r2);
    return normalize(abs(det) * n - grad);
}
