// type primitive
// float_params s
// name Blob
float Blobby(vec3 p, float s) { return length(p) - s; }
