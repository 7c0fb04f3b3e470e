// name Glow
// float_params k
ScatterResult Glow_scatter(vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float k) {
    return diffuse_scatter(normal, wo, inside, u, color * k);
}
