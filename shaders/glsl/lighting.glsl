// SPEC.md's equation, shared by the forward pass and the deferred shading
// pass (#include'd by the build script; naga has no #include).
//   L = clamp(sum_l L_l * f_r + l_A(n) * m_A + m_E),
//   f_r = m_D * clamp(d.n) + m_S * clamp(w.r)^gamma   (Phong, r = 2n(d.n) - d)
//   or  m_S * clamp(n.h)^gamma                         (Blinn-Phong, h = normalize(d + w)).
// Lights: type 0 directional (position.xyz = unit vector toward the light),
// 1 point, 2 spot; range attenuation clamp(1 - (d/range)^4)^2 / d^2; spot cone
// clamp((cos - cosOuter) / (cosInner - cosOuter))^2.
// Ambient models: 0 constant, 1 hemispheric, 2 SH order 1, 3 SH order 2
// (Ramamoorthi-Hanrahan irradiance / pi), 4 irradiance cubemap.

struct Light { vec4 position; vec4 color; vec4 direction; vec4 params; };
layout(set = 0, binding = 0) uniform Scene {
    mat4 viewProj;
    vec4 eye;
    vec4 ambient[9];
    uvec4 counts;
    Light lights[8];
} scene;
layout(set = 0, binding = 2) uniform textureCube irradiance;
layout(set = 0, binding = 3) uniform sampler linear;

vec3 ambientLight(vec3 n) {
    uint model = scene.counts.y;
    if (model == 0u) {
        return scene.ambient[0].rgb;
    }
    if (model == 1u) {
        float t = dot(n, scene.ambient[2].xyz);
        return (t + 1.0) * 0.5 * scene.ambient[0].rgb + (1.0 - t) * 0.5 * scene.ambient[1].rgb;
    }
    if (model == 4u) {
        return texture(samplerCube(irradiance, linear), n).rgb;
    }
    if (model == 2u) {
        return scene.ambient[0].rgb + n.x * scene.ambient[1].rgb + n.y * scene.ambient[2].rgb + n.z * scene.ambient[3].rgb;
    }
    float c1 = 0.429043;
    float c2 = 0.511664;
    float c3 = 0.743125;
    float c4 = 0.886227;
    float c5 = 0.247708;
    vec3 e = c1 * scene.ambient[8].rgb * (n.x * n.x - n.y * n.y)
        + c3 * scene.ambient[6].rgb * n.z * n.z
        + c4 * scene.ambient[0].rgb
        - c5 * scene.ambient[6].rgb
        + 2.0 * c1 * (scene.ambient[4].rgb * n.x * n.y + scene.ambient[7].rgb * n.x * n.z + scene.ambient[5].rgb * n.y * n.z)
        + 2.0 * c2 * (scene.ambient[3].rgb * n.x + scene.ambient[1].rgb * n.y + scene.ambient[2].rgb * n.z);
    return e / 3.14159265358979;
}

vec3 shade(vec3 worldPos, vec3 n, vec3 mD, vec3 mS, float gamma, vec3 mA, vec3 mE, bool blinn) {
    vec3 w = normalize(scene.eye.xyz - worldPos);
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < scene.counts.x; i = i + 1u) {
        Light light = scene.lights[i];
        uint kind = uint(light.position.w);
        vec3 d;
        vec3 l = light.color.rgb;
        if (kind == 0u) {
            d = normalize(light.position.xyz);
        } else {
            vec3 v = light.position.xyz - worldPos;
            float dist = length(v);
            d = v / dist;
            float r = pow(dist / light.color.a, 4.0);
            float window = clamp(1.0 - r, 0.0, 1.0);
            l = l * (window * window / max(dist * dist, 1e-8));
            if (kind == 2u) {
                float cosAngle = dot(-d, normalize(light.direction.xyz));
                float t = clamp((cosAngle - light.params.x) / max(light.direction.w - light.params.x, 1e-6), 0.0, 1.0);
                l = l * (t * t);
            }
        }
        vec3 diffuse = mD * clamp(dot(d, n), 0.0, 1.0);
        float s;
        if (blinn) {
            s = clamp(dot(n, normalize(d + w)), 0.0, 1.0);
        } else {
            vec3 r = 2.0 * n * dot(d, n) - d;
            s = clamp(dot(w, r), 0.0, 1.0);
        }
        vec3 specular = mS * pow(s, gamma);
        sum = sum + l * (diffuse + specular);
    }
    return clamp(sum + ambientLight(n) * mA + mE, vec3(0.0), vec3(1.0));
}
