// type transform
// name Repeat
// vec3_params spacing
// default spacing 2 2 2
// range spacing 0.001 1000000
// doc Repeats its input on a grid of the given spacing (exact for an input that fits in one cell).
vec3 Repeat(vec3 p, vec3 spacing) {
    return p - spacing * round(p / spacing);
}
