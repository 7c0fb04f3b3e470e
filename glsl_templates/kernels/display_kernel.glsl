// The display kernel: turns the accumulation image (rgb = sum of samples, a = their count) into
// the 8-bit picture a window shows. It is the GPU twin of encode_srgb8 (core/src/image_io.cpp):
// the same exposure, the same filmic curve, the same sRGB encoding, so a screenshot of the viewer
// matches the PNG that `procsdf render` writes (tests/test_display.cpp holds the two together).
// Self-contained on purpose: the presenter compiles it alone, with none of the scene's templates.

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D accumulation;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D display;

layout(push_constant) uniform DisplayPush {
    ivec2 size;         // pixels to convert (the accumulation image's size)
    float exposure_scale;  // exp2(exposure), computed on the host as encode_srgb8 does
    uint tonemap;       // 0 = clamp, 1 = filmic
    uint encode_srgb;   // 0 when the target already encodes sRGB on write
} display_push;

// Narkowicz's fit of the ACES reference transform, per channel (as in image_io.cpp).
float display_filmic(float x) {
    const float a = 2.51, b = 0.03, c = 2.43, d = 0.59, e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0, 1.0);
}

float display_encode(float linear) {
    if (isnan(linear) || isinf(linear)) {
        linear = 0.0;
    }
    float v = linear * display_push.exposure_scale;
    v = display_push.tonemap == 1u ? display_filmic(max(v, 0.0)) : clamp(v, 0.0, 1.0);
    if (display_push.encode_srgb == 0u) {
        return v;
    }
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, display_push.size))) {
        return;
    }
    vec4 acc = imageLoad(accumulation, pixel);
    // Black where nothing has accumulated yet, as Renderer::read_image gives.
    vec3 mean = acc.a > 0.0 ? acc.rgb / acc.a : vec3(0.0);
    imageStore(display, pixel, vec4(display_encode(mean.r), display_encode(mean.g),
                                    display_encode(mean.b), 1.0));
}
