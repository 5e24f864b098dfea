#version 450
// Forward lighting, fragment stage: the equation of lighting.glsl with the
// draw's material.

#include "lighting.glsl"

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
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(normal);
    vec3 c = shade(worldPos, n, material.diffuse.rgb, material.specular.rgb, material.specular.a,
        material.ambient.rgb, material.emission.rgb, material.flags.x == 1u);
    outColor = vec4(c, 1.0);
}
