// Environment mapping: reflection and refraction of a cube map, weighted by Fresnel.

// Schlick's approximation:  F = F0 + (1 - F0)(1 - cos)^5,  F0 = ((ior - 1)/(ior + 1))^2
float schlick_fresnel(float cos_theta, float ior) {
    float f0 = (ior - 1.0) / (ior + 1.0);
    f0 *= f0;
    return f0 + (1.0 - f0) * pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
}

#if HAS_ENVIRONMENT
// Reflection:  I += s · F · env(reflect(-v, n))
vec3 environment_reflect(vec3 color, vec3 n, vec3 v, float ior, float strength) {
    float f = schlick_fresnel(dot(n, v), ior);
    return color + strength * f * texture(environment_map, reflect(-v, n)).rgb;
}

// Refraction:  I = (1 - s) I + s (F env(r) + (1 - F) env(t)),  t = refract(-v, n, 1/ior)
vec3 environment_refract(vec3 color, vec3 n, vec3 v, float ior, float strength) {
    float f = schlick_fresnel(dot(n, v), ior);
    vec3 t = refract(-v, n, 1.0 / ior);
    vec3 seen = f * texture(environment_map, reflect(-v, n)).rgb + (1.0 - f) * texture(environment_map, t).rgb;
    return mix(color, seen, strength);
}
#endif
