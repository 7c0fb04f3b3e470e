#include "generic_scene.glsl"
#include "nodes/similarity.glsl"
// The generic program's interpreter: the scene's distance from the program in the block's array
// `generic` (core/src/generic_program.h describes the program and defines every GENERIC_*
// constant; the generator writes them before this file). Two functions come from the node
// table, written by the generator after this file: a node type's value, and a binary operation
// that takes a placed primitive at once.
float generic_node_value(uint code, vec3 point, vec4 t1, vec4 t2, float s0, float s1, float value);
float generic_combine_value(uint code, float s0, float d, float value);

// The stacks below hold as many distances and nested chains as the generator allows.
#if GENERIC_DISTANCES != 8 || GENERIC_NESTED_CHAINS != 5
#error "generic_interpreter.glsl: the stacks' depths differ from the generator's"
#endif

// lavapipe runs both sides of every branch, and each texel fetch is a call: every iteration of
// the instructions' loop costs every case of the node switch and the same six fetches, so the
// generator writes as few instructions as the graph allows, and an object's record is read once,
// outside that loop. A loop's body also runs once more, masked, after its last lane has left it:
// the objects skipped are skipped in a loop of their own (generic_next_object), and the objects'
// loop tests for more at its end.
// p0 is the frame-relative point, p1 the same point in the world.
SceneHit generic_scene_field(vec3 p0, vec3 p1, bool planes, int only) {
    SceneHit hit = SceneHit(INFINITY, -1);
    // The stacks, top first: distances, and points (chains of transforms).
    float s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0, s5 = 0.0, s6 = 0.0, s7 = 0.0;
    vec3 q0 = p1, q1 = p1, q2 = p1, q3 = p1, q4 = p1, q5 = p1;
    // Every lane of a subgroup runs the same instruction: lavapipe (and a GPU) runs each case
    // of the switch that any lane is at, so lanes at different instructions would each pay
    // for all. An object is skipped only where no lane needs it; a lane that did not, takes
    // no part in its result (`taking`).
    int pc = int(generic_words(0).w);
    int object, end;
    bool taking;
    if (generic_next_object(pc, p0, planes, only, hit.distance, object, end, taking)) {
        bool more;
        do {
            q0 = p1;
            for (;;) {
                uvec4 op = generic_words(pc);
                vec4 t1 = generic_vec4(pc + 1), t2 = generic_vec4(pc + 2);  // a primitive's parameters
                vec4 t3 = generic_vec4(pc + 3), t4 = generic_vec4(pc + 4), t5 = generic_vec4(pc + 5);  // a move
                pc += int(op.y >> 8);
                uint code = op.x & 255u, effect = op.y & 3u, move = (op.y >> 2) & 7u;
                float value = uintBitsToFloat(op.z), scale = uintBitsToFloat(op.w);
                // The point: the one on top, or a chain's move of it (PUSH_POINT, a placed primitive).
                vec3 from = (move & GENERIC_MOVE_FROM_FRAME) != 0u ? p0 : q0;
                vec3 point = (move & GENERIC_MOVE_SHIFT) != 0u    ? from + t3.xyz
                             : (move & GENERIC_MOVE_MATRIX) != 0u ? apply_similarity(from, t3, t4, t5)
                                                                  : q0;
                if (code >= GENERIC_FIRST_NODE) {
                    float v = generic_node_value(code, point, t1, t2, s0, s1, value) * scale;
                    if (effect == GENERIC_EFFECT_COMBINE_WITH) {  // a binary operation takes the primitive at once
                        v = generic_combine_value(op.x >> 16, s0, v, value);
                    } else if (effect == GENERIC_EFFECT_PUSH) {
                        s7 = s6; s6 = s5; s5 = s4; s4 = s3; s3 = s2; s2 = s1; s1 = s0;
                    } else if (effect == GENERIC_EFFECT_COMBINE) {  // the top two become one
                        s1 = s2; s2 = s3; s3 = s4; s4 = s5; s5 = s6; s6 = s7;
                    }
                    s0 = v;
                } else if (code == GENERIC_PUSH_POINT) {
                    q5 = q4; q4 = q3; q3 = q2; q2 = q1; q1 = q0; q0 = point;
                } else {  // GENERIC_POP_POINT
                    q0 = q1; q1 = q2; q2 = q3; q3 = q4; q4 = q5;
                    s0 *= scale;
                }
                if (pc >= end) {
                    break;
                }
            }
            if (taking && s0 < hit.distance) {
                hit.distance = s0;
                hit.object = object;
            }
            more = generic_next_object(pc, p0, planes, only, hit.distance, object, end, taking);
        } while (more);
    }
    return hit;
}
