#include "nodes/smooth_union.glsl"
// smooth_intersection: the smooth maximum, -smooth_min(-a, -b).
float op_smooth_intersection(float a, float b, float k) {
    return -op_smooth_union(-a, -b, k);
}
