#version 450
// Random-graph pass (graphics, color output): out = (salt + the first nimg
// images' and nbuf buffers' values) mod 256, written to every pixel.
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(set = 0, binding = 0) uniform texture2D in0;
layout(set = 0, binding = 1) uniform texture2D in1;
layout(set = 0, binding = 2) uniform texture2D in2;
layout(set = 0, binding = 7) uniform sampler nearest;
layout(set = 0, binding = 3) readonly buffer B0 { uint v; } b0;
layout(set = 0, binding = 4) readonly buffer B1 { uint v; } b1;
layout(set = 0, binding = 5) readonly buffer B2 { uint v; } b2;
layout(push_constant) uniform Push { uint nimg; uint nbuf; uint salt; } pc;
uint texel(vec4 t) { return uint(round(t.r * 255.0)); }
void main() {
    uint s = pc.salt;
    if (pc.nimg > 0u) { s += texel(texture(sampler2D(in0, nearest), vec2(0.125, 0.125))); }
    if (pc.nimg > 1u) { s += texel(texture(sampler2D(in1, nearest), vec2(0.125, 0.125))); }
    if (pc.nimg > 2u) { s += texel(texture(sampler2D(in2, nearest), vec2(0.125, 0.125))); }
    if (pc.nbuf > 0u) { s += b0.v; }
    if (pc.nbuf > 1u) { s += b1.v; }
    if (pc.nbuf > 2u) { s += b2.v; }
    s = s % 256u;
    color = vec4(float(s) / 255.0, 0.0, 0.0, 1.0);
}
