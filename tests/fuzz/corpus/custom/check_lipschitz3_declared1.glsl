// type primitive
// name SteepSphere
// float_params radius
// default radius 1
// lipschitz 1
// A sphere whose field grows three times as fast as distance, declared (wrongly) as Lipschitz 1.
float SteepSphere(vec3 p, float radius) {
    return 3.0 * (length(p) - radius);
}
