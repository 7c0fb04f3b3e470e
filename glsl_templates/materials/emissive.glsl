#include "common.glsl"
// emissive: a light. It emits color x strength from its outer side and reflects nothing.
ScatterResult emissive_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float strength) {
    ScatterResult r;
    r.emission = inside ? vec3(0.0) : color * strength;
    r.direction = normal;
    r.weight = vec3(0.0);
    r.pdf = 0.0;
    r.scattered = false;
    r.specular = true;
    return r;
}

MaterialEval emissive_evaluate(vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color, float strength) {
    return MaterialEval(vec3(0.0), 0.0);
}
