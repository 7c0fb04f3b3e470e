// type primitiv
// name Blob
float Blob(vec3 p) { return length(p) - 1.0; }
