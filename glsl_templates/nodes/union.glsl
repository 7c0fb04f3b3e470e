// union: folded left over the inputs by the generator.
float op_union(float a, float b) {
    return min(a, b);
}
