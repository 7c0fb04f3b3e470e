// subtraction: a minus b.
float op_subtraction(float a, float b) {
    return max(a, -b);
}
