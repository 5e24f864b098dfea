#version 450
// Simple deferred shading: albedo * 2 * max(n.z, 0), into an HDR target.
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 hdr;
layout(set = 0, binding = 0) uniform texture2D albedo;
layout(set = 0, binding = 1) uniform texture2D normal;
layout(set = 0, binding = 2) uniform sampler nearest;
void main() {
    vec3 n = texture(sampler2D(normal, nearest), uv).xyz * 2.0 - 1.0;
    vec3 a = texture(sampler2D(albedo, nearest), uv).rgb;
    hdr = vec4(a * 2.0 * max(dot(n, vec3(0.0, 0.0, 1.0)), 0.0), 1.0);
}
