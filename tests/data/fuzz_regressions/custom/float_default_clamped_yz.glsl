// type primitive
// name RangedBall
// float_params r
// range r 0.5 2
float RangedBall(vec3 p, float r) { return length(p) - r; }
