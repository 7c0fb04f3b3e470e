// type primitive
// float_params s
float Blob(vec3 p, float s) { return length(p) - s; }
