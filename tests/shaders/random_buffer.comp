#version 450
// Random-graph pass (compute, buffer output): out = (salt + the first nimg
// images' and nbuf buffers' values) mod 256, written to the buffer's first word.
layout(local_size_x = 4, local_size_y = 4) in;
layout(set = 0, binding = 0, rgba8) uniform readonly image2D in0;
layout(set = 0, binding = 1, rgba8) uniform readonly image2D in1;
layout(set = 0, binding = 2, rgba8) uniform readonly image2D in2;
layout(set = 0, binding = 3) readonly buffer B0 { uint v; } b0;
layout(set = 0, binding = 4) readonly buffer B1 { uint v; } b1;
layout(set = 0, binding = 5) readonly buffer B2 { uint v; } b2;
layout(set = 0, binding = 6) buffer Out { uint v; } outBuffer;
layout(push_constant) uniform Push { uint nimg; uint nbuf; uint salt; } pc;
uint texel(vec4 t) { return uint(round(t.r * 255.0)); }
void main() {
    uint s = pc.salt;
    if (pc.nimg > 0u) { s += texel(imageLoad(in0, ivec2(0, 0))); }
    if (pc.nimg > 1u) { s += texel(imageLoad(in1, ivec2(0, 0))); }
    if (pc.nimg > 2u) { s += texel(imageLoad(in2, ivec2(0, 0))); }
    if (pc.nbuf > 0u) { s += b0.v; }
    if (pc.nbuf > 1u) { s += b1.v; }
    if (pc.nbuf > 2u) { s += b2.v; }
    s = s % 256u;
    if (gl_LocalInvocationIndex == 0u) { outBuffer.v = s; }
}
