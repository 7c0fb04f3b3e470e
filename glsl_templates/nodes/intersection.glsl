// intersection: folded left over the inputs by the generator.
float op_intersection(float a, float b) {
    return max(a, b);
}
