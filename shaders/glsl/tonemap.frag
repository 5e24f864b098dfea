#version 450
// Reinhard tone mapping: c / (1 + c).
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 ldr;
layout(set = 0, binding = 0) uniform texture2D hdr;
layout(set = 0, binding = 1) uniform sampler nearest;
void main() { vec3 c = texture(sampler2D(hdr, nearest), uv).rgb; ldr = vec4(c / (1.0 + c), 1.0); }
