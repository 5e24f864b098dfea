#version 450
// G-buffer geometry: a 2D position and a color per vertex.
layout(location = 0) in vec2 inPosition;
layout(location = 1) in vec3 inColor;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition, 0.5, 1.0); color = inColor; }
