// The KHR_materials extensions' lobes for gltf.frag, each as the Khronos
// glTF Sample Renderer draws it: how the direct and image-based light
// change under transmission (with volume and dispersion), diffuse
// transmission, iridescence's film, anisotropy's stretched lobe, sheen's
// Charlie lobe and clearcoat's layer. Included by gltf.frag after its
// material block, textures and inputs, which these read.

// KHR_materials_transmission's roughness through a surface of index ior.
float throughRoughness(float roughness, float ior) {
    return roughness * clamp(ior * 2.0 - 2.0, 0.0, 1.0);
}

// One light's L_l pi clamp(n.d) times the BRDF with a thin film's
// Fresnel fd (the dielectric's) and fm (the metal's) in place of
// Schlick's (KHR_materials_iridescence).
vec3 lightFilm(vec3 d, vec3 l, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 fd, vec3 fm) {
    float a2 = alpha * alpha;
    vec3 h = normalize(d + w);
    float nh = dot(n, h);
    float q = nh * nh * (a2 - 1.0) + 1.0;
    float dv = a2 / max(PI * q * q, 1e-12) * visibility(dot(n, d), dot(n, w), alpha);
    vec3 f = mix(rgbMix(b / PI, vec3(dv), fd), dv * fm, m);
    return l * PI * f * clamp(dot(n, d), 0.0, 1.0);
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

// lightPbr with KHR_materials_anisotropy's specular lobe.
vec3 lightAnisotropic(vec3 d, vec3 l, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d,
    float sw, vec3 t, vec3 bt, float s) {
    vec3 h = normalize(d + w);
    float vh = abs(dot(w, h));
    float dv = anisotropicDV(n, d, w, t, bt, alpha, s);
    vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - vh, 0.0, 1.0), 5.0);
    vec3 dielectric = (vec3(1.0) - fd) * b / PI + fd * dv;
    vec3 metal = schlick(b, vh) * dv;
    return l * PI * mix(dielectric, metal, m) * clamp(dot(n, d), 0.0, 1.0);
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

// The sheen table at n.v and sheen roughness r, bilinear between its texel
// centres: r the lobe's albedo, g the Khronos renderer's table for the
// light of the Charlie-filtered environment.
vec2 sheenTableAt(float nv, float r) {
    vec2 size = vec2(textureSize(sheenAlbedo, 0));
    vec2 uv = (vec2(clamp(nv, 0.0, 1.0), clamp(r, 0.0, 1.0)) * (size - 1.0) + 0.5) / size;
    return texture(sampler2D(sheenAlbedo, linear), uv).rg;
}

// The sheen lobe's albedo.
float sheenAlbedoAt(float nv, float r) {
    return sheenTableAt(nv, r).x;
}

// The Khronos renderer's table for sheen's image-based light.
float sheenIblAt(float nv, float r) {
    return sheenTableAt(nv, r).y;
}

// The light a sheen of roughness r reflects toward w: the Charlie-filtered
// environment at the reflection, or the ambient model there without an
// environment image.
vec3 sheenLightAt(vec3 n, vec3 w, float r) {
    vec3 reflected = 2.0 * n * dot(n, w) - w;
    uint levels = scene.counts.z;
    if (levels > 0u) {
        return textureLod(samplerCube(sheenEnvironment, linear), reflected,
            r * float(levels - 1u)).rgb;
    }
    return ambientLight(reflected);
}

// One light under KHR_materials_sheen, as the Khronos renderer layers it:
// the Charlie lobe added to `under` (the light's term of every layer
// beneath), scaled by the energy the lobe takes.
vec3 lightSheen(vec3 d, vec3 l, vec3 n, vec3 w, vec3 under, vec3 color, float r) {
    float nv = clamp(dot(n, w), 0.0, 1.0);
    float cMax = max(color.r, max(color.g, color.b));
    float nl = clamp(dot(n, d), 0.0, 1.0);
    vec3 h = normalize(d + w);
    vec3 lobe = color * charlie(r, clamp(dot(n, h), 0.0, 1.0)) * sheenVisibility(nl, nv, r);
    float scaling = min(1.0 - cMax * sheenAlbedoAt(nv, r), 1.0 - cMax * sheenAlbedoAt(nl, r));
    return l * PI * lobe * nl + under * scaling;
}

// KHR_materials_volume's thickness here (its factor times its texture),
// set by main before any light is summed.
float volumeThickness = 0.0;

// The ray through a volume of the material's thickness (KHR_materials_volume)
// refracted at index ior: zero for a thin wall.
vec3 throughRay(vec3 n, vec3 w, float ior) {
    float thickness = volumeThickness;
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

// How one light changes when `t` of the dielectric's diffuse is
// light through the surface, as the Khronos renderer draws it: each
// light's Lambert term replaced by (1 - F) b D Vis about the light
// mirrored through the surface (seen from where the ray through the
// volume leaves it, attenuated along it), weighted by the dielectric's
// (1 - F).
vec3 lightThrough(vec3 d, vec3 l, vec3 position, uint kind, vec3 n, vec3 w, vec3 b, float m,
    float alpha, vec3 f0d, float sw, float t, float ior) {
    vec3 ray = throughRay(n, w, ior);
    float at = throughRoughness(alpha, ior);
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
    return l * PI * (1.0 - m) * (vec3(1.0) - fd) * t * (through - lambert);
}

// How one light changes when `dt` of the dielectric's diffuse
// passes through the surface, scattered (KHR_materials_diffuse_transmission):
// each light's Lambert term replaced by Lambert's about -n with colour c,
// attenuated through the volume's thickness.
vec3 lightDiffuseThrough(vec3 d, vec3 l, vec3 n, vec3 w, vec3 b, float m, vec3 f0d, float sw,
    float dt, vec3 c) {
    vec3 h = normalize(d + w);
    vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - abs(dot(w, h)), 0.0, 1.0), 5.0);
    vec3 behind = attenuated(c / PI * clamp(dot(-n, d), 0.0, 1.0), volumeThickness);
    vec3 lambert = b / PI * clamp(dot(n, d), 0.0, 1.0);
    return l * PI * (1.0 - m) * (vec3(1.0) - fd) * dt * (behind - lambert);
}

// How the image-based light changes: E(n) b replaced, by `dt`, by the
// light from behind, E(-n) c, attenuated through the volume's thickness.
vec3 ambientDiffuseThrough(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float roughness, vec3 f0d,
    float sw, float dt, vec3 c) {
    float nw = clamp(dot(n, w), 0.0, 1.0);
    vec3 fd = iblFresnel(f0d, sw, nw, roughness, ab);
    vec3 behind = attenuated(ambientLight(-n) * c, volumeThickness);
    return (1.0 - m) * (vec3(1.0) - fd) * dt * (behind - ambientLight(n) * b);
}

// How the image-based light changes: the dielectric's diffuse E(n) b
// replaced, by `t`, by the scene behind (sampled where this pixel is, the
// blur of its roughness) times b and (1 - the split sum's specular).
vec3 ambientThrough(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float roughness, vec3 f0d, float sw,
    float t, float ior) {
    vec3 behind;
    float dispersion = material.volume.z;
    if (dispersion > 0.0 && volumeThickness > 0.0) {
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
