#version 450
// Lambert under one fixed light, plus a quarter of ambient: cheap to
// rasterize, so that a draw's CPU cost dominates.

layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec4 vColor;

layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(vNormal);
    float lambert = max(dot(n, normalize(vec3(0.3, 0.8, 0.5))), 0.0);
    outColor = vec4(vColor.rgb * (0.25 + 0.75 * lambert), 1.0);
}
