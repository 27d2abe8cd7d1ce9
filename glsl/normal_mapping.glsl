// Tangent-space and object-space normal mapping, after the lecture's bump shader.
//
// The tangent frame (T, B, N): T points along increasing u, N is the surface normal, and the
// bitangent is rebuilt from the MikkTSpace handedness sign,
//     B = w * cross(N, T),
// exactly as the MikkTSpace standard says (no re-orthogonalisation). B points image-up, so
// maps are "green up" (OpenGL-style); DirectX-style maps set green_down.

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
// The texel must come from a UNORM view: an sRGB view would decode 0.5 to 0.214.
vec3 decode_normal(vec3 texel) {
    return normalize(2.0 * texel - 1.0);
}

// The conventions that bite real users: DirectX maps store -y ("green down"); two-channel
// (BC5-style) maps store only x, y and z is rebuilt:  z = sqrt(1 - x^2 - y^2).
// Not normalised: tangent_to_world normalises the mapped normal, as MikkTSpace decodes it.
vec3 decode_normal_map(vec3 texel, bool green_down, bool two_channel) {
    vec3 n = 2.0 * texel - 1.0;
    if (two_channel) {
        n.z = sqrt(max(1.0 - dot(n.xy, n.xy), 0.0));
    }
    if (green_down) {
        n.y = -n.y;
    }
    return n;
}

// Tangent space -> world:  n' = x·T + y·B + z·N
vec3 tangent_to_world(vec3 n_ts, vec3 t, vec3 b, vec3 n) {
    return normalize(n_ts.x * t + n_ts.y * b + n_ts.z * n);
}
