#version 450
// Forward lighting, vertex stage: instances are translated by inOffset
// (normals are unchanged by a translation).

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
layout(location = 2) in vec2 inUV;
layout(location = 3) in vec3 inOffset;

layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 normal;
layout(location = 2) out vec2 uv;

void main() {
    vec3 p = inPosition + inOffset;
    worldPos = p;
    normal = inNormal;
    uv = inUV;
    gl_Position = scene.viewProj * vec4(p, 1.0);
}
