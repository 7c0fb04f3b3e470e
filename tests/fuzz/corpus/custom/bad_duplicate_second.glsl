
// type primitive
// name Dup
float Dup(vec3 p) { return length(p) - 1.0; }
