// plane: the half-space dot(p, n) <= offset, n = normalize(normal). Exact distance.
// The normal is scaled by its largest component first: a normal as short as 1e-30 (which the
// loader accepts: only the zero vector is refused) would square to 0 in float and give NaN.
float sdf_plane(vec3 p, vec3 normal, float offset) {
    vec3 a = abs(normal);
    float largest = max(a.x, max(a.y, a.z));
    return dot(p, normalize(normal / largest)) - offset;
}
