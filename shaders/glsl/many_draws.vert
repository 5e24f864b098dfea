#version 450
// SCENES-style draw-heavy benchmark ("many-draws", issue 18): one cube a
// draw, its model matrix and colour pushed as push constants (80 bytes,
// read by the vertex stage only), one camera uniform shared by every draw.

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

layout(set = 0, binding = 0) uniform Camera {
    mat4 view_proj;
} camera;

layout(push_constant) uniform Object {
    mat4 model;
    vec4 color;
} object;

layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec4 vColor;

void main() {
    gl_Position = camera.view_proj * object.model * vec4(inPosition, 1.0);
    vNormal = mat3(object.model) * inNormal;
    vColor = object.color;
}
