// type primitive
// name NanSphere
// float_params radius
// default radius 1
// A sphere with a planted fault: NaN in a small ball (radius 0.3) around (0.5, 0.5, 0.5).
float NanSphere(vec3 p, float radius) {
    float d = length(p) - radius;
    if (length(p - vec3(0.5)) < 0.3) {
        d = sqrt(d - 10.0);  // sqrt of a negative number: NaN
    }
    return d;
}
