// type primitive
// name Blob
// float_params s s
float Blob(vec3 p, float s, float t) { return length(p) - s; }
