#ifndef PROCSDF_MATERIALS_DIFFUSE_GLSL
#define PROCSDF_MATERIALS_DIFFUSE_GLSL
#include "sampling.glsl"
// diffuse: Lambertian reflection with cosine-weighted sampling, so f * cos / pdf = color.
ScatterResult diffuse_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color) {
    ScatterResult r;
    r.emission = vec3(0.0);
    r.direction = sample_cosine_hemisphere(normal, u.xy);
    r.weight = color;
    r.scattered = true;
    return r;
}

#endif  // PROCSDF_MATERIALS_DIFFUSE_GLSL
