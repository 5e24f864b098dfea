#version 450
// Forward lighting with textures, vertex stage: position, normal, tangent
// (w: handedness) and uv; instances translated by inOffset.

#include "lighting.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUV;
layout(location = 4) in vec3 inOffset;

layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 normal;
layout(location = 2) out vec4 tangent;
layout(location = 3) out vec2 uv;

void main() {
    vec3 p = inPosition + inOffset;
    worldPos = p;
    normal = inNormal;
    tangent = inTangent;
    uv = inUV;
    gl_Position = scene.viewProj * vec4(p, 1.0);
}
