// The lecture's local illumination terms, one function each. Vectors are unit length and
// in one common space (tangent space when a normal map is bound, world space otherwise).

// Lambert diffuse:  L_d * k_d * max(0, n·l)
vec3 lambert(vec3 n, vec3 l, vec3 kd, vec3 Ld) {
    return Ld * kd * max(dot(n, l), 0.0);
}

// Phong specular, as in the lecture's fragment shader:
//     L_s * k_s * max(0, r·v)^alpha,   r = reflect(-l, n)
// One guard: no highlight when the light is behind the surface (n·l <= 0), so light
// cannot leak through to the dark side.
vec3 phong_specular(vec3 n, vec3 l, vec3 v, vec3 ks, float alpha, vec3 Ls) {
    if (dot(n, l) <= 0.0) {
        return vec3(0.0);
    }
    vec3 r = reflect(-l, n);
    return Ls * ks * pow(max(dot(r, v), 0.0), alpha);
}

// Ambient:  L_a * k_a
vec3 ambient(vec3 ka, vec3 La) {
    return La * ka;
}
