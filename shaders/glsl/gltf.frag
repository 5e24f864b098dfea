#version 450
// glTF 2.0 materials with the metallic-roughness BRDF (pbr.glsl): base
// colour factor x texture x COLOR_0; metallic-roughness texture (B metal,
// G rough); normal texture with scale; occlusion texture with strength;
// emissive factor x texture x strength; alpha OPAQUE / MASK (cutoff) /
// BLEND; double-sided surfaces lit from the side they are seen from;
// KHR_texture_transform and texCoord per texture; KHR_materials_unlit;
// KHR_materials_ior, the factors of KHR_materials_specular, of
// KHR_materials_clearcoat, of KHR_materials_transmission with _volume and
// _dispersion, of KHR_materials_diffuse_transmission, of
// KHR_materials_iridescence, of KHR_materials_anisotropy and of
// KHR_materials_sheen.
// Points and
// lines without normals are drawn unlit (colour + emission).
// Textures absent from a material are 1x1 white (normal: flat) and their
// flag bit is clear. Colour is linear; the target's format encodes it.

#include "lighting.glsl"
#include "pbr.glsl"
#include "thin_film.glsl"

layout(set = 0, binding = 1) uniform Material {
    vec4 baseColor;
    vec4 emissive;     // rgb: factor x emissive strength, a: KHR_materials_ior's ior
    vec4 params;       // x metallic, y roughness, z normal scale, w occlusion strength
    vec4 alpha;        // x cutoff, y mode (0 opaque, 1 mask, 2 blend), z unlit, w double-sided
    uvec4 texCoord;    // uv set of base colour, metallic-roughness, normal, occlusion
    uvec4 more;        // x uv set of emissive, y bits of the textures present, z alpha-to-coverage
    vec4 dielectric;   // rgb: the dielectric's f0 (KHR_materials_ior x _specular colour), a: specular weight
    vec4 layers;       // KHR_materials_clearcoat: x factor, y roughness, z f0;
                       // w: KHR_materials_transmission's factor
    vec4 volume;       // KHR_materials_volume: x thickness (world units), y attenuation
                       // distance (0: none); z KHR_materials_dispersion
    vec4 attenuation;  // rgb: KHR_materials_volume's attenuation colour
    vec4 iridescence;  // KHR_materials_iridescence: x factor, y film ior, z thickness (nm)
    vec4 anisotropy;   // KHR_materials_anisotropy: x cos, y sin of the rotation, z strength
    vec4 diffuseThrough; // KHR_materials_diffuse_transmission: rgb colour, a factor
    vec4 sheen;        // KHR_materials_sheen: rgb colour, a roughness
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
// The scene drawn before the transmissive surfaces, mipmapped, the size of
// the target (KHR_materials_transmission).
layout(set = 0, binding = 16) uniform texture2D transmitted;
// KHR_materials_sheen's lobe albedo E(n.v, roughness) in r, texel centres
// at (i, j) / (size - 1).
layout(set = 0, binding = 17) uniform texture2D sheenAlbedo;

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

// KHR_materials_transmission's roughness through a surface of index ior.
float throughRoughness(float roughness, float ior) {
    return roughness * clamp(ior * 2.0 - 2.0, 0.0, 1.0);
}

// Sum over the lights of L_l pi clamp(n.d) times the BRDF with a thin
// film's Fresnel fd (the dielectric's) and fm (the metal's) in place of
// Schlick's (KHR_materials_iridescence).
vec3 directFilm(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 fd, vec3 fm) {
    vec3 sum = vec3(0.0);
    float a2 = alpha * alpha;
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
        vec3 h = normalize(d + w);
        float nh = dot(n, h);
        float q = nh * nh * (a2 - 1.0) + 1.0;
        float dv = a2 / max(PI * q * q, 1e-12) * visibility(dot(n, d), dot(n, w), alpha);
        vec3 f = mix(rgbMix(b / PI, vec3(dv), fd), dv * fm, m);
        sum = sum + l * PI * f * clamp(dot(n, d), 0.0, 1.0);
    }
    return sum;
}

// KHR_materials_anisotropy's GGX, the Khronos renderer's: the distribution
// and visibility stretched along t (roughness mix(alpha, 1, s^2)) and not
// along b (alpha).
float anisotropicDV(vec3 n, vec3 d, vec3 w, vec3 t, vec3 b, float alpha, float s) {
    vec3 h = normalize(d + w);
    float at = mix(alpha, 1.0, s * s);
    float ab = clamp(alpha, 0.001, 1.0);
    float nl = clamp(dot(n, d), 0.0, 1.0);
    float nh = clamp(dot(n, h), 0.001, 1.0);
    float nv = dot(n, w);
    float a2 = at * ab;
    vec3 f = vec3(ab * dot(t, h), at * dot(b, h), a2 * nh);
    float w2 = a2 / dot(f, f);
    float dist = a2 * w2 * w2 / PI;
    float gv = nl * length(vec3(at * dot(t, w), ab * dot(b, w), nv));
    float gl = nv * length(vec3(at * dot(t, d), ab * dot(b, d), nl));
    float vis = clamp(0.5 / (gv + gl), 0.0, 1.0);
    return vis * dist;
}

// directPbr with KHR_materials_anisotropy's specular lobe.
vec3 directAnisotropic(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d,
    float sw, vec3 t, vec3 bt, float s) {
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
        vec3 h = normalize(d + w);
        float vh = abs(dot(w, h));
        float dv = anisotropicDV(n, d, w, t, bt, alpha, s);
        vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - vh, 0.0, 1.0), 5.0);
        vec3 dielectric = (vec3(1.0) - fd) * b / PI + fd * dv;
        vec3 metal = schlick(b, vh) * dv;
        sum = sum + l * PI * mix(dielectric, metal, m) * clamp(dot(n, d), 0.0, 1.0);
    }
    return sum;
}

// The prefiltered environment about KHR_materials_anisotropy's bent
// normal: the normal leaned toward the grain `bt` as the lobe stretches.
vec3 prefilteredAnisotropic(vec3 n, vec3 w, float roughness, float s, vec3 bt) {
    vec3 across = cross(bt, w);
    vec3 grainNormal = cross(across, bt);
    float bend = 1.0 - s * (1.0 - roughness);
    float bend4 = bend * bend * bend * bend;
    vec3 bent = normalize(mix(grainNormal, n, bend4));
    return prefilteredAt(bent, w, roughness);
}

// KHR_materials_sheen's Charlie distribution at n.h, sheen roughness r.
float charlie(float r, float nh) {
    float alpha = max(r, 1e-6) * max(r, 1e-6);
    float inv = 1.0 / alpha;
    float sin2 = max(1.0 - nh * nh, 0.0);
    return (2.0 + inv) * pow(sin2, inv * 0.5) / (2.0 * PI);
}

float lambdaSheenFit(float x, float alpha) {
    float t = (1.0 - alpha) * (1.0 - alpha);
    float a = mix(21.5473, 25.3245, t);
    float b = mix(3.82987, 3.32435, t);
    float c = mix(0.19823, 0.16801, t);
    float d = mix(-1.97760, -1.27393, t);
    float e = mix(-4.32054, -4.85967, t);
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

float lambdaSheen(float cosTheta, float alpha) {
    if (abs(cosTheta) < 0.5) {
        return exp(lambdaSheenFit(cosTheta, alpha));
    }
    return exp(2.0 * lambdaSheenFit(0.5, alpha) - lambdaSheenFit(1.0 - cosTheta, alpha));
}

// KHR_materials_sheen's visibility (Estevez and Kulla's fitted lambda).
float sheenVisibility(float nl, float nv, float r) {
    float alpha = max(r, 1e-6) * max(r, 1e-6);
    float denominator = (1.0 + lambdaSheen(nv, alpha) + lambdaSheen(nl, alpha)) * (4.0 * nv * nl);
    return denominator > 0.0 ? clamp(1.0 / denominator, 0.0, 1.0) : 1.0;
}

// The sheen lobe's albedo, bilinear between the table's texel centres.
float sheenAlbedoAt(float nv, float r) {
    vec2 size = vec2(textureSize(sheenAlbedo, 0));
    vec2 uv = (vec2(clamp(nv, 0.0, 1.0), clamp(r, 0.0, 1.0)) * (size - 1.0) + 0.5) / size;
    return texture(sampler2D(sheenAlbedo, linear), uv).r;
}

// How the direct light changes under KHR_materials_sheen: each light's
// Charlie lobe added and its energy taken from the BRDF beneath.
vec3 directSheen(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d, float sw,
    vec3 color, float r) {
    vec3 sum = vec3(0.0);
    float nv = clamp(dot(n, w), 0.0, 1.0);
    float cMax = max(color.r, max(color.g, color.b));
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
        float nl = clamp(dot(n, d), 0.0, 1.0);
        vec3 h = normalize(d + w);
        vec3 lobe = color * charlie(r, clamp(dot(n, h), 0.0, 1.0)) * sheenVisibility(nl, nv, r);
        float scaling = min(1.0 - cMax * sheenAlbedoAt(nv, r), 1.0 - cMax * sheenAlbedoAt(nl, r));
        vec3 base = l * PI * brdf(n, d, w, b, m, alpha, f0d, sw) * nl;
        sum = sum + l * PI * lobe * nl + (scaling - 1.0) * base;
    }
    return sum;
}

// The ray through a volume of the material's thickness (KHR_materials_volume)
// refracted at index ior: zero for a thin wall.
vec3 throughRay(vec3 n, vec3 w, float ior) {
    float thickness = material.volume.x;
    if (thickness <= 0.0) {
        return vec3(0.0);
    }
    return normalize(refract(-w, n, 1.0 / ior)) * thickness;
}

// Beer's law over `distance` (KHR_materials_volume): the attenuation
// colour to the power distance / attenuation distance.
vec3 attenuated(vec3 radiance, float distance) {
    float d = material.volume.y;
    if (d <= 0.0) {
        return radiance;
    }
    return radiance * pow(max(material.attenuation.rgb, vec3(1e-6)), vec3(distance / d));
}

// The scene behind, where the ray through the surface at index ior leaves
// it (the pixel itself for a thin wall), blurred by the roughness.
vec3 behindAt(vec3 n, vec3 w, float roughness, float ior) {
    vec2 size = vec2(textureSize(transmitted, 0));
    vec2 uv = gl_FragCoord.xy / size;
    vec3 ray = throughRay(n, w, ior);
    if (dot(ray, ray) > 0.0) {
        vec4 clip = scene.viewProj * vec4(worldPos + ray, 1.0);
        uv = clip.xy / clip.w * 0.5 + 0.5;
    }
    float lod = log2(size.x) * throughRoughness(roughness, ior);
    return attenuated(textureLod(sampler2D(transmitted, linear), uv, lod).rgb, length(ray));
}

// How the direct light changes when `t` of the dielectric's diffuse is
// light through the surface, as the Khronos renderer draws it: each
// light's Lambert term replaced by (1 - F) b D Vis about the light
// mirrored through the surface (seen from where the ray through the
// volume leaves it, attenuated along it), weighted by the dielectric's
// (1 - F).
vec3 directThrough(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d,
    float sw, float t, float ior) {
    vec3 ray = throughRay(n, w, ior);
    vec3 sum = vec3(0.0);
    float at = throughRoughness(alpha, ior);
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
        vec3 h = normalize(d + w);
        vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - abs(dot(w, h)), 0.0, 1.0), 5.0);
        vec3 toLight = kind == 0u ? position : position - worldPos;
        vec3 dt = normalize(toLight - ray);
        vec3 mirrored = normalize(dt - 2.0 * n * dot(dt, n));
        vec3 hm = normalize(mirrored + w);
        float nh = clamp(dot(n, hm), 0.0, 1.0);
        float a2 = at * at;
        float q = nh * nh * (a2 - 1.0) + 1.0;
        float dv = a2 / max(PI * q * q, 1e-12)
            * visibility(clamp(dot(n, mirrored), 0.0, 1.0), clamp(dot(n, w), 0.0, 1.0), at);
        vec3 through = attenuated(
            (vec3(1.0) - schlick(f0d, clamp(dot(w, hm), 0.0, 1.0))) * b * dv, length(ray));
        vec3 lambert = b / PI * clamp(dot(n, d), 0.0, 1.0);
        sum = sum + l * PI * (1.0 - m) * (vec3(1.0) - fd) * t * (through - lambert);
    }
    return sum;
}

// How the direct light changes when `dt` of the dielectric's diffuse
// passes through the surface, scattered (KHR_materials_diffuse_transmission):
// each light's Lambert term replaced by Lambert's about -n with colour c,
// attenuated through the volume's thickness.
vec3 directDiffuseThrough(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, vec3 f0d, float sw,
    float dt, vec3 c) {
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
        vec3 h = normalize(d + w);
        vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - abs(dot(w, h)), 0.0, 1.0), 5.0);
        vec3 behind = attenuated(c / PI * clamp(dot(-n, d), 0.0, 1.0), material.volume.x);
        vec3 lambert = b / PI * clamp(dot(n, d), 0.0, 1.0);
        sum = sum + l * PI * (1.0 - m) * (vec3(1.0) - fd) * dt * (behind - lambert);
    }
    return sum;
}

// How the image-based light changes: E(n) b replaced, by `dt`, by the
// light from behind, E(-n) c, attenuated through the volume's thickness.
vec3 ambientDiffuseThrough(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float roughness, vec3 f0d,
    float sw, float dt, vec3 c) {
    float nw = clamp(dot(n, w), 0.0, 1.0);
    vec3 fd = iblFresnel(f0d, sw, nw, roughness, ab);
    vec3 behind = attenuated(ambientLight(-n) * c, material.volume.x);
    return (1.0 - m) * (vec3(1.0) - fd) * dt * (behind - ambientLight(n) * b);
}

// How the image-based light changes: the dielectric's diffuse E(n) b
// replaced, by `t`, by the scene behind (sampled where this pixel is, the
// blur of its roughness) times b and (1 - the split sum's specular).
vec3 ambientThrough(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float roughness, vec3 f0d, float sw,
    float t, float ior) {
    vec3 behind;
    float dispersion = material.volume.z;
    if (dispersion > 0.0 && material.volume.x > 0.0) {
        // KHR_materials_dispersion: each channel through its own index,
        // spread by (ior - 1) 0.025 dispersion about the material's.
        float spread = (ior - 1.0) * 0.025 * dispersion;
        behind = vec3(behindAt(n, w, roughness, ior - spread).r,
            behindAt(n, w, roughness, ior).g,
            behindAt(n, w, roughness, ior + spread).b);
    } else {
        behind = behindAt(n, w, roughness, ior);
    }
    float nw = clamp(dot(n, w), 0.0, 1.0);
    vec3 through = (vec3(1.0) - (f0d * ab.x + vec3(ab.y))) * behind * b;
    vec3 fd = iblFresnel(f0d, sw, nw, roughness, ab);
    return (1.0 - m) * (vec3(1.0) - fd) * t * (through - ambientLight(n) * b);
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
    vec2 ab = texture(sampler2D(splitSum, linear), vec2(clamp(dot(n, w), 0.0, 1.0), roughness)).rg;
    float strength = clamp(material.anisotropy.z, 0.0, 1.0);
    vec3 direct;
    vec3 ambient;
    if (strength > 0.0 && dot(frameT, frameT) > 0.0) {
        // KHR_materials_anisotropy: the grain along the tangent frame
        // turned by the rotation (the mapped normal's frame, as the Khronos
        // renderer takes it), its cross with the geometric normal.
        vec3 grain = normalize(frameT * material.anisotropy.x + frameB * material.anisotropy.y);
        vec3 across = cross(geometric, grain);
        direct = directAnisotropic(worldPos, n, w, base.rgb, m, alpha, material.dielectric.rgb,
            material.dielectric.a, grain, across, strength);
        ambient = ambientPbrWith(n, w, base.rgb, m, ab, occlusion, roughness,
            material.dielectric.rgb, material.dielectric.a,
            prefilteredAnisotropic(n, w, roughness, strength, across));
    } else {
        direct = directPbr(worldPos, n, w, base.rgb, m, alpha, material.dielectric.rgb,
            material.dielectric.a);
        ambient = ambientPbr(n, w, base.rgb, m, ab, occlusion, roughness, material.dielectric.rgb,
            material.dielectric.a);
    }
    float film = material.iridescence.x;
    if (film > 0.0) {
        // KHR_materials_iridescence: the BRDF and the image-based light
        // with the film's Fresnel, mixed in by the factor.
        float nw = clamp(dot(n, w), 0.0, 1.0);
        float filmIor = material.iridescence.y;
        float thickness = material.iridescence.z;
        vec3 fd = thinFilmFresnel(1.0, filmIor, nw, thickness, material.dielectric.rgb);
        vec3 fm = thinFilmFresnel(1.0, filmIor, nw, thickness, base.rgb);
        direct = mix(direct, directFilm(worldPos, n, w, base.rgb, m, alpha, fd, fm), film);
        vec3 s = prefilteredAt(n, w, roughness);
        vec3 filmAmbient = occlusion * mix(rgbMix(ambientLight(n) * base.rgb, s, fd), s * fm, m);
        ambient = mix(ambient, filmAmbient, film);
    }
    float t = material.layers.w;
    float dt = material.diffuseThrough.a;
    if (dt > 0.0) {
        // KHR_materials_diffuse_transmission, under what the specular
        // transmission leaves of the diffuse (1 - t).
        vec3 c = material.diffuseThrough.rgb;
        direct += (1.0 - t) * directDiffuseThrough(worldPos, n, w, base.rgb, m,
            material.dielectric.rgb, material.dielectric.a, dt, c);
        ambient += (1.0 - t) * occlusion * ambientDiffuseThrough(n, w, base.rgb, m, ab, roughness,
            material.dielectric.rgb, material.dielectric.a, dt, c);
    }
    if (t > 0.0) {
        float ior = material.emissive.a;
        direct += directThrough(worldPos, n, w, base.rgb, m, alpha, material.dielectric.rgb,
            material.dielectric.a, t, ior);
        ambient += occlusion * ambientThrough(n, w, base.rgb, m, ab, roughness,
            material.dielectric.rgb, material.dielectric.a, t, ior);
    }
    vec3 sheenColor = material.sheen.rgb;
    if (max(sheenColor.r, max(sheenColor.g, sheenColor.b)) > 0.0) {
        // KHR_materials_sheen over the rest (its image-based light from the
        // prefiltered environment at the sheen's roughness).
        float r = clamp(material.sheen.a, 0.0, 1.0);
        direct += directSheen(worldPos, n, w, base.rgb, m, alpha, material.dielectric.rgb,
            material.dielectric.a, sheenColor, r);
        float e = sheenAlbedoAt(clamp(dot(n, w), 0.0, 1.0), r);
        float cMax = max(sheenColor.r, max(sheenColor.g, sheenColor.b));
        ambient = ambient * (1.0 - cMax * e) + occlusion * prefilteredAt(n, w, r) * sheenColor * e;
    }
    if (material.layers.x > 0.0) {
        // KHR_materials_clearcoat: a white GGX lobe mixed over the rest by
        // its factor times its Fresnel, as the Khronos renderer layers it.
        float coatRoughness = clamp(material.layers.y, 0.0, 1.0);
        float k = material.layers.x
            * schlick(vec3(material.layers.z), clamp(dot(coatNormal, w), 0.0, 1.0)).x;
        direct = mix(direct, directCoat(worldPos, coatNormal, w, coatRoughness * coatRoughness), k);
        ambient = mix(ambient, occlusion * prefilteredAt(coatNormal, w, coatRoughness), k);
        emission = emission * (1.0 - k);
    }
    // Unclamped into a linear HDR target (tone mapping follows); an 8-bit
    // target clamps on write, before blending, as Vulkan clamps fixed-point
    // attachments.
    outColor = vec4(clamp(direct + ambient + emission, vec3(0.0), vec3(65504.0)), outAlpha);
}
