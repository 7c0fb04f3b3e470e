// type operation
// name Mix2
// float_params t
float Mix2(float a, float b, float t) { return mix(a, b, t); }
