// type primitive
// name ExactSphere
// float_params radius
// default radius 1
// exact
// bounding_sphere 1
float ExactSphere(vec3 p, float radius) {
    return length(p) - radius;
}
