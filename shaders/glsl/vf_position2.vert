#version 450
// Vertex formats, lesson 1: a 2D position (vec2), 8 bytes a vertex.
layout(location = 0) in vec2 inPosition;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition, 0.0, 1.0); color = vec3(1.0, 0.6, 0.2); }
