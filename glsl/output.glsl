// The fragment outputs. Every frame writes the sRGB colour target (the hardware encodes
// linear -> sRGB on store). The frame that is read back writes one more output at
// location 1 (AUX_OUTPUT), so the non-finite values of the shader's exact output can be
// counted per pixel without every timed frame paying for it:
//   1: a one-byte flag, 1 where any channel is NaN or infinite (what every render counts);
//   2: the exact float copy, for an EXR or a test that reads the linear values.
// Blended pipelines blend the flag with MAX, so a flagged pixel stays flagged under a later
// blended fragment, as a NaN in the float copy stays NaN through the "over" blend.

layout(location = 0) out vec4 out_color;
#if AUX_OUTPUT == 1
layout(location = 1) out float out_nonfinite;
#elif AUX_OUTPUT == 2
layout(location = 1) out vec4 out_linear;
#endif

void write_output(vec4 c) {
#if DEBUG_INJECT_NAN
    // Test hook (RenderOptions::debug_inject_nan): NaN in the 4 leftmost columns of the
    // image, DEBUG_INJECT_NAN columns of drawn pixels (more where supersampled).
    if (gl_FragCoord.x < float(DEBUG_INJECT_NAN)) {
        c = vec4(uintBitsToFloat(0x7fc00000u));
    }
#endif
    out_color = c;
#if AUX_OUTPUT == 1
    out_nonfinite = (any(isnan(c)) || any(isinf(c))) ? 1.0 : 0.0;
#elif AUX_OUTPUT == 2
    out_linear = c;
#endif
}
