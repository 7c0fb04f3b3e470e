#include "common.glsl"
// emissive: a light that emits color x strength on its outer side and reflects nothing.
ScatterResult emissive_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float strength) {
    ScatterResult r;
    r.emission = inside ? vec3(0.0) : color * strength;
    r.direction = normal;
    r.weight = vec3(0.0);
    r.scattered = false;
    return r;
}
