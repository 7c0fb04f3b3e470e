// cone: half-angle `angle` (degrees) at the apex, base disc on y = 0, apex at y = height.
// Exact distance (after Inigo Quilez's capped cone).
float sdf_cone(vec3 p0, float angle, float height) {
    vec3 p = vec3(p0.x, p0.y - height, p0.z);
    vec2 q = height * vec2(tan(radians(angle)), -1.0);
    vec2 w = vec2(length(p.xz), p.y);
    vec2 a = w - q * clamp(dot(w, q) / dot(q, q), 0.0, 1.0);
    vec2 b = w - q * vec2(clamp(w.x / q.x, 0.0, 1.0), 1.0);
    float k = q.y < 0.0 ? -1.0 : 1.0;
    float d = min(dot(a, a), dot(b, b));
    float s = max(k * (w.x * q.y - w.y * q.x), k * (w.y - q.y));
    return sqrt(d) * (s < 0.0 ? -1.0 : 1.0);
}
