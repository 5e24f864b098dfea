#version 450
// Forward lighting with textures, fragment stage: m_D and m_A multiplied by
// the diffuse texture, m_E by the emission texture, and the normal taken
// from the normal map in tangent space (TBN from the normal and tangent,
// bitangent = cross(n, t) * t.w). Absent textures are bound as white
// (diffuse), white (emission, so m_E alone remains) and flat (normal).
// A specialized variant (LANTERNA_SPECIALIZED) takes the material as
// constants and samples only the textures the material has
// (LANTERNA_DIFFUSE_TEXTURE, LANTERNA_EMISSION_TEXTURE,
// LANTERNA_NORMAL_TEXTURE); the others stay declared, unread.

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

#ifndef LANTERNA_SPECIALIZED
#define LANTERNA_M_DIFFUSE material.diffuse.rgb
#define LANTERNA_M_SPECULAR material.specular.rgb
#define LANTERNA_M_EXPONENT material.specular.a
#define LANTERNA_M_AMBIENT material.ambient.rgb
#define LANTERNA_M_EMISSION material.emission.rgb
#define LANTERNA_M_BLINN (material.flags.x == 1u)
#define LANTERNA_DIFFUSE_TEXTURE
#define LANTERNA_EMISSION_TEXTURE
#define LANTERNA_NORMAL_TEXTURE
#endif

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;
layout(location = 3) in vec2 uv;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(normal);
#ifdef LANTERNA_NORMAL_TEXTURE
    vec3 t = normalize(tangent.xyz - n * dot(n, tangent.xyz));
    vec3 b = cross(n, t) * tangent.w;
    vec3 m = texture(sampler2D(normalTexture, materialSampler), uv).xyz * 2.0 - 1.0;
    vec3 mapped = normalize(t * m.x + b * m.y + n * m.z);
#else
    vec3 mapped = n;
#endif
#ifdef LANTERNA_DIFFUSE_TEXTURE
    vec3 albedo = texture(sampler2D(diffuseTexture, materialSampler), uv).rgb;
#else
    vec3 albedo = vec3(1.0);
#endif
#ifdef LANTERNA_EMISSION_TEXTURE
    vec3 glow = texture(sampler2D(emissionTexture, materialSampler), uv).rgb;
#else
    vec3 glow = vec3(1.0);
#endif
#ifdef LANTERNA_CAMERA_RELATIVE
    vec3 p = worldPos + scene.eye.xyz;
    vec3 toEye = -worldPos;
#else
    vec3 p = worldPos;
    vec3 toEye = scene.eye.xyz - worldPos;
#endif
    vec3 c = shade(p, toEye, mapped, LANTERNA_M_DIFFUSE * albedo, LANTERNA_M_SPECULAR,
        LANTERNA_M_EXPONENT, LANTERNA_M_AMBIENT * albedo, LANTERNA_M_EMISSION * glow,
        LANTERNA_M_BLINN);
    outColor = vec4(c, 1.0);
}
