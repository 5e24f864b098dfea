#version 450
// The environment along the view ray (radiance, linear; the target's
// format encodes it), clamped as the lighting is.
layout(set = 0, binding = 0) uniform textureCube environment;
layout(set = 0, binding = 1) uniform sampler linear;
layout(location = 0) in vec3 ray;
layout(location = 0) out vec4 outColor;
void main() {
    vec3 c = textureLod(samplerCube(environment, linear), normalize(ray), 0.0).rgb;
    // Unclamped into a linear HDR target (tone mapping follows); an 8-bit
    // target clamps on write.
    outColor = vec4(clamp(c, vec3(0.0), vec3(65504.0)), 1.0);
}
