#version 450
// Vertex formats, lesson 3: position and color (vec3 + vec3), interleaved,
// 24 bytes a vertex; the color is interpolated across the triangle.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inColor;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition.xy, 0.5, 1.0); color = inColor; }
