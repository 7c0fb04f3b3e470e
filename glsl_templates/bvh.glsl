#ifndef PROCSDF_BVH_GLSL
#define PROCSDF_BVH_GLSL
#include "bounds.glsl"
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

// The node after `node` (whose code is `code`) in a walk: the next in depth-first order when the
// walk enters it or it is a leaf, else past its subtree.
int bvh_next(int node, int code, bool entered) {
    return entered || code < 0 ? node + 1 : code;
}

// A lower bound of the distance from p to anything in a node: the larger of its sphere's and its
// box's (Euclidean).
float bvh_lower_distance(vec3 p, vec4 box_center, vec4 box_half) {
    vec3 q = abs(p - box_center.xyz);
    return max(length(q) - box_half.w, length(max(q - box_half.xyz, 0.0)));
}

// The ray's candidates: before the march (and again where their list ends) the tracer asks the
// hierarchy once for the leaves whose bounds the ray meets (bvh_gather_ray), and each point of
// the march then tests those few rather than walking the tree. An object whose bounds the ray
// never enters cannot be hit along it, so leaving it out of the minimum is safe: it only lets
// the steps be longer. The list holds the BVH_RAY_SLOTS leaves the ray enters first, sorted by
// where it enters them; when more meet the ray, the list is good up to where the first one left
// out begins, and the tracer gathers again there (scene_ray_window). Slots are read and written
// with constant indices only (loops the compiler unrolls), so they stay in registers. Four: every
// slot costs every test and every point of the march, and on grid_thousand four were 1.14x faster
// than eight, also seen along its rows, where more leaves meet a ray (docs/PERFORMANCE.md).
const int BVH_RAY_SLOTS = 4;
int bvh_ray_count = -1;  // -1: no list; a point walks the whole hierarchy
int bvh_ray_leaf[BVH_RAY_SLOTS];
float bvh_ray_enter[BVH_RAY_SLOTS];

// The leaves whose bounds (box and sphere, each grown by max(margin_min, margin_slope * t) at
// the node's far side) the ray origin + t * direction meets within [t_start, t_end]. Returns
// how far along the ray the list holds every object that can be met: t_end, or where the first
// leaf left out begins. When that is not past t_start (more than BVH_RAY_SLOTS leaves meet the
// ray at one point), there is no list and points walk the hierarchy: it returns INFINITY.
float bvh_gather_ray(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min,
                     float margin_slope) {
    for (int s = 0; s < BVH_RAY_SLOTS; ++s) {
        bvh_ray_leaf[s] = -1;
        bvh_ray_enter[s] = INFINITY;
    }
    int count = 0;
    float window_end = t_end;
    int end = scene_bvh_size();
    int node = 0;
    while (node < end) {
        vec4 box_center, box_half;
        scene_bvh_node(node, box_center, box_half);
        int code = floatBitsToInt(box_center.w);
        float far = dot(box_center.xyz - origin, direction) + box_half.w;
        float margin = max(margin_min, margin_slope * far);
        float t_enter, t_exit;
        ray_bounds_interval(origin, direction, vec4(box_center.xyz, box_half.w + margin), box_center,
                            vec4(box_half.xyz + margin, 0.0), t_enter, t_exit);
        t_enter = max(t_enter, t_start);
        bool meets = !(t_enter > min(t_exit, window_end));
        int leaf = node;
        node = bvh_next(node, code, meets);
        if (!meets || code >= 0) {
            continue;
        }
        // Insert the leaf by where the ray enters it; the one pushed off the end (if any) is
        // where the list stops holding.
        float key = t_enter;
        for (int s = 0; s < BVH_RAY_SLOTS; ++s) {
            if (key < bvh_ray_enter[s]) {
                int swap_leaf = bvh_ray_leaf[s];
                float swap_key = bvh_ray_enter[s];
                bvh_ray_leaf[s] = leaf;
                bvh_ray_enter[s] = key;
                leaf = swap_leaf;
                key = swap_key;
            }
        }
        if (leaf >= 0) {
            window_end = min(window_end, key);
        }
        count = min(count + 1, BVH_RAY_SLOTS);
    }
    if (window_end <= t_start) {
        bvh_ray_count = -1;
        return INFINITY;
    }
    bvh_ray_count = count;
    return window_end;
}

// Slot k's leaf (a select per slot, no indexing at run time).
int bvh_ray_slot(int k) {
    int leaf = -1;
    for (int s = 0; s < BVH_RAY_SLOTS; ++s) {
        if (s == k) {
            leaf = bvh_ray_leaf[s];
        }
    }
    return leaf;
}

// Two loops: the inner one finds the next object that can be nearer (an iteration per node or
// slot tested), the outer one evaluates it, from one place: the object found nearest by the
// last query first. lavapipe runs every branch of a loop's body for all lanes (masked, whether
// any lane takes it or not), so with one loop every node visited paid for an object's
// evaluation (docs/PERFORMANCE.md). Each place that evaluates is one more copy of every object's
// code to compile.
void bvh_closest(vec3 p, inout SceneHit hit) {
    bool listed = bvh_ray_count >= 0;
    int end = listed ? bvh_ray_count : scene_bvh_size();
    int next = 0;  // the next slot of the ray's list, or node of the walk
    int object = bvh_last_nearest;
    for (;;) {
        if (object >= 0) {
            float d = scene_object_distance(object, p);
            if (d < hit.distance) {
                hit.distance = d;
                hit.object = object;
            }
        }
        object = -1;
        while (next < end) {
            vec4 box_center, box_half;
            scene_bvh_node(listed ? bvh_ray_slot(next) : next, box_center, box_half);
            int code = floatBitsToInt(box_center.w);
            bool leaf = code < 0;
            bool nearer = bvh_lower_distance(p, box_center, box_half) < hit.distance &&
                          !(leaf && -1 - code == bvh_last_nearest);
            next = bvh_next(next, code, listed || nearer);
            if (nearer && leaf) {
                object = -1 - code;
                break;
            }
        }
        if (object < 0) {
            break;
        }
    }
    if (hit.object >= 0) {
        bvh_last_nearest = hit.object;
    }
}

#endif  // PROCSDF_BVH_GLSL
