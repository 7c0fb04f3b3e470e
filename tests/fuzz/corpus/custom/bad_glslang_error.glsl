// type primitive
// name Broken
// float_params s
float Broken(vec3 p, float s) {
    float d = length(p) - s;
    return d + undefined_thing;
}
