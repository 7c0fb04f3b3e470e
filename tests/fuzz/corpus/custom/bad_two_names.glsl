// type primitive
// name Blob
// name Blob2
float Blob(vec3 p) { return length(p) - 1.0; }
