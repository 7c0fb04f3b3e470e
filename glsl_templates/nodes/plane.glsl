// plane: the half-space dot(p, n) <= offset, n = normalize(normal). Exact distance.
float sdf_plane(vec3 p, vec3 normal, float offset) {
    return dot(p, normalize(normal)) - offset;
}
