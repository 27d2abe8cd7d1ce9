// Bump mapping: perturbing the normal from a height field h(u, v).
//
// Each method is a pure function of its differences or derivatives, and a wrapper that takes
// those from the height map (left out with MATHS_ONLY: the harness `stress.comp` has no
// samplers and no derivatives).

// Texel-space central differences, along the tangent frame:
//     du = h(x+1) - h(x-1),  dv likewise (per texel)
//     n_ts = normalize(-k·du/2, +k·dv/2, 1)
// (+ for v because B points image-up while v grows downward). With the same k this equals
// the normal map derived from the same height by central differences.
vec3 bump_from_differences(float du, float dv, float k) {
    return normalize(vec3(-k * 0.5 * du, k * 0.5 * dv, 1.0));
}

// Surface gradient from screen-space derivatives (Mikkelsen, "Bump Mapping Unparametrized
// Surfaces on the GPU"): no tangents needed.
//     s = dP/dx, t = dP/dy, r1 = t x n, r2 = n x s, det = s · r1
//     grad = sign(det) (dh/dx r1 + dh/dy r2),   n' = normalize(|det| n - grad)
// The height H is in texel units; k · (world size of one texel), estimated from the same
// derivatives (duv_x, duv_y: the uv derivatives in texels), scales its gradient to world
// units so k means the same as in bump_from_differences. The scale multiplies the
// derivatives of H (dh = (dH/dx, dH/dy)), not H itself, so its own variation across the
// screen adds no spurious slope.
//
// n' is homogeneous in (s, t) (det, grad both scale by their square), so s and t are first
// divided by their largest component: a far, tiny triangle's derivatives (1e-20) would
// otherwise underflow det and the normalisation to 0 (inf, NaN). Without derivatives (a
// degenerate pixel) the surface keeps n.
vec3 surface_gradient_normal(vec3 s, vec3 t, vec3 n, vec2 duv_x, vec2 duv_y, vec2 dh, float k) {
    vec3 m = max(abs(s), abs(t));
    float largest = max(m.x, max(m.y, m.z));
    if (!(largest > 0.0)) {
        return n;
    }
    s /= largest;
    t /= largest;
    float texels_per_pixel = max(length(duv_x) + length(duv_y), 1e-8);
    float world_per_texel = (length(s) + length(t)) / texels_per_pixel;
    vec3 r1 = cross(t, n);
    vec3 r2 = cross(n, s);
    float det = dot(s, r1);
    vec3 grad = sign(det) * k * world_per_texel * (dh.x * r1 + dh.y * r2);
    return safe_normalize(abs(det) * n - grad, n);
}

#ifndef MATHS_ONLY
vec3 bump_texel_differences(sampler2D height, vec2 uv, float k) {
    vec2 texel = 1.0 / vec2(textureSize(height, 0));
    float du = textureLod(height, uv + vec2(texel.x, 0.0), 0.0).r - textureLod(height, uv - vec2(texel.x, 0.0), 0.0).r;
    float dv = textureLod(height, uv + vec2(0.0, texel.y), 0.0).r - textureLod(height, uv - vec2(0.0, texel.y), 0.0).r;
    return bump_from_differences(du, dv, k);
}

vec3 bump_surface_gradient(sampler2D height, vec2 uv, float k, vec3 world_pos, vec3 n) {
    vec2 size = vec2(textureSize(height, 0));
    float h = MAP_TEXTURE(height, uv).r;
    return surface_gradient_normal(dFdx(world_pos), dFdy(world_pos), n, dFdx(uv) * size, dFdy(uv) * size,
                                   vec2(dFdx(h), dFdy(h)), k);
}
#endif
