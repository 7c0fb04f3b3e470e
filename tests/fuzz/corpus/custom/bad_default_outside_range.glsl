// type primitive
// name Blob
// float_params s
// range s 0 1
// default s 5
float Blob(vec3 p, float s) { return length(p) - s; }
