#version 450
// many_draws.vert with the per-draw data in a 256-byte uniform block
// (larger than push constants are guaranteed to hold), bound with a
// dynamic offset into the frame's uniform arena.

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

layout(set = 0, binding = 0) uniform Camera {
    mat4 view_proj;
} camera;

layout(set = 1, binding = 0) uniform Object {
    mat4 model;
    vec4 color;
    // Per-object data a real renderer carries (material parameters, the
    // previous frame's matrix); padding here, to make the block 256 bytes.
    vec4 extra[11];
} object;

layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec4 vColor;

void main() {
    gl_Position = camera.view_proj * object.model * vec4(inPosition, 1.0);
    vNormal = mat3(object.model) * inNormal;
    vColor = object.color + object.extra[10] * 0.0;
}
