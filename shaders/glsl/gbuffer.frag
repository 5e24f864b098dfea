#version 450
// Writes albedo and a view-facing normal (encoded 0..1) to the G-buffer.
layout(location = 0) in vec3 color;
layout(location = 0) out vec4 albedo;
layout(location = 1) out vec4 normal;
void main() { albedo = vec4(color, 1.0); normal = vec4(0.5, 0.5, 1.0, 1.0); }
