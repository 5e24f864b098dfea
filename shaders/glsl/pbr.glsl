// The glTF 2.0 metallic-roughness BRDF (SPEC.md, glTF 2.0 Appendix B):
// Trowbridge-Reitz/GGX distribution, Smith joint masking-shadowing
// (the height-correlated visibility term) and Schlick Fresnel. Included by
// forward_pbr.frag and gltf.frag after lighting.glsl.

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

// f of SPEC.md: n the normal, d toward the light, w toward the eye.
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

// Sum over the Scene block's lights of L_l * pi * f * clamp(n.d).
vec3 directPbr(vec3 worldPos, vec3 n, vec3 w, vec3 cDiff, vec3 f0, float alpha) {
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
    return sum;
}

// o (E(n) c_diff + S(r, rho) (f0 A + B)) with E the ambient model at n, S
// the prefiltered environment at the reflection r (or the ambient model
// there) and (A, B) from the split-sum table `ab`.
vec3 ambientPbr(vec3 n, vec3 w, vec3 cDiff, vec3 f0, vec2 ab, float occlusion, float roughness) {
    vec3 r = 2.0 * n * dot(n, w) - w;
    vec3 s;
    uint levels = scene.counts.z;
    if (levels > 0u) {
        s = textureLod(samplerCube(prefiltered, linear), r, roughness * float(levels - 1u)).rgb;
    } else {
        s = ambientLight(r);
    }
    return occlusion * (ambientLight(n) * cDiff + s * (f0 * ab.x + ab.y));
}
