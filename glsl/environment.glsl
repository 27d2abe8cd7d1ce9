// Environment mapping: reflection and refraction of a cube map, weighted by Fresnel.

// Schlick's approximation:  F = F0 + (1 - F0)(1 - cos)^5,  F0 = ((ior - 1)/(ior + 1))^2
float schlick_fresnel(float cos_theta, float ior) {
    float f0 = (ior - 1.0) / (ior + 1.0);
    f0 *= f0;
    return f0 + (1.0 - f0) * pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
}

// The mirror direction of the view vector v (unit, toward the eye):  r = reflect(-v, n)
vec3 reflection_direction(vec3 v, vec3 n) {
    return reflect(-v, n);
}

// The transmitted direction (Snell, entering a medium of index ior from air):
//     t = refract(-v, n, 1/ior)
vec3 refraction_direction(vec3 v, vec3 n, float ior) {
    return refract(-v, n, 1.0 / ior);
}

#if HAS_ENVIRONMENT
// Reflection:  I += s · F · env(r)
vec3 environment_reflect(vec3 color, vec3 n, vec3 v, float ior, float strength) {
    float f = schlick_fresnel(dot(n, v), ior);
    return color + strength * f * MAP_TEXTURE(environment_map, reflection_direction(v, n)).rgb;
}

// Refraction:  I = (1 - s) I + s (F env(r) + (1 - F) env(t))
vec3 environment_refract(vec3 color, vec3 n, vec3 v, float ior, float strength) {
    float f = schlick_fresnel(dot(n, v), ior);
    vec3 seen = f * MAP_TEXTURE(environment_map, reflection_direction(v, n)).rgb
        + (1.0 - f) * MAP_TEXTURE(environment_map, refraction_direction(v, n, ior)).rgb;
    return mix(color, seen, strength);
}
#endif
