// Tangent-space normal mapping, after the lecture's bump shader.
//
// The tangent frame (T, B, N) at a vertex: T points along increasing u, N is the surface
// normal, and the bitangent is rebuilt in the shader from the MikkTSpace handedness sign,
//     B = w * cross(N, T),
// exactly as the MikkTSpace standard says (no re-orthogonalisation).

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

// Decodes a normal-map texel into a unit tangent-space normal:
//     n = 2 * texel - 1
// The texel must come from a UNORM view: an sRGB view would decode 0.5 to 0.214.
vec3 decode_normal(vec3 texel) {
    return normalize(2.0 * texel - 1.0);
}
