// round_box: outer size = full edge lengths; radius rounds the edges (clamped to half the
// smallest edge so the shape stays a box). Exact distance.
float sdf_round_box(vec3 p, vec3 size, float radius) {
    vec3 b = 0.5 * size;
    float r = min(radius, min(b.x, min(b.y, b.z)));
    vec3 q = abs(p) - b + r;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0) - r;
}
