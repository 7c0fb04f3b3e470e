// type primitive
// name Blob
// float_params s
// default radius 2
float Blob(vec3 p, float s) { return length(p) - s; }
