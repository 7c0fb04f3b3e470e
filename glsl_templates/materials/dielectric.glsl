#include "common.glsl"
// dielectric: smooth refraction by Snell's law with Schlick's Fresnel approximation, total
// internal reflection, and color as a tint on transmission. Reflection or refraction is chosen
// with probability equal to the Fresnel reflectance, so the weight is 1 (or the tint).
// Roughness is accepted and ignored by this first version.
float schlick_reflectance(float cos_theta, float eta_ratio) {
    float r0 = (1.0 - eta_ratio) / (1.0 + eta_ratio);
    r0 = r0 * r0;
    float m = 1.0 - cos_theta;
    return r0 + (1.0 - r0) * m * m * m * m * m;
}

ScatterResult dielectric_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float ior, float roughness) {
    ScatterResult r;
    r.emission = vec3(0.0);
    r.scattered = true;
    float eta_ratio = inside ? ior : 1.0 / ior;  // n_incident / n_transmitted
    float cos_i = clamp(dot(wo, normal), 0.0, 1.0);
    float sin2_t = eta_ratio * eta_ratio * (1.0 - cos_i * cos_i);
    bool total_internal = sin2_t >= 1.0;
    float reflectance = total_internal ? 1.0 : schlick_reflectance(cos_i, eta_ratio);
    if (u.z < reflectance) {
        r.direction = reflect(-wo, normal);
        r.weight = vec3(1.0);
    } else {
        float cos_t = sqrt(max(0.0, 1.0 - sin2_t));
        r.direction = normalize(-wo * eta_ratio + normal * (eta_ratio * cos_i - cos_t));
        r.weight = color;
    }
    return r;
}
