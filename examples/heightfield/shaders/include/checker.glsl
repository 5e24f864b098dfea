// The palette's pattern, shared by the compute shader and (as Rust) the
// CPU reference: an 8-texel checker of half and full red and green.
vec4 checker(ivec2 p) {
    float r = ((p.x / 8) % 2 == 0) ? 0.5 : 1.0;
    float g = ((p.y / 8) % 2 == 0) ? 1.0 : 0.5;
    return vec4(r, g, 1.0, 1.0);
}
