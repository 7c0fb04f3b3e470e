// type primitive
// name Gyroid
// float_params scale thickness radius
// default scale 6
// default thickness 0.03
// default radius 1
// range scale 0.1 100
// range thickness 0 10
// range radius 0 1000
// lipschitz 1.8
// bounding_sphere 1
// doc A gyroid shell, cut to a ball. The gyroid's implicit function changes faster than
// doc distance (about 1.73x, measured by `procsdf check gyroid.glsl`), so it declares 1.8.
float Gyroid(vec3 p, float scale, float thickness, float radius) {
    vec3 q = p * scale;
    float g = dot(sin(q), cos(q.zxy)) / scale;
    return max(abs(g) - thickness, length(p) - radius);
}
