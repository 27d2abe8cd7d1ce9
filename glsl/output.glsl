// The fragment outputs. Every frame writes the sRGB colour target (the hardware encodes
// linear -> sRGB on store). The frame that is read back also writes an exact float copy
// (LINEAR_OUTPUT = 1), so non-finite values can be counted per pixel and an EXR written,
// without every timed frame paying 16 more bytes a pixel.

layout(location = 0) out vec4 out_color;
#if LINEAR_OUTPUT
layout(location = 1) out vec4 out_linear;
#endif

void write_output(vec4 c) {
#if DEBUG_INJECT_NAN
    // Test hook (RenderOptions::debug_inject_nan): NaN in the 4 leftmost columns.
    if (gl_FragCoord.x < 4.0) {
        c = vec4(uintBitsToFloat(0x7fc00000u));
    }
#endif
    out_color = c;
#if LINEAR_OUTPUT
    out_linear = c;
#endif
}
