// cylinder: capped, from cap centre a to cap centre b (a != b). Exact distance
// (after Inigo Quilez's arbitrary capped cylinder).
float sdf_cylinder(vec3 p, vec3 a, vec3 b, float radius) {
    vec3 ba = b - a;
    vec3 pa = p - a;
    float baba = dot(ba, ba);
    float paba = dot(pa, ba);
    float x = length(pa * baba - ba * paba) - radius * baba;
    float y = abs(paba - baba * 0.5) - baba * 0.5;
    float x2 = x * x;
    float y2 = y * y * baba;
    float d = (max(x, y) < 0.0) ? -min(x2, y2) : (((x > 0.0) ? x2 : 0.0) + ((y > 0.0) ? y2 : 0.0));
    return (d < 0.0 ? -1.0 : 1.0) * sqrt(abs(d)) / baba;
}
