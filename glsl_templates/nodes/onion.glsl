// onion: a shell of half-thickness `thickness` around the input's surface.
float op_onion(float d, float thickness) {
    return abs(d) - thickness;
}
