// Concentric rings moving outward with time, 0 to 1.
float rings(vec2 p, float t) {
    return 0.5 + 0.5 * sin(length(p) * 40.0 - t * 3.0);
}
