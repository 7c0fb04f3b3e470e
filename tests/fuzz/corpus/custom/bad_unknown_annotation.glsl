// type primitive
// name Blob
// flot_params s
float Blob(vec3 p, float s) { return length(p) - s; }
