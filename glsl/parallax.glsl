// Parallax mapping: where the view ray meets the height field below the surface.
//
// The height field lives in the tangent frame with uv as its horizontal units: the surface
// point of height h(uv) (the height map's texel, bright = high; a depth map is read as
// 1 - texel) lies
//     D(uv) = scale * (1 - h(uv))
// below the surface. With v the unit direction to the eye in the tangent frame (v.z > 0), the
// view ray entering the surface at uv0 is, at depth d below it,
//     uv(d) = uv0 + d * P,        P = (-v.x, +v.y) / v.z
// (+v.y: the bitangent points image-up while v grows downward), and it meets the height field
// at the first d with d >= D(uv(d)). The modes approximate that d:
//   offset     uv0 + D(uv0) * (-v.x, +v.y): the offset is not divided by v.z ("offset
//              limiting"), so it stays bounded at grazing angles (and is most wrong there);
//   steep      march down in n layers (n blends from max_layers at grazing angles to
//              min_layers head-on) and stop at the first layer below the surface;
//   occlusion  the march, then secant (regula falsi) steps between the last two layers;
//   relief     the march, then bisection steps.
// Every height lookup uses the gradients of the entry uv, taken once before the march
// (textureGrad): inside the loop the derivatives are undefined (non-uniform control flow) and
// would jump where neighbouring pixels hit different layers.
//
// params: the material's (scale, min_layers, max_layers, refinement steps). With MATHS_ONLY
// (the harness `stress.comp`) the includer defines parallax_depth instead: an analytic
// height field in place of the map.

#ifndef MATHS_ONLY
// Where the height map is sampled for base uv `uv` (its own uv transform; rotation and
// mirroring are refused by validation, so directions in base uv stay directions).
vec2 parallax_map_uv(vec2 uv) {
#ifndef UBER
    if ((PLAIN_UV_MASK & (1u << MAP_BUMP)) != 0u) {
        return uv;
    }
#endif
    return map_uv(MAP_BUMP, uv, uv);
}

// D at base uv `uv`: the depth below the surface, in uv units.
float parallax_depth(vec2 uv, vec2 dx, vec2 dy) {
    float texel = textureGrad(bump_map, parallax_map_uv(uv), dx, dy).r;
    float h = material.params.z + material.params.w * texel;
    return material.parallax.x * (1.0 - h);
}
#endif

// The hit for the view direction v (tangent frame, unit, toward the eye) entering at uv0:
// the displaced uv (xy) and its depth below the surface (z). dx, dy: the height map's uv
// gradients at uv0.
vec3 parallax_hit(vec2 uv0, vec3 v, int mode, vec4 params, vec2 dx, vec2 dy) {
    float scale = params.x;
    // Below ~1.1 degrees from the tangent plane the ray is cut off there (P stays finite).
    float vz = max(v.z, 0.02);
    if (mode == PARALLAX_OFFSET) {
        float d = parallax_depth(uv0, dx, dy);
        return vec3(uv0 + d * vec2(-v.x, v.y), d);
    }
    vec2 p = vec2(-v.x, v.y) / vz;
    float layers = mix(params.z, params.y, vz);
    float step = scale / layers;
    // March: (d0, f0) the last point above the surface, (d1, f1) the first one below, with
    // f = d - D(uv(d)) (negative above the surface).
    float d0 = 0.0, d1 = 0.0;
    float f0 = -parallax_depth(uv0, dx, dy), f1 = f0;
    for (int i = 0; i < 256 && f1 < 0.0; ++i) {
        d0 = d1;
        f0 = f1;
        d1 = min(d1 + step, scale);
        f1 = d1 - parallax_depth(uv0 + d1 * p, dx, dy);
        if (d1 >= scale) {
            break;   // the deepest point: every D is at most scale, so f1 >= 0 here
        }
    }
    float d = d1;
    if (f0 < 0.0 && f1 >= 0.0 && mode != PARALLAX_STEEP) {
        int steps = int(params.w);
        for (int k = 0; k < steps; ++k) {
            // Regula falsi (occlusion) or bisection (relief) inside the bracket [d0, d1].
            float t = mode == PARALLAX_OCCLUSION ? f0 / (f0 - f1) : 0.5;
            float dm = mix(d0, d1, t);
            float fm = dm - parallax_depth(uv0 + dm * p, dx, dy);
            if (fm < 0.0) {
                d0 = dm;
                f0 = fm;
            } else {
                d1 = dm;
                f1 = fm;
            }
        }
        // The answer: the secant's root in the final bracket (occlusion), its midpoint (relief).
        d = mode == PARALLAX_OCCLUSION ? mix(d0, d1, f0 / min(f0 - f1, -1e-12)) : 0.5 * (d0 + d1);
    }
    return vec3(uv0 + d * p, d);
}

// Self-shadowing: how much of the light along l (tangent frame, unit, toward the light)
// reaches the point at uv and depth d (main.frag passes the height field's own depth there),
// from the height field between them. The ray up toward the light is sampled at n points; the
// light is hidden by how far the surface at any of them rises above the ray, full shadow at PARALLAX_PENUMBRA of the depth scale. The lights are
// ideal (a point or a direction), so the shadow is hard: the ramp only spreads its edge over
// a sliver of depth, so that neither the march's sampling nor the height map's last bits show
// as speckles on the bricks' own faces. (Tatarchuk's 2006 soft shadow, which this replaced,
// weighted each occluder down by its distance and darkened fully only at a quarter of the
// depth scale: against exact hard shadows the grooves came out lit; FLIP on `parallax` at
// 512x384 fell from 0.0405 to 0.0315 with the hard form.)
const float PARALLAX_PENUMBRA = 1.0 / 64.0;
float parallax_self_shadow(vec2 uv, float d, vec3 l, vec4 params, vec2 dx, vec2 dy) {
    if (l.z <= 0.0 || d <= 0.0) {
        return 1.0;   // the light is below the surface (n.l handles it) or the hit is on top
    }
    vec2 q = vec2(l.x, -l.y) / max(l.z, 0.02);
    int n = int(mix(params.z, params.y, l.z));
    float above = 0.0;
    for (int k = 1; k <= n; ++k) {
        float s = d * float(k) / float(n);
        // How far the surface there rises above the ray (ray depth minus surface depth).
        above = max(above, (d - s) - parallax_depth(uv + s * q, dx, dy));
    }
    return 1.0 - clamp(above / (PARALLAX_PENUMBRA * params.x), 0.0, 1.0);
}
