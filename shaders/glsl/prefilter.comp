#version 450
// One mip level of the prefiltered environment cubemap (docs/lighting.md's S(r, rho)):
// texel direction n = v = r, the environment integrated over GGX-importance-
// sampled half vectors h of roughness rho (Hammersley points), each light
// direction l = reflect(-v, h) weighted by n.l (the split-sum's usual
// weighting), as lanterna_passes::lighting::pbr_spec::prefiltered, each
// sample read from the source cube's mip level that matches its solid angle
// (filtered importance sampling, Krivanek and Colbert 2008: a small bright
// sun leaves no speckle). Roughness 0 is the environment itself. Level k of
// L levels has roughness k / (L - 1).
//
// With distribution 1 the half vectors follow KHR_materials_sheen's
// Charlie distribution instead, as the Khronos glTF Sample Renderer
// samples it (sin theta = u^(a / (2a + 1)), a = rho^2, its pdf for the
// mip level from its D with parameter a): the environment sheen's image-
// based light reads. Its level 0 (roughness 0) is black, as in that
// renderer.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform textureCube environment;
layout(set = 0, binding = 1) uniform sampler linear;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2DArray prefiltered;
// skyFace, skyLevels: the source cube's level-0 size and mip levels, for
// filtered importance sampling.
layout(push_constant) uniform Push {
    uint faceSize;
    uint samples;
    float roughness;
    uint skyFace;
    uint skyLevels;
    uint distribution;
} push;

const float PI = 3.14159265358979;

vec3 faceDirection(uint face, vec2 st) {
    float s = st.x;
    float t = st.y;
    if (face == 0u) { return vec3(1.0, -t, -s); }
    if (face == 1u) { return vec3(-1.0, -t, s); }
    if (face == 2u) { return vec3(s, 1.0, t); }
    if (face == 3u) { return vec3(s, -1.0, -t); }
    if (face == 4u) { return vec3(s, -t, 1.0); }
    return vec3(-s, -t, -1.0);
}

float radicalInverse(uint i) {
    float r = 0.0;
    float f = 0.5;
    uint n = i;
    for (uint k = 0u; k < 32u; k = k + 1u) {
        if (n == 0u) {
            break;
        }
        if ((n & 1u) == 1u) {
            r = r + f;
        }
        f = f * 0.5;
        n = n >> 1u;
    }
    return r;
}

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.faceSize || id.y >= push.faceSize) { return; }
    vec2 st = (vec2(id.xy) + 0.5) / float(push.faceSize) * 2.0 - 1.0;
    vec3 n = normalize(faceDirection(id.z, st));
    vec3 color;
    bool charlie = push.distribution == 1u;
    if (push.roughness <= 0.0 && !charlie) {
        color = textureLod(samplerCube(environment, linear), n, 0.0).rgb;
    } else if (push.roughness <= 0.0) {
        color = vec3(0.0);
    } else {
        float alpha = push.roughness * push.roughness;
        // A frame around n.
        vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        vec3 tx = normalize(cross(up, n));
        vec3 ty = cross(n, tx);
        vec3 sum = vec3(0.0);
        float weight = 0.0;
        for (uint i = 0u; i < push.samples; i = i + 1u) {
            float u1 = (float(i) + 0.5) / float(push.samples);
            float u2 = radicalInverse(i);
            float phi = 2.0 * PI * u2;
            float cosT;
            float sinT;
            if (charlie) {
                // The Khronos renderer's Hammersley assignment: theta from
                // the radical inverse (its first sample is h = n, whose pdf
                // of 0 reads the coarsest level allowed), phi from i / N.
                phi = 2.0 * PI * float(i) / float(push.samples);
                sinT = pow(u2, alpha / (2.0 * alpha + 1.0));
                cosT = sqrt(max(1.0 - sinT * sinT, 0.0));
            } else {
                cosT = sqrt(max((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1), 0.0));
                sinT = sqrt(max(1.0 - cosT * cosT, 0.0));
            }
            vec3 h = tx * (sinT * cos(phi)) + ty * (sinT * sin(phi)) + n * cosT;
            vec3 l = 2.0 * dot(n, h) * h - n;
            float nl = dot(n, l);
            if (nl > 0.0) {
                // pdf of l = D(n.h) (n.h) / (4 v.h), with v = n: D / 4.
                float pdf;
                if (charlie) {
                    pdf = (2.0 + 1.0 / alpha) * pow(sinT, 1.0 / alpha) / (2.0 * PI) / 4.0;
                } else {
                    float a2 = alpha * alpha;
                    float t = cosT * cosT * (a2 - 1.0) + 1.0;
                    pdf = a2 / (PI * t * t) / 4.0;
                }
                float sampleAngle = 1.0 / (float(push.samples) * pdf + 1e-6);
                float texelAngle = 4.0 * PI / (6.0 * float(push.skyFace) * float(push.skyFace));
                // At most the level of 8-texel faces: coarser levels
                // average away the lobe's own variation (a bias the CPU
                // integration shows at roughness 0.8 and 1). Charlie's
                // samples go to the last level, as in the Khronos renderer:
                // its first, h = n, has a pdf of 0 and reads the sky's
                // average (an 8-texel level there shows the sun as a spot).
                float coarsest = charlie ? float(push.skyLevels) - 1.0 : float(push.skyLevels) - 4.0;
                float lod = clamp(0.5 * log2(sampleAngle / texelAngle), 0.0, max(coarsest, 0.0));
                sum = sum + textureLod(samplerCube(environment, linear), l, lod).rgb * nl;
                weight = weight + nl;
            }
        }
        color = sum / max(weight, 1e-6);
    }
    imageStore(prefiltered, ivec3(int(id.x), int(id.y), int(id.z)), vec4(color, 1.0));
}
