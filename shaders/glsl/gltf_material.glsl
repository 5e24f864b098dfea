// The glTF material shader's body: gltf.frag and gltf_extended.frag include
// it, the second with KHR_MATERIALS_EXTENSIONS defined.
// glTF 2.0 materials with the metallic-roughness BRDF (pbr.glsl): base
// colour factor x texture x COLOR_0; metallic-roughness texture (B metal,
// G rough); normal texture with scale; occlusion texture with strength;
// emissive factor x texture x strength; alpha OPAQUE / MASK (cutoff) /
// BLEND; double-sided surfaces lit from the side they are seen from;
// KHR_texture_transform and texCoord per texture; KHR_materials_unlit;
// with KHR_MATERIALS_EXTENSIONS defined (gltf_extended.frag), every
// KHR_materials extension the Khronos renderer draws, factors and textures
// (their lobes in material_layers.glsl); without (gltf.frag), a smaller
// shader for the materials that use none. Points and lines without normals
// are drawn unlit (colour + emission).
// Textures absent from a material are 1x1 white (normal: flat) and their
// flag bit is clear. Colour is linear; the target's format encodes it.
// With LANTERNA_TRACED (gltf_traced.frag, gltf_extended_traced.frag) the
// lights a ray-traced shadow pass found hidden send nothing, and a
// ray-traced ambient occlusion scales every image-based term with the
// material's occlusion, both read at this pixel.

#ifdef LANTERNA_TRACED
#define LANTERNA_SHADOWS
#endif
#include "lighting.glsl"
#include "pbr.glsl"
#ifdef KHR_MATERIALS_EXTENSIONS
#include "thin_film.glsl"
#endif

// Bindless (gltf_bindless.frag, gltf_bindless_extended.frag): every
// primitive's material in one storage buffer, its textures and samplers
// numbers into the heap of set 1; the vertex stage passes the primitive's
// material number (flat). Draws of different materials then share every
// binding, and one indirect call draws them.
#ifdef BINDLESS
struct MaterialData {
#else
layout(set = 0, binding = 1) uniform Material {
#endif
    vec4 baseColor;
    vec4 emissive;     // rgb: factor x emissive strength, a: KHR_materials_ior's ior
    vec4 params;       // x metallic, y roughness, z normal scale, w occlusion strength
    vec4 alpha;        // x cutoff, y mode (0 opaque, 1 mask, 2 blend), z unlit, w double-sided
    uvec4 more;        // y bits of the textures present (by slot), z alpha-to-coverage
    vec4 dielectric;   // rgb: the dielectric's f0 (KHR_materials_ior x _specular colour), a: specular weight
    vec4 layers;       // KHR_materials_clearcoat: x factor, y roughness, z f0;
                       // w: KHR_materials_transmission's factor
    vec4 volume;       // KHR_materials_volume: x thickness (world units), y attenuation
                       // distance (0: none); z KHR_materials_dispersion; w the
                       // clearcoat normal texture's scale
    vec4 attenuation;  // rgb: KHR_materials_volume's attenuation colour
    vec4 iridescence;  // KHR_materials_iridescence: x factor, y film ior, z thickness (nm;
                       // the maximum), w the minimum (with a thickness texture)
    vec4 anisotropy;   // KHR_materials_anisotropy: x cos, y sin of the rotation, z strength
    vec4 diffuseThrough; // KHR_materials_diffuse_transmission: rgb colour, a factor
    vec4 sheen;        // KHR_materials_sheen: rgb colour, a roughness
    uvec4 uvSets[5];   // the uv set of slot k at [k / 4][k % 4]
    vec4 transform[38]; // per slot two rows of a 2x3 matrix
#ifdef BINDLESS
    uvec4 textureIndex[5]; // slot k's image in textures[] at [k / 4][k % 4]
    uvec4 samplerIndex[5]; // and its sampler in samplers[]
};
layout(set = 0, binding = 1) readonly buffer Materials {
    MaterialData materials[];
};
layout(set = 1, binding = 0) uniform texture2D textures[];
layout(set = 1, binding = 1) uniform sampler samplers[];
layout(location = 6) flat in uint materialIndex;
#define material materials[materialIndex]
#define SLOT_TEXTURE(k) textures[nonuniformEXT(material.textureIndex[(k) / 4u][(k) % 4u])]
#define SLOT_SAMPLER(k) samplers[nonuniformEXT(material.samplerIndex[(k) / 4u][(k) % 4u])]
#define baseColorTexture SLOT_TEXTURE(0u)
#define baseColorSampler SLOT_SAMPLER(0u)
#define metallicRoughnessTexture SLOT_TEXTURE(1u)
#define metallicRoughnessSampler SLOT_SAMPLER(1u)
#define normalTexture SLOT_TEXTURE(2u)
#define normalSampler SLOT_SAMPLER(2u)
#define occlusionTexture SLOT_TEXTURE(3u)
#define occlusionSampler SLOT_SAMPLER(3u)
#define emissiveTexture SLOT_TEXTURE(4u)
#define emissiveSampler SLOT_SAMPLER(4u)
#ifdef KHR_MATERIALS_EXTENSIONS
#define specularColorTexture SLOT_TEXTURE(5u)
#define specularColorSampler SLOT_SAMPLER(5u)
#define specularTexture SLOT_TEXTURE(6u)
#define specularSampler SLOT_SAMPLER(6u)
#define clearcoatTexture SLOT_TEXTURE(7u)
#define clearcoatSampler SLOT_SAMPLER(7u)
#define clearcoatRoughnessTexture SLOT_TEXTURE(8u)
#define clearcoatRoughnessSampler SLOT_SAMPLER(8u)
#define clearcoatNormalTexture SLOT_TEXTURE(9u)
#define clearcoatNormalSampler SLOT_SAMPLER(9u)
#define transmissionTexture SLOT_TEXTURE(10u)
#define transmissionSampler SLOT_SAMPLER(10u)
#define thicknessTexture SLOT_TEXTURE(11u)
#define thicknessSampler SLOT_SAMPLER(11u)
#define sheenColorTexture SLOT_TEXTURE(12u)
#define sheenColorSampler SLOT_SAMPLER(12u)
#define sheenRoughnessTexture SLOT_TEXTURE(13u)
#define sheenRoughnessSampler SLOT_SAMPLER(13u)
#define iridescenceTexture SLOT_TEXTURE(14u)
#define iridescenceSampler SLOT_SAMPLER(14u)
#define iridescenceThicknessTexture SLOT_TEXTURE(15u)
#define iridescenceThicknessSampler SLOT_SAMPLER(15u)
#define anisotropyTexture SLOT_TEXTURE(16u)
#define anisotropySampler SLOT_SAMPLER(16u)
#define diffuseTransmissionTexture SLOT_TEXTURE(17u)
#define diffuseTransmissionSampler SLOT_SAMPLER(17u)
#define diffuseTransmissionColorTexture SLOT_TEXTURE(18u)
#define diffuseTransmissionColorSampler SLOT_SAMPLER(18u)
#endif
#else
} material;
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
#ifdef KHR_MATERIALS_EXTENSIONS
// The KHR_materials extensions' textures, slot k at 15 + k, its sampler at
// 35 + k.
layout(set = 0, binding = 20) uniform texture2D specularColorTexture;
layout(set = 0, binding = 21) uniform texture2D specularTexture;
layout(set = 0, binding = 22) uniform texture2D clearcoatTexture;
layout(set = 0, binding = 23) uniform texture2D clearcoatRoughnessTexture;
layout(set = 0, binding = 24) uniform texture2D clearcoatNormalTexture;
layout(set = 0, binding = 25) uniform texture2D transmissionTexture;
layout(set = 0, binding = 26) uniform texture2D thicknessTexture;
layout(set = 0, binding = 27) uniform texture2D sheenColorTexture;
layout(set = 0, binding = 28) uniform texture2D sheenRoughnessTexture;
layout(set = 0, binding = 29) uniform texture2D iridescenceTexture;
layout(set = 0, binding = 30) uniform texture2D iridescenceThicknessTexture;
layout(set = 0, binding = 31) uniform texture2D anisotropyTexture;
layout(set = 0, binding = 32) uniform texture2D diffuseTransmissionTexture;
layout(set = 0, binding = 33) uniform texture2D diffuseTransmissionColorTexture;
layout(set = 0, binding = 40) uniform sampler specularColorSampler;
layout(set = 0, binding = 41) uniform sampler specularSampler;
layout(set = 0, binding = 42) uniform sampler clearcoatSampler;
layout(set = 0, binding = 43) uniform sampler clearcoatRoughnessSampler;
layout(set = 0, binding = 44) uniform sampler clearcoatNormalSampler;
layout(set = 0, binding = 45) uniform sampler transmissionSampler;
layout(set = 0, binding = 46) uniform sampler thicknessSampler;
layout(set = 0, binding = 47) uniform sampler sheenColorSampler;
layout(set = 0, binding = 48) uniform sampler sheenRoughnessSampler;
layout(set = 0, binding = 49) uniform sampler iridescenceSampler;
layout(set = 0, binding = 50) uniform sampler iridescenceThicknessSampler;
layout(set = 0, binding = 51) uniform sampler anisotropySampler;
layout(set = 0, binding = 52) uniform sampler diffuseTransmissionSampler;
layout(set = 0, binding = 53) uniform sampler diffuseTransmissionColorSampler;
#endif
#endif
layout(set = 0, binding = 4) uniform texture2D splitSum;
#ifdef KHR_MATERIALS_EXTENSIONS
// The scene drawn before the transmissive surfaces, mipmapped, the size of
// the target (KHR_materials_transmission).
layout(set = 0, binding = 16) uniform texture2D transmitted;
// KHR_materials_sheen's lobe albedo E(n.v, roughness) in r, and in g the
// Khronos renderer's table for the light of the Charlie-filtered
// environment; texel centres at (i, j) / (size - 1).
layout(set = 0, binding = 17) uniform texture2D sheenAlbedo;
// The environment filtered with the Charlie distribution, the levels as
// the prefiltered environment's (black when there is none).
layout(set = 0, binding = 18) uniform textureCube sheenEnvironment;
#endif

#ifdef LANTERNA_TRACED
// Per pixel of the target: what of the ambient light reaches the surface
// (ray_traced_occlusion.comp.wgsl), and what of lights 0-3 and 4-7
// reaches it (ray_traced_shadows.comp.wgsl); 1x1 (all light) when one is
// not traced.
layout(set = 0, binding = 60) uniform texture2D tracedOcclusion;
layout(set = 0, binding = 61) uniform texture2D tracedVisibility;
layout(set = 0, binding = 62) uniform texture2D tracedVisibility2;
#endif

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;
layout(location = 3) in vec2 uv0;
layout(location = 4) in vec2 uv1;
layout(location = 5) in vec4 color;
layout(location = 0) out vec4 outColor;

// The uv of slot k's texture: its set, through its transform.
vec2 uvOf(uint k) {
    uint set = material.uvSets[k / 4u][k % 4u];
    vec2 uv = set == 1u ? uv1 : uv0;
    vec4 r0 = material.transform[2u * k];
    vec4 r1 = material.transform[2u * k + 1u];
    return vec2(dot(r0.xyz, vec3(uv, 1.0)), dot(r1.xyz, vec3(uv, 1.0)));
}

bool has(uint k) {
    return (material.more.y & (1u << k)) != 0u;
}

#ifdef KHR_MATERIALS_EXTENSIONS
// Slot k's texel at this fragment (only where has(k)).
vec4 specularColorTexel() {
    return texture(sampler2D(specularColorTexture, specularColorSampler), uvOf(5u));
}

vec4 specularTexel() {
    return texture(sampler2D(specularTexture, specularSampler), uvOf(6u));
}

vec4 clearcoatTexel() {
    return texture(sampler2D(clearcoatTexture, clearcoatSampler), uvOf(7u));
}

vec4 clearcoatRoughnessTexel() {
    return texture(sampler2D(clearcoatRoughnessTexture, clearcoatRoughnessSampler), uvOf(8u));
}

vec4 clearcoatNormalTexel() {
    return texture(sampler2D(clearcoatNormalTexture, clearcoatNormalSampler), uvOf(9u));
}

vec4 transmissionTexel() {
    return texture(sampler2D(transmissionTexture, transmissionSampler), uvOf(10u));
}

vec4 thicknessTexel() {
    return texture(sampler2D(thicknessTexture, thicknessSampler), uvOf(11u));
}

vec4 sheenColorTexel() {
    return texture(sampler2D(sheenColorTexture, sheenColorSampler), uvOf(12u));
}

vec4 sheenRoughnessTexel() {
    return texture(sampler2D(sheenRoughnessTexture, sheenRoughnessSampler), uvOf(13u));
}

vec4 iridescenceTexel() {
    return texture(sampler2D(iridescenceTexture, iridescenceSampler), uvOf(14u));
}

vec4 iridescenceThicknessTexel() {
    return texture(sampler2D(iridescenceThicknessTexture, iridescenceThicknessSampler), uvOf(15u));
}

vec4 anisotropyTexel() {
    return texture(sampler2D(anisotropyTexture, anisotropySampler), uvOf(16u));
}

vec4 diffuseTransmissionTexel() {
    return texture(sampler2D(diffuseTransmissionTexture, diffuseTransmissionSampler), uvOf(17u));
}

vec4 diffuseTransmissionColorTexel() {
    return texture(sampler2D(diffuseTransmissionColorTexture, diffuseTransmissionColorSampler), uvOf(18u));
}


#include "material_layers.glsl"
#endif

void main() {
    vec4 base = material.baseColor * color;
    if (has(0u)) {
        base = base * texture(sampler2D(baseColorTexture, baseColorSampler),
            uvOf(0u));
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
            uvOf(4u)).rgb;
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
    // The tangent frame about the geometric normal (zero without tangents).
    vec3 frameT = vec3(0.0);
    vec3 frameB = vec3(0.0);
    {
        vec3 t = tangent.xyz - n * dot(n, tangent.xyz);
        if (length(t) > 1e-6) {
            frameT = normalize(t);
            frameB = cross(n, frameT) * (tangent.w < 0.0 ? -1.0 : 1.0);
        }
    }
    vec3 geometric = n;
    if (has(2u)) {
        vec3 t = frameT;
        if (dot(t, t) > 0.0) {
            vec3 b = frameB;
            vec3 tn = texture(sampler2D(normalTexture, normalSampler),
                uvOf(2u)).xyz * 2.0 - 1.0;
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
            uvOf(1u));
        roughness = roughness * mr.g;
        m = m * mr.b;
    }
    m = clamp(m, 0.0, 1.0);
    roughness = clamp(roughness, 0.0, 1.0);
    float occlusion = 1.0;
    if (has(3u)) {
        float texel = texture(sampler2D(occlusionTexture, occlusionSampler),
            uvOf(3u)).r;
        occlusion = 1.0 + material.params.w * (texel - 1.0);
    }
#ifdef LANTERNA_TRACED
    {
        // This pixel's texels, clamped to the images (a 1x1 stand-in
        // reads its one).
        ivec2 pixel = ivec2(gl_FragCoord.xy);
        ivec2 lastO = textureSize(sampler2D(tracedOcclusion, linear), 0) - ivec2(1);
        ivec2 lastV = textureSize(sampler2D(tracedVisibility, linear), 0) - ivec2(1);
        occlusion = occlusion
            * texelFetch(sampler2D(tracedOcclusion, linear), clamp(pixel, ivec2(0), lastO), 0).r;
        lightsSeenLow = texelFetch(sampler2D(tracedVisibility, linear),
            clamp(pixel, ivec2(0), lastV), 0);
        lightsSeenHigh = texelFetch(sampler2D(tracedVisibility2, linear),
            clamp(pixel, ivec2(0), lastV), 0);
    }
#endif
    vec3 w = normalize(scene.eye.xyz - worldPos);
    float alpha = roughness * roughness;
    vec2 ab = texture(sampler2D(splitSum, linear), vec2(clamp(dot(n, w), 0.0, 1.0), roughness)).rg;
#ifdef KHR_MATERIALS_EXTENSIONS
    // The extensions' factors times their textures (slots 5 to 18).
    vec3 f0d = material.dielectric.rgb;
    float sw = material.dielectric.a;
    if (has(5u)) {
        f0d = min(f0d * specularColorTexel().rgb, vec3(1.0));
    }
    if (has(6u)) {
        sw = sw * specularTexel().a;
    }
    float coatFactor = material.layers.x * (has(7u) ? clearcoatTexel().r : 1.0);
    float coatRoughness = clamp(material.layers.y * (has(8u) ? clearcoatRoughnessTexel().g : 1.0),
        0.0, 1.0);
    if (has(9u) && dot(frameT, frameT) > 0.0) {
        // The clearcoat's own normal map, in the geometric frame.
        vec3 tn = clearcoatNormalTexel().xyz * 2.0 - 1.0;
        tn = normalize(tn * vec3(material.volume.w, material.volume.w, 1.0));
        coatNormal = normalize(frameT * tn.x + frameB * tn.y + geometric * tn.z);
    }
    float t = material.layers.w * (has(10u) ? transmissionTexel().r : 1.0);
    volumeThickness = material.volume.x * (has(11u) ? thicknessTexel().g : 1.0);
    vec3 sheenColor = material.sheen.rgb * (has(12u) ? sheenColorTexel().rgb : vec3(1.0));
    float sheenRoughness = clamp(material.sheen.a * (has(13u) ? sheenRoughnessTexel().a : 1.0),
        0.0, 1.0);
    float film = material.iridescence.x * (has(14u) ? iridescenceTexel().r : 1.0);
    float filmThickness = has(15u)
        ? mix(material.iridescence.w, material.iridescence.z, iridescenceThicknessTexel().g)
        : material.iridescence.z;
    vec2 grainDirection = vec2(1.0, 0.0);
    float strength = clamp(material.anisotropy.z, 0.0, 1.0);
    if (has(16u)) {
        vec3 texel = anisotropyTexel().rgb;
        grainDirection = texel.rg * 2.0 - 1.0;
        strength = clamp(strength * texel.b, 0.0, 1.0);
    }
    float dt = material.diffuseThrough.a * (has(17u) ? diffuseTransmissionTexel().a : 1.0);
    vec3 dtColor = material.diffuseThrough.rgb
        * (has(18u) ? diffuseTransmissionColorTexel().rgb : vec3(1.0));
    // The image-based light, layer over layer in the Khronos renderer's
    // order; the lights below, each through every layer in one loop.
    vec3 ambient;
    bool anisotropic = strength > 0.0 && dot(frameT, frameT) > 0.0
        && dot(grainDirection, grainDirection) > 0.0;
    vec3 grain = vec3(0.0);
    vec3 across = vec3(0.0);
    if (anisotropic) {
        // KHR_materials_anisotropy: the grain along the tangent frame
        // (its texture's direction) turned by the rotation, its cross with
        // the geometric normal.
        vec2 c = vec2(material.anisotropy.x, material.anisotropy.y);
        vec2 d = vec2(c.x * grainDirection.x - c.y * grainDirection.y,
            c.y * grainDirection.x + c.x * grainDirection.y);
        grain = normalize(frameT * d.x + frameB * d.y);
        across = cross(geometric, grain);
        ambient = ambientPbrWith(n, w, base.rgb, m, ab, occlusion, roughness, f0d, sw,
            prefilteredAnisotropic(n, w, roughness, strength, across));
    } else {
        ambient = ambientPbr(n, w, base.rgb, m, ab, occlusion, roughness, f0d, sw);
    }
    float nw = clamp(dot(n, w), 0.0, 1.0);
    vec3 filmFd = vec3(0.0);
    vec3 filmFm = vec3(0.0);
    if (film > 0.0) {
        // KHR_materials_iridescence: the BRDF and the image-based light
        // with the film's Fresnel, mixed in by the factor.
        float filmIor = material.iridescence.y;
        filmFd = thinFilmFresnel(1.0, filmIor, nw, filmThickness, f0d);
        filmFm = thinFilmFresnel(1.0, filmIor, nw, filmThickness, base.rgb);
        vec3 s = prefilteredAt(n, w, roughness);
        vec3 filmAmbient = occlusion
            * mix(rgbMix(ambientLight(n) * base.rgb, s, filmFd), s * filmFm, m);
        ambient = mix(ambient, filmAmbient, film);
    }
    if (dt > 0.0) {
        // KHR_materials_diffuse_transmission, under what the specular
        // transmission leaves of the diffuse (1 - t).
        ambient += (1.0 - t) * occlusion * ambientDiffuseThrough(n, w, base.rgb, m, ab, roughness,
            f0d, sw, dt, dtColor);
    }
    float ior = material.emissive.a;
    if (t > 0.0) {
        ambient += occlusion * ambientThrough(n, w, base.rgb, m, ab, roughness, f0d, sw, t, ior);
    }
    bool sheen = max(sheenColor.r, max(sheenColor.g, sheenColor.b)) > 0.0;
    if (sheen) {
        // KHR_materials_sheen over the rest (its image-based light from the
        // Charlie-filtered environment at the sheen's roughness, as the
        // Khronos renderer reads it).
        float e = sheenAlbedoAt(nw, sheenRoughness);
        float cMax = max(sheenColor.r, max(sheenColor.g, sheenColor.b));
        ambient = ambient * (1.0 - cMax * e) + occlusion * sheenLightAt(n, w, sheenRoughness)
            * sheenColor * sheenIblAt(nw, sheenRoughness);
    }
    // KHR_materials_clearcoat: a white GGX lobe mixed over the rest by its
    // factor times its Fresnel, as the Khronos renderer layers it.
    float k = coatFactor > 0.0
        ? coatFactor * schlick(vec3(material.layers.z), clamp(dot(coatNormal, w), 0.0, 1.0)).x
        : 0.0;
    if (k > 0.0) {
        ambient = mix(ambient, occlusion * prefilteredAt(coatNormal, w, coatRoughness), k);
        emission = emission * (1.0 - k);
    }
    vec3 direct = vec3(0.0);
    for (uint i = 0u; i < scene.counts.x; i = i + 1u) {
        vec3 d;
        vec3 l;
        vec3 position;
        uint kind = sceneLight(i, worldPos, d, l, position);
        vec3 c = anisotropic
            ? lightAnisotropic(d, l, n, w, base.rgb, m, alpha, f0d, sw, grain, across, strength)
            : lightPbr(d, l, n, w, base.rgb, m, alpha, f0d, sw);
        if (film > 0.0) {
            c = mix(c, lightFilm(d, l, n, w, base.rgb, m, alpha, filmFd, filmFm), film);
        }
        if (dt > 0.0) {
            c += (1.0 - t) * lightDiffuseThrough(d, l, n, w, base.rgb, m, f0d, sw, dt, dtColor);
        }
        if (t > 0.0) {
            c += lightThrough(d, l, position, kind, n, w, base.rgb, m, alpha, f0d, sw, t, ior);
        }
        if (sheen) {
            c = lightSheen(d, l, n, w, c, sheenColor, sheenRoughness);
        }
        if (k > 0.0) {
            c = mix(c, lightCoat(d, l, coatNormal, w, coatRoughness * coatRoughness), k);
        }
        direct += c;
    }
#else
    vec3 f0d = material.dielectric.rgb;
    float sw = material.dielectric.a;
    vec3 direct = directPbr(worldPos, n, w, base.rgb, m, alpha, f0d, sw);
    vec3 ambient = ambientPbr(n, w, base.rgb, m, ab, occlusion, roughness, f0d, sw);
#endif
    // Unclamped into a linear HDR target (tone mapping follows); an 8-bit
    // target clamps on write, before blending, as Vulkan clamps fixed-point
    // attachments.
    outColor = vec4(clamp(direct + ambient + emission, vec3(0.0), vec3(65504.0)), outAlpha);
}
