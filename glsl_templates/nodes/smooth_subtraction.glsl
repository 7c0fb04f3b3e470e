#include "nodes/smooth_union.glsl"
// smooth_subtraction: a minus b, blended: smooth_max(a, -b).
float op_smooth_subtraction(float a, float b, float k) {
    return -op_smooth_union(-a, b, k);
}
