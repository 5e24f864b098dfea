#version 450
// Vertex formats, lesson 2: a 3D position (vec3), 12 bytes a vertex; z
// becomes depth.
layout(location = 0) in vec3 inPosition;
layout(location = 0) out vec3 color;
void main() { gl_Position = vec4(inPosition.xy, inPosition.z * 0.5 + 0.5, 1.0); color = vec3(0.3, 0.8, 0.4); }
