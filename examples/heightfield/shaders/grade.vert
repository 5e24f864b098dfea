#version 450
// A fullscreen triangle from gl_VertexIndex.
void main() {
    uint i = gl_VertexIndex;
    vec2 p = vec2(float((i << 1u) & 2u), float(i & 2u));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
