#version 450
// Forward lighting with the metallic-roughness material (SPEC.md, glTF 2.0
// Appendix B, as the Khronos glTF Sample Renderer evaluates it): direct
// light L_l * pi * f * clamp(n.d) with GGX, Smith joint visibility and
// Schlick Fresnel, the dielectric and the metal mixed by metallic; ambient
// the split sum with multiple-scattering compensation, the diffuse
// Fresnel-weighted, with E and S the scene's ambient model (at n and at the
// reflection r); plus emission. The lights and ambient models are
// lighting.glsl's, the BRDF pbr.glsl's.

#include "lighting.glsl"
#include "pbr.glsl"

layout(set = 0, binding = 1) uniform Material {
    vec4 baseColor;
    vec4 params; // x metallic, y roughness, z occlusion
    vec4 emission;
    uvec4 flags;
} material;
layout(set = 0, binding = 4) uniform texture2D splitSum;

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(normal);
    vec3 w = normalize(scene.eye.xyz - worldPos);
    vec3 b = material.baseColor.rgb;
    float m = material.params.x;
    float roughness = material.params.y;
    float alpha = roughness * roughness;
    vec3 sum = directPbr(worldPos, n, w, b, m, alpha, vec3(0.04), 1.0);
    vec2 ab = texture(sampler2D(splitSum, linear), vec2(clamp(dot(n, w), 0.0, 1.0), roughness)).rg;
    vec3 ambient = ambientPbr(n, w, b, m, ab, material.params.z, roughness, vec3(0.04), 1.0);
    outColor = vec4(clamp(sum + ambient + material.emission.rgb, vec3(0.0), vec3(1.0)), 1.0);
}
