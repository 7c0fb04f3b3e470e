#ifndef PROCSDF_NODES_SMOOTH_UNION_GLSL
#define PROCSDF_NODES_SMOOTH_UNION_GLSL
// smooth_union: polynomial smooth minimum over blend radius k; k = 0 is the sharp union.
float op_smooth_union(float a, float b, float k) {
    if (k <= 0.0) {
        return min(a, b);
    }
    float h = clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return b + (a - b) * h - k * h * (1.0 - h);
}

#endif  // PROCSDF_NODES_SMOOTH_UNION_GLSL
