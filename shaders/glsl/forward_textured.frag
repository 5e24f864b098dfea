#version 450
// Forward lighting with textures, fragment stage: m_D and m_A multiplied by
// the diffuse texture, m_E by the emission texture, and the normal taken
// from the normal map in tangent space (TBN from the normal and tangent,
// bitangent = cross(n, t) * t.w). Absent textures are bound as white
// (diffuse), white (emission, so m_E alone remains) and flat (normal).

#include "lighting.glsl"

layout(set = 0, binding = 1) uniform Material {
    vec4 diffuse;
    vec4 specular;
    vec4 ambient;
    vec4 emission;
    uvec4 flags;
} material;
layout(set = 1, binding = 0) uniform texture2D diffuseTexture;
layout(set = 1, binding = 1) uniform texture2D emissionTexture;
layout(set = 1, binding = 2) uniform texture2D normalTexture;
layout(set = 1, binding = 3) uniform sampler materialSampler;

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;
layout(location = 3) in vec2 uv;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(normal);
    vec3 t = normalize(tangent.xyz - n * dot(n, tangent.xyz));
    vec3 b = cross(n, t) * tangent.w;
    vec3 m = texture(sampler2D(normalTexture, materialSampler), uv).xyz * 2.0 - 1.0;
    vec3 mapped = normalize(t * m.x + b * m.y + n * m.z);
    vec3 albedo = texture(sampler2D(diffuseTexture, materialSampler), uv).rgb;
    vec3 glow = texture(sampler2D(emissionTexture, materialSampler), uv).rgb;
    vec3 c = shade(worldPos, mapped, material.diffuse.rgb * albedo, material.specular.rgb, material.specular.a,
        material.ambient.rgb * albedo, material.emission.rgb * glow, material.flags.x == 1u);
    outColor = vec4(c, 1.0);
}
