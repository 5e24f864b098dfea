// glTF primitives, vertex stage: position, normal, tangent (w: handedness),
// two uv sets and COLOR_0, in world space (node transforms are baked into
// the vertices on load); instances scaled, rotated and moved as in
// forward.vert (gltf.vert: per-instance vertex inputs; gltf_bindless.vert:
// a row of a storage buffer).

#include "lighting.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUV0;
layout(location = 4) in vec2 inUV1;
layout(location = 5) in vec4 inColor;
#ifdef BINDLESS
struct Object {
    vec4 offsetScale; // xyz: where, w: scale
    vec4 rotation;    // a unit quaternion
    uvec4 material;   // x: the row of the Materials buffer
};
layout(set = 0, binding = 5) readonly buffer Objects {
    Object objects[];
};
layout(location = 6) flat out uint materialIndex;
#else
layout(location = 6) in vec3 inOffset;
layout(location = 7) in float inScale;
layout(location = 8) in vec4 inRotation;
#endif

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
#ifdef BINDLESS
    Object object = objects[int(gl_InstanceIndex)];
    vec3 inOffset = object.offsetScale.xyz;
    float inScale = object.offsetScale.w;
    vec4 inRotation = object.rotation;
    materialIndex = object.material.x;
#endif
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
