// round: grows the input's surface by radius.
float op_round(float d, float radius) {
    return d - radius;
}
