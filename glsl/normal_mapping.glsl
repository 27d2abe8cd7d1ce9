// Tangent-space and object-space normal mapping, after the lecture's bump shader.
//
// The tangent frame (T, B, N): T points along increasing u, N is the surface normal, and the
// bitangent is rebuilt from the MikkTSpace handedness sign,
//     B = w * cross(N, T),
// exactly as the MikkTSpace standard says (no re-orthogonalisation). B points image-up, so
// maps are "green up" (OpenGL-style); DirectX-style maps set green_down.

// normalize(v) where v has a direction in f32, `fallback` where it has none. normalize(0) is
// NaN, and a vector with |v| <= 1e-18 has a squared length that is denormal or 0 (a device
// may flush it), so those get the fallback the caller states: the unperturbed normal, say.
// Interpolated vectors reach 0 in practice: opposite vertex normals or tangents meeting
// across a seam, a filtered normal map between opposite texels.
vec3 safe_normalize(vec3 v, vec3 fallback) {
    float l2 = dot(v, v);
    return l2 > 1e-36 ? v * inversesqrt(l2) : fallback;
}

// Moves a world-space vector into tangent space: the lecture's
//     x_ts = (x·T, x·B, x·N)
// i.e. multiplication by the transpose of the TBN matrix.
vec3 to_tangent_space(vec3 x, vec3 t, vec3 b, vec3 n) {
    return vec3(dot(x, t), dot(x, b), dot(x, n));
}

// B = w * cross(N, T)
vec3 bitangent(vec3 n, vec3 t, float w) {
    return w * cross(n, t);
}

// Decodes a normal-map texel into a unit normal:
//     n = 2 * texel - 1
// The texel must come from a UNORM view: an sRGB view would decode 0.5 to 0.214. A texel
// with no direction (the exact middle, which filtering between opposite texels or a 16-bit
// map can give) decodes to 0: the caller falls back to its unperturbed normal.
vec3 decode_normal(vec3 texel) {
    return safe_normalize(2.0 * texel - 1.0, vec3(0.0));
}

// Octahedral decoding (Cigolle et al. 2014): the square [-1, 1]^2 folded onto the octahedron
// |x| + |y| + |z| = 1; the corners beyond |x| + |y| = 1 are the lower half. Not normalised.
vec3 octahedral_decode(vec2 p) {
    vec3 v = vec3(p, 1.0 - abs(p.x) - abs(p.y));
    float t = max(-v.z, 0.0);
    v.xy += vec2(v.x >= 0.0 ? -t : t, v.y >= 0.0 ? -t : t);
    return v;
}

// The encodings (scene::normal_encoding): 0 xyz; 1 two-channel (BC5-style) maps store only
// x, y and z is rebuilt,  z = sqrt(1 - x^2 - y^2);  2 octahedral. And the convention that
// bites real users: DirectX maps store -y ("green down").
// Not normalised: tangent_to_world normalises the mapped normal, as MikkTSpace decodes it.
vec3 decode_normal_map(vec3 texel, bool green_down, int encoding) {
    vec3 n = 2.0 * texel - 1.0;
    if (encoding == 1) {
        n.z = sqrt(max(1.0 - dot(n.xy, n.xy), 0.0));
    } else if (encoding == 2) {
        n = octahedral_decode(n.xy);
    }
    if (green_down) {
        n.y = -n.y;
    }
    return n;
}

// Tangent space -> world:  n' = x·T + y·B + z·N
// Where that has no direction (a zero tangent-space normal, or T and B zero, as across a
// mirrored seam's midpoint, with z = 0) the surface keeps N; where N has none either (only a
// degenerate mesh gets there), +z: some direction, and finite.
vec3 tangent_to_world(vec3 n_ts, vec3 t, vec3 b, vec3 n) {
    return safe_normalize(n_ts.x * t + n_ts.y * b + n_ts.z * n, safe_normalize(n, vec3(0.0, 0.0, 1.0)));
}
