// type primitive
// name Dup
// float_params s
float Dup(vec3 p, float s) { return length(p) - s; }
