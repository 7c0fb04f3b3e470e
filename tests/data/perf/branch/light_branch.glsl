// type primitive
// name LightBranch
// float_params threshold
/// heavy_branch.glsl's unit sphere without its branch: the baseline it is measured against.
// default threshold 100
// range threshold 10 1000
// exact
float LightBranch(in vec3 p, in float threshold) {
    return length(p) - 1.0;
}
