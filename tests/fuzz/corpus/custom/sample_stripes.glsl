// name Stripes
// vec3_params second_color
// float_params frequency
// default second_color 0.1 0.1 0.1
// default frequency 4
// range second_color 0 1
// range frequency 0 1000
// doc A diffuse material with stripes along y, written against our native interface: it
// doc samples and evaluates like `diffuse`, so it takes part in next-event estimation.
vec3 Stripes_albedo(vec3 position, vec3 color, vec3 second_color, float frequency) {
    return fract(position.y * frequency) < 0.5 ? color : second_color;
}

ScatterResult Stripes_scatter(vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color,
                              vec3 second_color, float frequency) {
    return diffuse_scatter(normal, wo, inside, u, Stripes_albedo(position, color, second_color, frequency));
}

MaterialEval Stripes_evaluate(vec3 position, vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color,
                              vec3 second_color, float frequency) {
    return diffuse_evaluate(normal, wo, wi, inside, Stripes_albedo(position, color, second_color, frequency));
}
