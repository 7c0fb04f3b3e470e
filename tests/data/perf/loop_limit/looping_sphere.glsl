// type primitive
// name LoopingSphere
// float_params iterations
/// A unit sphere whose distance also runs a loop of `iterations` steps that add nothing to it.
/// With enough of them an invocation passes lavapipe's limit on loop iterations (see
/// glsl_templates/kernels/render_kernel.glsl), which tests/test_long_renders.cpp checks is
/// reported.
// default iterations 1
// range iterations 0 100000
// exact
float LoopingSphere(in vec3 p, in float iterations) {
    float x = 0.0;
    for (int i = 0; i < int(iterations); ++i) {
        x += 1e-30 * float(i & 7);
    }
    return length(p) - 1.0 + 1e-30 * x;
}
