// hex_prism: a hexagonal prism along the z axis, centred at the origin; `radius` is the distance
// from the axis to the flat sides (the hexagon's inradius; its corners lie on the x axis) and
// `height` the prism's full length. Exact distance (after Inigo Quilez's sdHexPrism).
float sdf_hex_prism(vec3 p, float radius, float height) {
    const vec3 k = vec3(-0.8660254037844386, 0.5, 0.5773502691896258);  // -cos 30, sin 30, tan 30
    p = abs(p);
    p.xy -= 2.0 * min(dot(k.xy, p.xy), 0.0) * k.xy;  // fold the hexagon's sixths onto one
    vec2 d = vec2(length(p.xy - vec2(clamp(p.x, -k.z * radius, k.z * radius), radius)) * sign(p.y - radius),
                  p.z - 0.5 * height);
    return min(max(d.x, d.y), 0.0) + length(max(d, 0.0));
}
