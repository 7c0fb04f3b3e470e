// box_frame: the twelve edges of a box of full size `size`, bars of width `thickness`
// (clamped to half the smallest edge). Exact distance.
float box_frame_part(vec3 a) {
    return length(max(a, 0.0)) + min(max(a.x, max(a.y, a.z)), 0.0);
}

float sdf_box_frame(vec3 p0, vec3 size, float thickness) {
    vec3 b = 0.5 * size;
    float e = min(thickness, min(b.x, min(b.y, b.z)));
    vec3 p = abs(p0) - b;
    vec3 q = abs(p + e) - e;
    return min(min(box_frame_part(vec3(p.x, q.y, q.z)), box_frame_part(vec3(q.x, p.y, q.z))),
               box_frame_part(vec3(q.x, q.y, p.z)));
}
