#include "interface.glsl"
#include "common.glsl"
#include "sampler.glsl"
// The material-test kernel: exercises the material of object 0 in a fixed frame (normal +z) so
// tests can hold its sampling to its pdf. probe_points[0] = (wo, inside ? 1 : 0).
//   view 0 (sample): invocation i draws one direction from independent hashed random numbers and
//     writes (direction, pdf) to probe_points[1 + 2i] and (weight, scattered ? 1 : 0) to [2 + 2i].
//   view 1 (evaluate): invocation i reads wi from probe_points[1 + i].xyz and writes
//     (f_cos, pdf) there.

void main() {
    scene_load_params();
    uint i = gl_WorkGroupID.x * 64u + gl_LocalInvocationIndex;
    if (i >= push.probe_count) {
        return;
    }
    vec3 normal = vec3(0.0, 0.0, 1.0);
    vec3 wo = probe_points[0].xyz;
    bool inside = probe_points[0].w > 0.5;
    if (push.view == 0u) {
        uint h = hash_u32(i * 4u + 0x51ed270bu);
        vec4 u;
        for (uint d = 0u; d < 4u; ++d) {
            h = hash_u32(h + d);
            u[d] = u32_to_unit_float(h);
        }
        ScatterResult r = scatter_material(0, vec3(0.0), normal, wo, inside, u);
        probe_points[1u + 2u * i] = vec4(r.direction, r.pdf);
        probe_points[2u + 2u * i] = vec4(r.weight, r.scattered ? 1.0 : 0.0);
    } else {
        MaterialEval e = evaluate_material(0, vec3(0.0), normal, wo, probe_points[1u + i].xyz, inside);
        probe_points[1u + i] = vec4(e.f_cos, e.pdf);
    }
}
