// The palette's pattern, shared by the compute shader and (as Rust) the
// CPU reference: a checker of half and full red and green, `cell` texels a
// square.
vec4 checker(ivec2 p, int cell) {
    float r = ((p.x / cell) % 2 == 0) ? 0.5 : 1.0;
    float g = ((p.y / cell) % 2 == 0) ? 1.0 : 0.5;
    return vec4(r, g, 1.0, 1.0);
}
