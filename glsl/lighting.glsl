// The lecture's local illumination terms, one function each. Vectors are unit length and in
// one common space.

// Lambert diffuse:  L_d * k_d * max(0, n·l)
vec3 lambert(vec3 n, vec3 l, vec3 kd, vec3 Ld) {
    return Ld * kd * max(dot(n, l), 0.0);
}

// The highlight's falloff  max(0, c)^alpha. GLSL leaves pow(0, y <= 0) undefined: alpha = 0
// (a material may say shininess 0) takes the limit along alpha -> 0, a constant 1.
float spec_power(float c, float alpha) {
    return alpha > 0.0 ? pow(max(c, 0.0), alpha) : 1.0;
}

// Phong specular, as in the lecture's fragment shader:
//     L_s * k_s * max(0, r·v)^alpha,   r = reflect(-l, n)
// One guard: no highlight when the light is behind the surface (n·l <= 0).
vec3 phong_specular(vec3 n, vec3 l, vec3 v, vec3 ks, float alpha, vec3 Ls) {
    if (dot(n, l) <= 0.0) {
        return vec3(0.0);
    }
    vec3 r = reflect(-l, n);
    return Ls * ks * spec_power(dot(r, v), alpha);
}

// Blinn-Phong specular, as in the equation:
//     L_s * k_s * max(0, h·n)^alpha,   h = normalize(l + v)
// One more guard: l = -v (the light exactly behind the surface point as seen from the eye,
// which a normal map can make pass the n·l test) has no half vector: no highlight, where
// normalize(0) would give NaN.
vec3 blinn_phong_specular(vec3 n, vec3 l, vec3 v, vec3 ks, float alpha, vec3 Ls) {
    vec3 h = l + v;
    float h2 = dot(h, h);
    if (dot(n, l) <= 0.0 || h2 < 1e-12) {
        return vec3(0.0);
    }
    h *= inversesqrt(h2);
    return Ls * ks * spec_power(dot(h, n), alpha);
}

// Ambient:  L_a * k_a
vec3 ambient(vec3 ka, vec3 La) {
    return La * ka;
}

// Light map, the lecture's "pre-computed incident flux": light baked into a texture arrives
// at the surface and is reflected diffusely, so it adds  k_d * L_map  (no n·l: the bake
// already accounted for the angle of incidence).
vec3 baked_light(vec3 kd, vec3 L_map) {
    return kd * L_map;
}

// Distance attenuation of point and spot lights:  g = 1 / (k_c + k_l d + k_q d^2)
float attenuation(vec3 k, float d) {
    return 1.0 / max(k.x + k.y * d + k.z * d * d, 1e-6);
}

// Spot cone: 1 inside the inner half-angle, 0 outside the outer, smooth (Hermite) in
// between; written out because smoothstep is undefined when inner == outer.
float spot_cone(vec3 spot_dir, vec3 l, vec2 cos_inner_outer) {
    float c = dot(-l, spot_dir);
    float t = clamp((c - cos_inner_outer.y) / max(cos_inner_outer.x - cos_inner_outer.y, 1e-6), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Gloss texel g in [0, 1] -> Phong exponent:  alpha = 2^(11 g), i.e. 1 ... 2048.
float gloss_to_exponent(float g) {
    return exp2(11.0 * g);
}
