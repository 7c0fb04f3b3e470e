// type primitive
// name sphere
// float_params r
float sphere(vec3 p, float r) { return length(p) - r; }
