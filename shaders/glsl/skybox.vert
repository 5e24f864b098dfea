#version 450
// The background: a triangle covering the target (from gl_VertexIndex)
// just in front of the far plane, each pixel's view ray from the inverse
// of the camera's view-projection.
layout(push_constant) uniform Sky { mat4 inverseViewProj; vec4 eye; } sky;
layout(location = 0) out vec3 ray;
void main() {
    uint i = gl_VertexIndex;
    vec2 p = vec2(float((i << 1u) & 2u), float(i & 2u)) * 2.0 - 1.0;
    vec4 far = sky.inverseViewProj * vec4(p, 1.0, 1.0);
    ray = far.xyz / far.w - sky.eye.xyz;
    gl_Position = vec4(p, 0.99999, 1.0);
}
