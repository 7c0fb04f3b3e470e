// torus: a ring around the y axis in the xz plane. Exact distance.
float sdf_torus(vec3 p, float major_radius, float minor_radius) {
    vec2 q = vec2(length(p.xz) - major_radius, p.y);
    return length(q) - minor_radius;
}
