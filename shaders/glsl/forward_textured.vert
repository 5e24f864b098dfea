#version 450
// Forward lighting with textures, vertex stage: position, normal, tangent
// (w: handedness) and uv; instances scaled, rotated and moved as in
// forward.vert (LANTERNA_CAMERA_RELATIVE: worldPos relative to the eye).

#include "lighting.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUV;
layout(location = 4) in vec3 inOffset;
layout(location = 5) in float inScale;
layout(location = 6) in vec4 inRotation;

layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 normal;
layout(location = 2) out vec4 tangent;
layout(location = 3) out vec2 uv;

// Instances: uniform scale, rotation (a quaternion), translation.
vec3 rotate(vec4 q, vec3 v) {
    vec3 t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

void main() {
    vec3 p = rotate(inRotation, inPosition * inScale) + inOffset;
#ifdef LANTERNA_CAMERA_RELATIVE
    worldPos = p - scene.eye.xyz;
#else
    worldPos = p;
#endif
    normal = rotate(inRotation, inNormal);
    tangent = vec4(rotate(inRotation, inTangent.xyz), inTangent.w);
    uv = inUV;
    gl_Position = scene.viewProj * vec4(p, 1.0);
}
