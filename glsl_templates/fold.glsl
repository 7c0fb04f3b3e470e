#ifndef PROCSDF_FOLD_GLSL
#define PROCSDF_FOLD_GLSL
#include "nodes/smooth_union.glsl"
// One step of a fold evaluated from the parameter block (a pruned fold, core/src/fold_pruning.h):
// the value so far `acc` takes element value `d` by the step's operation, smooth over k (k = 0:
// the sharp one, to the bit). The codes are FoldOp's: 0 a union, 1 an intersection, 2 acc minus d.
float fold_step(float acc, float d, float op, float k) {
    if (op == 0.0) {
        return op_smooth_union(acc, d, k);
    }
    if (op == 1.0) {
        return -op_smooth_union(-acc, -d, k);
    }
    return -op_smooth_union(-acc, d, k);
}

#endif  // PROCSDF_FOLD_GLSL
