#version 450
// The split-sum table of the metallic-roughness material (docs/lighting.md): texel
// (i, j) holds (A, B) at n.v = (i + 0.5) / size, roughness = (j + 0.5) /
// size, integrated over `samples` GGX-importance-sampled half vectors
// (Hammersley points), as lanterna_passes::lighting::pbr_spec::split_sum.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D table;
layout(push_constant) uniform Push { uint size; uint samples; } push;

const float PI = 3.14159265358979;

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

float visibility(float nl, float nv, float alpha) {
    float a2 = alpha * alpha;
    float gl = abs(nl) + sqrt(a2 + (1.0 - a2) * nl * nl);
    float gv = abs(nv) + sqrt(a2 + (1.0 - a2) * nv * nv);
    return 1.0 / (gl * gv);
}

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= push.size || p.y >= push.size) {
        return;
    }
    float nv = max((float(p.x) + 0.5) / float(push.size), 1e-4);
    float roughness = (float(p.y) + 0.5) / float(push.size);
    float alpha = roughness * roughness;
    vec3 v = vec3(sqrt(max(1.0 - nv * nv, 0.0)), 0.0, nv);
    float a = 0.0;
    float b = 0.0;
    for (uint i = 0u; i < push.samples; i = i + 1u) {
        float u1 = (float(i) + 0.5) / float(push.samples);
        float u2 = radicalInverse(i);
        float phi = 2.0 * PI * u2;
        float cosT = sqrt(max((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1), 0.0));
        float sinT = sqrt(max(1.0 - cosT * cosT, 0.0));
        vec3 h = vec3(sinT * cos(phi), sinT * sin(phi), cosT);
        vec3 l = 2.0 * dot(v, h) * h - v;
        float nl = l.z;
        float nh = h.z;
        float vh = max(dot(v, h), 0.0);
        if (nl > 0.0) {
            float g = visibility(nl, nv, alpha) * 4.0 * vh * nl / max(nh, 1e-6);
            float fc = pow(1.0 - vh, 5.0);
            a = a + (1.0 - fc) * g;
            b = b + fc * g;
        }
    }
    imageStore(table, ivec2(p), vec4(a / float(push.samples), b / float(push.samples), 0.0, 1.0));
}
