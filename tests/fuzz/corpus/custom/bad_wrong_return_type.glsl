// type transform
// name Bend
// float_params k
float Bend(vec3 p, float k) { return p.x * k; }
