#version 450
// Tone mapping of a linear HDR image into the output, with exposure, as the
// Khronos glTF Sample Renderer's operators define them (passes/src/tonemap.rs
// holds the CPU twin): 0 none (clamped), 1 Khronos PBR Neutral, 2 ACES
// filmic (Stephen Hill's fit), 3 ACES (Hill) with the exposure boost (/0.6).
// The output target encodes sRGB itself (an _SRGB format).
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 ldr;
layout(set = 0, binding = 0) uniform texture2D hdr;
layout(set = 0, binding = 1) uniform sampler nearest;
layout(push_constant) uniform Mapping { uint op; float exposure; } mapping;

vec3 pbrNeutral(vec3 color) {
    const float startCompression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(color.r, min(color.g, color.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    color -= offset;
    float peak = max(color.r, max(color.g, color.b));
    if (peak < startCompression) {
        return color;
    }
    const float d = 1.0 - startCompression;
    float newPeak = 1.0 - d * d / (peak + d - startCompression);
    color *= newPeak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - newPeak) + 1.0);
    return mix(color, vec3(newPeak), g);
}

vec3 acesHill(vec3 color) {
    // Column-major, as GLSL writes matrices.
    const mat3 inputMat = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383,
        0.04823, 0.01566, 0.83777);
    const mat3 outputMat = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276,
        -0.07367, -0.00605, 1.07602);
    color = inputMat * color;
    vec3 a = color * (color + 0.0245786) - 0.000090537;
    vec3 b = color * (0.983729 * color + 0.4329510) + 0.238081;
    color = outputMat * (a / b);
    return clamp(color, 0.0, 1.0);
}

void main() {
    vec3 c = texture(sampler2D(hdr, nearest), uv).rgb * mapping.exposure;
    if (mapping.op == 1u) {
        c = pbrNeutral(c);
    } else if (mapping.op == 2u) {
        c = acesHill(c);
    } else if (mapping.op == 3u) {
        c = acesHill(c / 0.6);
    }
    ldr = vec4(clamp(c, 0.0, 1.0), 1.0);
}
