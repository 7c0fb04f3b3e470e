// type primitive
// name HeavyBranch
// float_params threshold
/// A unit sphere, and a branch of 300 sines and cosines that no invocation takes (no point lies
/// beyond x = threshold). It measures what a branch costs that no lane takes: see
/// docs/PERFORMANCE.md. light_branch.glsl is the same sphere without the branch.
// default threshold 100
// range threshold 10 1000
// exact
float HeavyBranch(in vec3 p, in float threshold) {
    float d = length(p) - 1.0;
    if (p.x > threshold) {
        float x = p.x;
#define HEAVY_STEP x = sin(x * 1.0001) + cos(x * 0.9997);
#define HEAVY_TEN HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP HEAVY_STEP
        HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN
        HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN
        HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN HEAVY_TEN
        d += 1e-9 * x;
    }
    return d;
}
