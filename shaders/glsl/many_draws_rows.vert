#version 450
// many-draws with each object's data a row of a storage buffer, found at
// gl_InstanceIndex (each indirect command's firstInstance is its object's
// row): the vertex shader of the indirect feeds (issue 30). The same
// arithmetic as many_draws.vert, so the pictures are the same.

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

layout(set = 0, binding = 0) uniform Camera {
    mat4 view_proj;
} camera;

struct Object {
    mat4 model;
    vec4 color;
};

layout(set = 0, binding = 1) readonly buffer Rows {
    Object rows[];
};

layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec4 vColor;

void main() {
    Object object = rows[int(gl_InstanceIndex)];
    gl_Position = camera.view_proj * object.model * vec4(inPosition, 1.0);
    vNormal = mat3(object.model) * inNormal;
    vColor = object.color;
}
