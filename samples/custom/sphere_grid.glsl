// type primitive
// name SphereGrid
// float_params spacing radius
/// Ten by ten spheres in the xz plane, centred at the origin: the union of 100 spheres at the
/// cost of one. The bench's ten-object grid (samples/bench/grid_ten.json) stacks ten of these to
/// draw exactly what its thousand separate spheres draw.
// default spacing 0.5
// default radius 0.18
// range spacing 0.001 0.5
// range radius 0.001 0.25
// bounding_box -2.5 -0.25 -2.5 2.5 0.25 2.5
// exact
// doc Ten by ten spheres of the given radius, `spacing` apart in x and z, centred at the origin.
float SphereGrid(in vec3 p, in float spacing, in float radius) {
    // The nearest centre of a clamped lattice is the clamped nearest index on each axis.
    vec2 k = clamp(round(p.xz / spacing + 4.5), 0.0, 9.0);
    vec3 q = vec3(p.x - (k.x - 4.5) * spacing, p.y, p.z - (k.y - 4.5) * spacing);
    return length(q) - radius;
}
