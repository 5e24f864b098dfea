#version 450
// Writes the interpolated color of the vertex-format lessons.
layout(location = 0) in vec3 color;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(color, 1.0); }
