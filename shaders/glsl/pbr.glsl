// The glTF 2.0 metallic-roughness BRDF (docs/lighting.md, glTF 2.0 Appendix B):
// Trowbridge-Reitz/GGX distribution, Smith joint masking-shadowing
// (the height-correlated visibility term) and Schlick Fresnel. Included by
// gltf.frag and gltf_extended.frag after lighting.glsl.

const float PI = 3.14159265358979;

// The prefiltered environment S(r, rho): scene.counts.z levels, level k of
// roughness k / (levels - 1); none (0): S is the ambient model at r.
layout(set = 0, binding = 15) uniform textureCube prefiltered;

float visibility(float nl, float nv, float alpha) {
    float a2 = alpha * alpha;
    float gl = abs(nl) + sqrt(a2 + (1.0 - a2) * nl * nl);
    float gv = abs(nv) + sqrt(a2 + (1.0 - a2) * nv * nv);
    return 1.0 / (gl * gv);
}

// Schlick's Fresnel of reflectance f0 at cosine x.
vec3 schlick(vec3 f0, float x) {
    return f0 + (vec3(1.0) - f0) * pow(clamp(1.0 - x, 0.0, 1.0), 5.0);
}

// f of docs/lighting.md: n the normal, d toward the light, w toward the eye, b the
// base colour, m metallic, f0d and sw the dielectric's reflectance and
// specular weight (0.04 and 1; KHR_materials_ior and _specular change
// them); the dielectric (Fresnel from f0d sw to sw) and the metal (from b
// to 1) mixed by m, as the Khronos glTF Sample Renderer mixes them.
vec3 brdf(vec3 n, vec3 d, vec3 w, vec3 b, float m, float alpha, vec3 f0d, float sw) {
    vec3 h = normalize(d + w);
    float vh = abs(dot(w, h));
    float a2 = alpha * alpha;
    float nh = dot(n, h);
    float t = nh * nh * (a2 - 1.0) + 1.0;
    float dv = a2 / max(PI * t * t, 1e-12) * visibility(dot(n, d), dot(n, w), alpha);
    vec3 fd = f0d * sw + (vec3(sw) - f0d * sw) * pow(clamp(1.0 - vh, 0.0, 1.0), 5.0);
    vec3 dielectric = (vec3(1.0) - fd) * b / PI + fd * dv;
    vec3 metal = schlick(b, vh) * dv;
    return mix(dielectric, metal, m);
}

// One light's L_l * pi * f * clamp(n.d), its direction d and radiance l.
vec3 lightPbr(vec3 d, vec3 l, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d, float sw) {
    return l * PI * brdf(n, d, w, b, m, alpha, f0d, sw) * clamp(dot(n, d), 0.0, 1.0);
}

// Sum over the Scene block's lights of L_l * pi * f * clamp(n.d).
vec3 directPbr(vec3 worldPos, vec3 n, vec3 w, vec3 b, float m, float alpha, vec3 f0d, float sw) {
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < scene.counts.x; i = i + 1u) {
        vec3 d;
        vec3 l;
        vec3 position;
        uint kind = sceneLight(i, worldPos, d, l, position);
        sum = sum + lightPbr(d, l, n, w, b, m, alpha, f0d, sw);
    }
    return sum;
}

// S(r, rho): the prefiltered environment at the reflection of w about n
// (or, without one, the ambient model there).
vec3 prefilteredAt(vec3 n, vec3 w, float roughness) {
    vec3 r = 2.0 * n * dot(n, w) - w;
    uint levels = scene.counts.z;
    if (levels > 0u) {
        return textureLod(samplerCube(prefiltered, linear), r, roughness * float(levels - 1u)).rgb;
    }
    return ambientLight(r);
}

// One light's L_l * pi * D * Vis * clamp(n.d): a white GGX lobe of
// roughness alpha (KHR_materials_clearcoat's layer).
vec3 lightCoat(vec3 d, vec3 l, vec3 n, vec3 w, float alpha) {
    float a2 = alpha * alpha;
    vec3 h = normalize(d + w);
    float nh = dot(n, h);
    float t = nh * nh * (a2 - 1.0) + 1.0;
    float dv = a2 / max(PI * t * t, 1e-12) * visibility(dot(n, d), dot(n, w), alpha);
    return l * PI * dv * clamp(dot(n, d), 0.0, 1.0);
}

// The split sum with multiple-scattering compensation (Fdez-Aguera 2019)
// of docs/lighting.md: FssEss + FmsEms for reflectance f0 and specular weight sw at
// n.w, roughness rho and the table's (A, B).
vec3 iblFresnel(vec3 f0, float sw, float nw, float roughness, vec2 ab) {
    vec3 kS = f0 + (max(vec3(1.0 - roughness), f0) - f0) * pow(clamp(1.0 - nw, 0.0, 1.0), 5.0);
    vec3 fssEss = sw * (kS * ab.x + ab.y);
    float eMs = 1.0 - (ab.x + ab.y);
    vec3 fAvg = sw * (f0 + (vec3(1.0) - f0) / 21.0);
    vec3 fmsEms = eMs * fssEss * fAvg / (vec3(1.0) - fAvg * eMs);
    return fssEss + fmsEms;
}

// o ((1 - m) mix(E(n) b, S, F_d) + m F_m S) with E the ambient model at n,
// S given (the prefiltered environment at the reflection r, or the
// ambient model there), F the compensated split sum of the dielectric (f0d, weight sw)
// and of the metal (f0 b), and (A, B) from the split-sum table `ab`.
vec3 ambientPbrWith(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float occlusion, float roughness,
    vec3 f0d, float sw, vec3 s) {
    float nw = clamp(dot(n, w), 0.0, 1.0);
    vec3 fd = iblFresnel(f0d, sw, nw, roughness, ab);
    vec3 fm = iblFresnel(b, 1.0, nw, roughness, ab);
    vec3 dielectric = mix(ambientLight(n) * b, s, fd);
    vec3 metal = fm * s;
    return occlusion * mix(dielectric, metal, m);
}

// ambientPbrWith with S from the prefiltered environment at the reflection.
vec3 ambientPbr(vec3 n, vec3 w, vec3 b, float m, vec2 ab, float occlusion, float roughness,
    vec3 f0d, float sw) {
    return ambientPbrWith(n, w, b, m, ab, occlusion, roughness, f0d, sw,
        prefilteredAt(n, w, roughness));
}
