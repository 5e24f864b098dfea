#version 450
// Forward lighting, vertex stage: each instance is scaled by inScale,
// rotated by inRotation and moved by inOffset; a uniform scale leaves
// normals' directions alone, so they are only rotated.
// Specialized variants define LANTERNA_CAMERA_RELATIVE: worldPos is given
// relative to the eye, and no uv is passed on (their fragment shader reads
// none); and LANTERNA_TRANSLATED when every instance is a translation alone
// (scale 1, no rotation), which then reads only inOffset.

struct Light { vec4 position; vec4 color; vec4 direction; vec4 params; };
layout(set = 0, binding = 0) uniform Scene {
    mat4 viewProj;
    vec4 eye;
    vec4 ambient[9];
    uvec4 counts;
    Light lights[8];
} scene;

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
#ifndef LANTERNA_CAMERA_RELATIVE
layout(location = 2) in vec2 inUV;
#endif
layout(location = 3) in vec3 inOffset;
#ifndef LANTERNA_TRANSLATED
layout(location = 4) in float inScale;
layout(location = 5) in vec4 inRotation;
#endif

layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 normal;
#ifndef LANTERNA_CAMERA_RELATIVE
layout(location = 2) out vec2 uv;
#endif

#ifndef LANTERNA_TRANSLATED
// Instances: uniform scale, rotation (a quaternion), translation.
vec3 rotate(vec4 q, vec3 v) {
    vec3 t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}
#endif

void main() {
#ifdef LANTERNA_TRANSLATED
    vec3 p = inPosition + inOffset;
    normal = inNormal;
#else
    vec3 p = rotate(inRotation, inPosition * inScale) + inOffset;
    normal = rotate(inRotation, inNormal);
#endif
#ifdef LANTERNA_CAMERA_RELATIVE
    worldPos = p - scene.eye.xyz;
#else
    worldPos = p;
    uv = inUV;
#endif
    gl_Position = scene.viewProj * vec4(p, 1.0);
}
