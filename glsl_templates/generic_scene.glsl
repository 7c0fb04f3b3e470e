#include "interface.glsl"
#include "common.glsl"
#include "bounds.glsl"
// The generic program's tables (GeneratorOptions::generic, generator.h): one kernel text for every
// scene made of built-in node and material types. The scene is data in the parameter block's
// last array, `generic`: a structural edit writes new data, and the kernel (its SPIR-V, its
// pipeline, lavapipe's compiled code) stays the same. core/src/generic_program.h describes the
// array's texels and defines every GENERIC_* constant; the generator writes them before this
// file (GENERIC_BASE: the array's first texel in the block's texel view). The interpreter is
// generic_interpreter.glsl.

uvec4 generic_words(int texel) {
    return texelFetch(param_texels, GENERIC_BASE + texel);
}

vec4 generic_vec4(int texel) {
    return uintBitsToFloat(generic_words(texel));
}

int generic_normal_object(int hit_object) {
    return (generic_words(0).z & GENERIC_FLAG_HIT_OBJECT_NORMALS) != 0u ? hit_object : -1;
}

void generic_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {
    if ((generic_words(0).z & GENERIC_FLAG_SCENE_BOUNDS) != 0u) {
        ray_bounds_interval(origin, direction, generic_vec4(1), generic_vec4(2), generic_vec4(3), t_enter, t_exit);
    } else {
        t_enter = 0.0;
        t_exit = INFINITY;
    }
}

// The object table's texel of `object`: material type, first texel of its values, light.
uvec4 generic_object(int object) {
    return generic_words(int(generic_words(4).x) + object);
}

bool generic_is_object(int object) {
    return object >= 0 && object < int(generic_words(0).x);
}

int generic_light_count() {
    return int(generic_words(0).y);
}

SphereLight generic_light(int index) {
    if (index < 0 || index >= generic_light_count()) {
        return SphereLight(vec3(0.0), 0.0, vec3(0.0), -1);
    }
    int at = int(generic_words(4).y) + 2 * index;
    vec4 sphere = generic_vec4(at);
    uvec4 second = generic_words(at + 1);
    return SphereLight(sphere.xyz, sphere.w, uintBitsToFloat(second.xyz), int(second.w));
}

int generic_light_of_object(int object) {
    return generic_is_object(object) ? int(generic_object(object).z) : -1;
}

void generic_meet_planes(vec3 origin, vec3 direction, float footprint, float min_distance, inout float t_near,
                         inout float t_surface, inout int object, inout bool outside) {
    uvec4 tables = generic_words(4);
    for (int i = 0; i < int(tables.w); ++i) {
        int at = int(tables.z) + 2 * i;
        meet_plane(generic_vec4(at), int(generic_words(at + 1).x), origin, direction, footprint, min_distance,
                   t_near, t_surface, object, outside);
    }
}

// From the object record at `pc` on, the first object that a lane of the subgroup needs: its
// index, the texel after its last instruction, whether this lane takes it, and `pc` at its first
// instruction; false at the program's end. A lane takes an object where `only` is -1 or the
// object, and its bounding sphere is nearer than `nearest` (a plane: where planes are asked
// for). lavapipe runs a loop's body once more with no lane in it, so the objects skipped are
// skipped here, where an iteration costs two fetches and a sphere test, and not in the
// interpreter's loop over instructions, where it costs every case of its switch.
bool generic_next_object(inout int pc, vec3 p0, bool planes, int only, float nearest, out int object, out int end,
                         out bool taking) {
    bool found = false;
    for (;;) {
        uvec4 opened = generic_words(pc);
        vec4 sphere = generic_vec4(pc + 1);
        object = int(opened.x);
        end = int(opened.y);
        taking = false;
        if (opened.x == GENERIC_END_OF_OBJECTS) {
            break;
        }
        taking = (only < 0 || only == object) &&
                 (sphere.w >= 0.0 ? length(p0 - sphere.xyz) - sphere.w < nearest : planes || sphere.w != GENERIC_PLANE);
        pc += 2;
        if (subgroupAny(taking)) {
            found = true;
            break;
        }
        pc = end;
    }
    return found;
}
