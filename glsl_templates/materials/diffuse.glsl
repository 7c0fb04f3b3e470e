#ifndef PROCSDF_MATERIALS_DIFFUSE_GLSL
#define PROCSDF_MATERIALS_DIFFUSE_GLSL
#include "sampling.glsl"
// diffuse: Lambertian reflection, f = color / pi, with cosine-weighted sampling (pdf = cos / pi),
// so a sampled direction's weight f cos / pdf is exactly color.
ScatterResult diffuse_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color) {
    ScatterResult r;
    r.emission = vec3(0.0);
    r.direction = sample_cosine_hemisphere(normal, u.xy);
    r.weight = color;
    r.pdf = max(dot(r.direction, normal), 0.0) / PI;
    r.scattered = true;
    r.specular = false;
    return r;
}

MaterialEval diffuse_evaluate(vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color) {
    float c = max(dot(wi, normal), 0.0);
    return MaterialEval(color * (c / PI), c / PI);
}

#endif  // PROCSDF_MATERIALS_DIFFUSE_GLSL
