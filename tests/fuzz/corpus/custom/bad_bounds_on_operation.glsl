// type operation
// name Blend
// input_pins a b
// bounding_sphere 2
float Blend(float a, float b) { return min(a, b); }
