#version 450
// Forward lighting with the metallic-roughness material (SPEC.md, glTF 2.0
// Appendix B): direct light L_l * pi * f * clamp(n.d) with GGX, Smith joint
// visibility and Schlick Fresnel; ambient o (E(n) c_diff + S(r) (f0 A + B))
// with E and S the scene's ambient model (at n and at the reflection r) and
// (A, B) the split-sum table; plus emission. The lights and ambient models
// are lighting.glsl's.

#include "lighting.glsl"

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

const float PI = 3.14159265358979;

float visibility(float nl, float nv, float alpha) {
    float a2 = alpha * alpha;
    float gl = abs(nl) + sqrt(a2 + (1.0 - a2) * nl * nl);
    float gv = abs(nv) + sqrt(a2 + (1.0 - a2) * nv * nv);
    return 1.0 / (gl * gv);
}

vec3 brdf(vec3 n, vec3 d, vec3 w, vec3 cDiff, vec3 f0, float alpha) {
    vec3 h = normalize(d + w);
    vec3 fresnel = f0 + (vec3(1.0) - f0) * pow(1.0 - abs(dot(w, h)), 5.0);
    float a2 = alpha * alpha;
    float nh = dot(n, h);
    float t = nh * nh * (a2 - 1.0) + 1.0;
    float dist = a2 / max(PI * t * t, 1e-12);
    vec3 specular = fresnel * dist * visibility(dot(n, d), dot(n, w), alpha);
    return (vec3(1.0) - fresnel) * cDiff / PI + specular;
}

void main() {
    vec3 n = normalize(normal);
    vec3 w = normalize(scene.eye.xyz - worldPos);
    vec3 b = material.baseColor.rgb;
    float m = material.params.x;
    float roughness = material.params.y;
    float alpha = roughness * roughness;
    vec3 cDiff = (1.0 - m) * b;
    vec3 f0 = vec3(0.04 * (1.0 - m)) + m * b;
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < scene.counts.x; i = i + 1u) {
        Light light = scene.lights[i];
        vec3 position = light.position.xyz;
        uint kind = uint(light.position.w);
        if (kind == 0u) {
            position = normalize(position);
        }
        vec3 d = lightDirection(worldPos, kind, position);
        vec3 l = lightColorAt(worldPos, kind, position, light.color.rgb, light.color.a,
            normalize(light.direction.xyz), light.direction.w, light.params.x);
        sum = sum + l * PI * brdf(n, d, w, cDiff, f0, alpha) * clamp(dot(n, d), 0.0, 1.0);
    }
    vec3 r = 2.0 * n * dot(n, w) - w;
    vec2 ab = texture(sampler2D(splitSum, linear), vec2(clamp(dot(n, w), 0.0, 1.0), roughness)).rg;
    vec3 ambient = material.params.z * (ambientLight(n) * cDiff + ambientLight(r) * (f0 * ab.x + ab.y));
    outColor = vec4(clamp(sum + ambient + material.emission.rgb, vec3(0.0), vec3(1.0)), 1.0);
}
