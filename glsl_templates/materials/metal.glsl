#include "sampling.glsl"
// metal: a perfect mirror tinted by color at roughness 0. Above 0, this first version perturbs
// the mirror direction by roughness times a uniform point in the unit ball ("fuzz"); directions
// that end up below the surface are absorbed, so it never creates energy. A microfacet (GGX)
// model replaces it.
vec3 uniform_in_unit_ball(vec3 u) {
    float z = 1.0 - 2.0 * u.x;
    float r = sqrt(max(0.0, 1.0 - z * z));
    float phi = 2.0 * PI * u.y;
    return pow(u.z, 1.0 / 3.0) * vec3(r * cos(phi), r * sin(phi), z);
}

ScatterResult metal_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float roughness) {
    ScatterResult r;
    r.emission = vec3(0.0);
    vec3 d = reflect(-wo, normal);
    if (roughness > 0.0) {
        d = normalize(d + roughness * uniform_in_unit_ball(u.xyz));
    }
    r.direction = d;
    r.scattered = dot(d, normal) > 0.0;
    r.weight = r.scattered ? color : vec3(0.0);
    return r;
}
