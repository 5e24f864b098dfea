#version 450
// Vertex formats, lesson 4: position, normal, tangent and uv - the SPEC's
// glam vertex, 64 bytes with the tangent at offset 32. The color shows
// every attribute: red from the normal, green from the tangent's w, blue
// from u.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUV;
layout(location = 0) out vec3 color;
void main() {
    gl_Position = vec4(inPosition.xy, 0.5, 1.0);
    color = vec3(inNormal.z, inTangent.w * 0.5 + 0.5, inUV.x);
}
