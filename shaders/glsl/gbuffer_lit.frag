#version 450
// Deferred lighting, geometry stage: writes position, normal and the
// material's terms to the G-buffer (position.w = 1 marks covered pixels).

layout(set = 0, binding = 1) uniform Material {
    vec4 diffuse;
    vec4 specular;
    vec4 ambient;
    vec4 emission;
    uvec4 flags;
} material;

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 0) out vec4 outPosition;
layout(location = 1) out vec4 outNormal;
layout(location = 2) out vec4 outDiffuse;
layout(location = 3) out vec4 outSpecular;
layout(location = 4) out vec4 outAmbient;
layout(location = 5) out vec4 outEmission;

void main() {
    outPosition = vec4(worldPos, 1.0);
    outNormal = vec4(normalize(normal), 0.0);
    outDiffuse = vec4(material.diffuse.rgb, float(material.flags.x));
    outSpecular = material.specular;
    outAmbient = vec4(material.ambient.rgb, 1.0);
    outEmission = vec4(material.emission.rgb, 1.0);
}
