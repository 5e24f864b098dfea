#version 450
// glTF primitives, vertex stage: position, normal, tangent (w: handedness),
// two uv sets and COLOR_0, in world space (node transforms are baked into
// the vertices on load); instances scaled, rotated and moved as in
// forward.vert.

#include "lighting.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUV0;
layout(location = 4) in vec2 inUV1;
layout(location = 5) in vec4 inColor;
layout(location = 6) in vec3 inOffset;
layout(location = 7) in float inScale;
layout(location = 8) in vec4 inRotation;

layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 normal;
layout(location = 2) out vec4 tangent;
layout(location = 3) out vec2 uv0;
layout(location = 4) out vec2 uv1;
layout(location = 5) out vec4 color;

vec3 rotate(vec4 q, vec3 v) {
    vec3 t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

void main() {
    vec3 p = rotate(inRotation, inPosition * inScale) + inOffset;
    worldPos = p;
    normal = rotate(inRotation, inNormal);
    tangent = vec4(rotate(inRotation, inTangent.xyz), inTangent.w);
    uv0 = inUV0;
    uv1 = inUV1;
    color = inColor;
    gl_Position = scene.viewProj * vec4(p, 1.0);
    gl_PointSize = 1.0;
}
