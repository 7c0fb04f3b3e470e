// sphere: radius. Exact distance.
float sdf_sphere(vec3 p, float radius) {
    return length(p) - radius;
}
