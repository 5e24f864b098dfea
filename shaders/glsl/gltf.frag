#version 450
// glTF 2.0 materials with the metallic-roughness BRDF (pbr.glsl): base
// colour factor x texture x COLOR_0; metallic-roughness texture (B metal,
// G rough); normal texture with scale; occlusion texture with strength;
// emissive factor x texture x strength; alpha OPAQUE / MASK (cutoff) /
// BLEND; double-sided surfaces lit from the side they are seen from;
// KHR_texture_transform and texCoord per texture; KHR_materials_unlit;
// KHR_materials_ior, the factors of KHR_materials_specular and of
// KHR_materials_clearcoat. Points and
// lines without normals are drawn unlit (colour + emission).
// Textures absent from a material are 1x1 white (normal: flat) and their
// flag bit is clear. Colour is linear; the target's format encodes it.

#include "lighting.glsl"
#include "pbr.glsl"

layout(set = 0, binding = 1) uniform Material {
    vec4 baseColor;
    vec4 emissive;     // rgb: factor x emissive strength
    vec4 params;       // x metallic, y roughness, z normal scale, w occlusion strength
    vec4 alpha;        // x cutoff, y mode (0 opaque, 1 mask, 2 blend), z unlit, w double-sided
    uvec4 texCoord;    // uv set of base colour, metallic-roughness, normal, occlusion
    uvec4 more;        // x uv set of emissive, y bits of the textures present, z alpha-to-coverage
    vec4 dielectric;   // rgb: the dielectric's f0 (KHR_materials_ior x _specular colour), a: specular weight
    vec4 clearcoat;    // KHR_materials_clearcoat: x factor, y roughness, z f0
    vec4 transform[10]; // per texture (same order, emissive 5th) two rows of a 2x3 matrix
} material;
layout(set = 0, binding = 4) uniform texture2D splitSum;
layout(set = 0, binding = 5) uniform texture2D baseColorTexture;
layout(set = 0, binding = 6) uniform texture2D metallicRoughnessTexture;
layout(set = 0, binding = 7) uniform texture2D normalTexture;
layout(set = 0, binding = 8) uniform texture2D occlusionTexture;
layout(set = 0, binding = 9) uniform texture2D emissiveTexture;
layout(set = 0, binding = 10) uniform sampler baseColorSampler;
layout(set = 0, binding = 11) uniform sampler metallicRoughnessSampler;
layout(set = 0, binding = 12) uniform sampler normalSampler;
layout(set = 0, binding = 13) uniform sampler occlusionSampler;
layout(set = 0, binding = 14) uniform sampler emissiveSampler;

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;
layout(location = 3) in vec2 uv0;
layout(location = 4) in vec2 uv1;
layout(location = 5) in vec4 color;
layout(location = 0) out vec4 outColor;

// The uv of texture k: its set, through its transform.
vec2 uvOf(uint set, uint k) {
    vec2 uv = set == 1u ? uv1 : uv0;
    vec4 r0 = material.transform[2u * k];
    vec4 r1 = material.transform[2u * k + 1u];
    return vec2(dot(r0.xyz, vec3(uv, 1.0)), dot(r1.xyz, vec3(uv, 1.0)));
}

bool has(uint k) {
    return (material.more.y & (1u << k)) != 0u;
}

void main() {
    vec4 base = material.baseColor * color;
    if (has(0u)) {
        base = base * texture(sampler2D(baseColorTexture, baseColorSampler),
            uvOf(material.texCoord.x, 0u));
    }
    uint mode = uint(material.alpha.y);
    // MASK: cut at the cutoff (under alpha-to-coverage the coverage cuts
    // instead, from the sharpened alpha below).
    if (mode == 1u && material.more.z == 0u && base.a < material.alpha.x) {
        discard;
    }
    float outAlpha = mode == 2u ? base.a : 1.0;
    if (mode == 1u && material.more.z == 1u) {
        // Alpha-to-coverage under MSAA: coverage falls from full at the
        // cutoff's inner side over about a pixel.
        outAlpha = clamp((base.a - material.alpha.x) / max(fwidth(base.a), 1e-4) + 0.5, 0.0, 1.0);
    }
    if (material.alpha.z > 0.5) {
        outColor = vec4(clamp(base.rgb, vec3(0.0), vec3(1.0)), outAlpha);
        return;
    }
    vec3 emission = material.emissive.rgb;
    if (has(4u)) {
        emission = emission * texture(sampler2D(emissiveTexture, emissiveSampler),
            uvOf(material.more.x, 4u)).rgb;
    }
    // Points and lines without normals (the loader gives them a zero
    // normal; triangles get flat ones): no surface to light, so their
    // colour plus emission, as the Khronos renderer draws them.
    if (dot(normal, normal) <= 1e-12) {
        outColor = vec4(clamp(base.rgb + emission, vec3(0.0), vec3(65504.0)), outAlpha);
        return;
    }
    vec3 n = normalize(normal);
    // Seen from behind (double-sided, or a line or point with normals):
    // lit from the side the eye is on.
    if (!gl_FrontFacing) {
        n = -n;
    }
    // The clearcoat layer lies on the geometric normal, not the normal map.
    vec3 coatNormal = n;
    if (has(2u)) {
        vec3 t = tangent.xyz - n * dot(n, tangent.xyz);
        float tl = length(t);
        if (tl > 1e-6) {
            t = t / tl;
            vec3 b = cross(n, t) * (tangent.w < 0.0 ? -1.0 : 1.0);
            vec3 tn = texture(sampler2D(normalTexture, normalSampler),
                uvOf(material.texCoord.z, 2u)).xyz * 2.0 - 1.0;
            tn = tn * vec3(material.params.z, material.params.z, 1.0);
            vec3 mapped = t * tn.x + b * tn.y + n * tn.z;
            if (dot(mapped, mapped) > 1e-12) {
                n = normalize(mapped);
            }
        }
    }
    float m = material.params.x;
    float roughness = material.params.y;
    if (has(1u)) {
        vec4 mr = texture(sampler2D(metallicRoughnessTexture, metallicRoughnessSampler),
            uvOf(material.texCoord.y, 1u));
        roughness = roughness * mr.g;
        m = m * mr.b;
    }
    m = clamp(m, 0.0, 1.0);
    roughness = clamp(roughness, 0.0, 1.0);
    float occlusion = 1.0;
    if (has(3u)) {
        float texel = texture(sampler2D(occlusionTexture, occlusionSampler),
            uvOf(material.texCoord.w, 3u)).r;
        occlusion = 1.0 + material.params.w * (texel - 1.0);
    }
    vec3 w = normalize(scene.eye.xyz - worldPos);
    float alpha = roughness * roughness;
    vec3 direct = directPbr(worldPos, n, w, base.rgb, m, alpha, material.dielectric.rgb, material.dielectric.a);
    vec2 ab = texture(sampler2D(splitSum, linear), vec2(clamp(dot(n, w), 0.0, 1.0), roughness)).rg;
    vec3 ambient = ambientPbr(n, w, base.rgb, m, ab, occlusion, roughness, material.dielectric.rgb,
        material.dielectric.a);
    if (material.clearcoat.x > 0.0) {
        // KHR_materials_clearcoat: a white GGX lobe mixed over the rest by
        // its factor times its Fresnel, as the Khronos renderer layers it.
        float coatRoughness = clamp(material.clearcoat.y, 0.0, 1.0);
        float k = material.clearcoat.x
            * schlick(vec3(material.clearcoat.z), clamp(dot(coatNormal, w), 0.0, 1.0)).x;
        direct = mix(direct, directCoat(worldPos, coatNormal, w, coatRoughness * coatRoughness), k);
        ambient = mix(ambient, occlusion * prefilteredAt(coatNormal, w, coatRoughness), k);
        emission = emission * (1.0 - k);
    }
    // Unclamped into a linear HDR target (tone mapping follows); an 8-bit
    // target clamps on write, before blending, as Vulkan clamps fixed-point
    // attachments.
    outColor = vec4(clamp(direct + ambient + emission, vec3(0.0), vec3(65504.0)), outAlpha);
}
