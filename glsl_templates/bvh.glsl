#ifndef PROCSDF_BVH_GLSL
#define PROCSDF_BVH_GLSL
#include "common.glsl"
// Culling by a bounding-volume hierarchy of spheres over the scene's bounded objects (built on
// the CPU, core/src/bounds.cpp). A point visits a subtree only when its sphere is nearer than
// the nearest distance found so far, nearer child first, so most objects are never evaluated.
// The distance returned is the one the whole union would give wherever the fields are exact
// distances; where they are bounds it is still a bound (a skipped object lies farther than it).

// Supplied by the generated scene: node spheres (frame-relative centre, radius), node links
// (the second child, or -1 - object for a leaf), and one object's distance.
vec4 scene_bvh_sphere(int node);
int scene_bvh_link(int node);
float scene_object_distance(int object, vec3 p0);

// The tree is balanced (depth ceil(log2 objects)), and a path pushes at most one node per level.
const int BVH_STACK_SIZE = 32;

float bvh_lower_distance(int node, vec3 p) {
    vec4 s = scene_bvh_sphere(node);
    return length(p - s.xyz) - s.w;
}

void bvh_closest(vec3 p, inout SceneHit hit) {
    if (bvh_lower_distance(0, p) >= hit.distance) {
        return;
    }
    int stack[BVH_STACK_SIZE];
    int size = 0;
    int node = 0;
    for (;;) {
        int link = scene_bvh_link(node);
        if (link < 0) {
            int object = -1 - link;
            float d = scene_object_distance(object, p);
            if (d < hit.distance) {
                hit.distance = d;
                hit.object = object;
            }
        } else {
            int near = node + 1;
            int far = link;
            float near_d = bvh_lower_distance(near, p);
            float far_d = bvh_lower_distance(far, p);
            if (far_d < near_d) {
                int swap_node = near;
                near = far;
                far = swap_node;
                float swap_d = near_d;
                near_d = far_d;
                far_d = swap_d;
            }
            if (near_d < hit.distance) {
                if (far_d < hit.distance && size < BVH_STACK_SIZE) {
                    stack[size] = far;
                    ++size;
                }
                node = near;
                continue;
            }
        }
        // The nearest pending subtree that can still hold something nearer.
        node = -1;
        while (size > 0) {
            --size;
            int candidate = stack[size];
            if (bvh_lower_distance(candidate, p) < hit.distance) {
                node = candidate;
                break;
            }
        }
        if (node < 0) {
            break;
        }
    }
}

#endif  // PROCSDF_BVH_GLSL
