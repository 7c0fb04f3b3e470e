#ifndef PROCSDF_BVH_GLSL
#define PROCSDF_BVH_GLSL
#include "common.glsl"
// Culling by a bounding-volume hierarchy of boxes and spheres over the scene's bounded objects
// (built on the CPU, core/src/bounds.cpp). A point visits a subtree only when its bounds are
// nearer than the nearest distance found so far, so most objects are never evaluated. The distance returned
// is the one the whole union would give wherever the fields are exact distances; where they are
// bounds it is still a bound (a skipped object lies farther than it).
//
// The walk needs no stack: nodes are in depth-first order, so the next node is i + 1 when node
// i is entered and its skip link when it is pruned or a leaf. (A stack is a private array
// indexed at run time, which lavapipe keeps in memory per invocation.) It visits children in a
// fixed order rather than nearer first; the object found nearest by the last query, evaluated
// before the walk, gives it a tight distance to prune against from the root on.

// Supplied by the generated scene: the node count, each node's two texels (its box's
// frame-relative centre and its code, floatBitsToInt of .w; its box's half-size and the radius
// of its sphere about the same centre), and one object's distance. A node's code is -1 - object
// for a leaf, and for an inner node the node after its subtree; a leaf's is the next node.
int scene_bvh_size();
void scene_bvh_node(int node, out vec4 box_center, out vec4 box_half);
float scene_object_distance(int object, vec3 p0);

// The object the last query found nearest. Sphere tracing asks about points a step apart along
// a ray, whose nearest object seldom changes. Only the order of evaluation depends on it, not
// the minimum.
int bvh_last_nearest = -1;

// A lower bound of the distance from p to anything in a node: the larger of its sphere's and its
// box's (Euclidean).
float bvh_lower_distance(vec3 p, vec4 box_center, vec4 box_half) {
    vec3 q = abs(p - box_center.xyz);
    return max(length(q) - box_half.w, length(max(q - box_half.xyz, 0.0)));
}

void bvh_closest(vec3 p, inout SceneHit hit) {
    if (bvh_last_nearest >= 0) {
        float d = scene_object_distance(bvh_last_nearest, p);
        if (d < hit.distance) {
            hit.distance = d;
            hit.object = bvh_last_nearest;
        }
    }
    int end = scene_bvh_size();
    int node = 0;
    // Two loops: the inner one walks down to the next leaf that can be nearer (or past the end),
    // an iteration per node tested; the outer one evaluates that leaf's object. lavapipe runs
    // every branch of a loop's body for all lanes (masked, whether any lane takes it or not), so
    // with one loop every node visited paid for an object's evaluation: grid_thousand took
    // 1.2x as long.
    do {
        int code = 0;
        while (node < end) {
            vec4 box_center, box_half;
            scene_bvh_node(node, box_center, box_half);
            code = floatBitsToInt(box_center.w);
            if (bvh_lower_distance(p, box_center, box_half) >= hit.distance) {
                node = code < 0 ? node + 1 : code;
            } else if (code < 0) {
                break;
            } else {
                node = node + 1;
            }
        }
        if (node < end) {
            int object = -1 - code;
            if (object != bvh_last_nearest) {
                float d = scene_object_distance(object, p);
                if (d < hit.distance) {
                    hit.distance = d;
                    hit.object = object;
                }
            }
            node = node + 1;
        }
    } while (node < end);
    if (hit.object >= 0) {
        bvh_last_nearest = hit.object;
    }
}

#endif  // PROCSDF_BVH_GLSL
