// box: size = full edge lengths, centred at the origin. Exact distance.
float sdf_box(vec3 p, vec3 size) {
    vec3 q = abs(p) - 0.5 * size;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}
