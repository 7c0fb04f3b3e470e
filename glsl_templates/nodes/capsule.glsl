// capsule: the segment a-b thickened by radius. Exact distance.
float sdf_capsule(vec3 p, vec3 a, vec3 b, float radius) {
    vec3 pa = p - a;
    vec3 ba = b - a;
    float bb = dot(ba, ba);
    float h = bb > 0.0 ? clamp(dot(pa, ba) / bb, 0.0, 1.0) : 0.0;
    return length(pa - ba * h) - radius;
}
