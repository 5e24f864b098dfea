#version 450
// Projects an equirectangular environment onto the nine real spherical
// harmonics of order <= 2: L_lm = sum L(w) Y_lm(w) dw, one workgroup,
// 64 threads striding over the texels, then a reduction in shared memory.
// Each texel is split into cellsX x cellsY cells (ibl::projection_cells: at
// least a 64 x 32 grid, so a panorama of one texel, row or column is
// integrated over its area). Direction of cell (i, j) of a W x H grid:
// phi = 2 pi (i + .5) / W - pi / 2, theta = pi (j + .5) / H,
// w = (sin theta cos phi, cos theta, sin theta sin phi); its exact solid
// angle dw = (2 pi / W)(cos theta0 - cos theta1).
layout(local_size_x = 64) in;
layout(set = 0, binding = 0) uniform texture2D environment;
// texelFetch needs no sampler; naga drops the one GLSL's syntax asks for.
layout(set = 0, binding = 1) uniform sampler unused;
layout(set = 0, binding = 2) buffer Coefficients { vec4 sh[9]; } result;
layout(push_constant) uniform Size { uint width; uint height; uint cellsX; uint cellsY; } size;

shared vec3 partial[576];

void main() {
    uint t = gl_LocalInvocationID.x;
    vec3 acc[9];
    for (uint k = 0u; k < 9u; k = k + 1u) { acc[k] = vec3(0.0); }
    uint gridW = size.width * size.cellsX;
    uint gridH = size.height * size.cellsY;
    uint count = gridW * gridH;
    float dPhi = 6.28318530718 / float(gridW);
    float dTheta = 3.14159265359 / float(gridH);
    for (uint p = t; p < count; p = p + 64u) {
        uint i = p % gridW;
        uint j = p / gridW;
        float phi = (float(i) + 0.5) * dPhi - 1.57079632679;
        float theta = (float(j) + 0.5) * dTheta;
        vec3 w = vec3(sin(theta) * cos(phi), cos(theta), sin(theta) * sin(phi));
        float dw = dPhi * (cos(float(j) * dTheta) - cos(float(j + 1u) * dTheta));
        ivec2 texel = ivec2(int(i / size.cellsX), int(j / size.cellsY));
        vec3 L = texelFetch(sampler2D(environment, unused), texel, 0).rgb * dw;
        acc[0] = acc[0] + L * 0.282095;
        acc[1] = acc[1] + L * (0.488603 * w.y);
        acc[2] = acc[2] + L * (0.488603 * w.z);
        acc[3] = acc[3] + L * (0.488603 * w.x);
        acc[4] = acc[4] + L * (1.092548 * w.x * w.y);
        acc[5] = acc[5] + L * (1.092548 * w.y * w.z);
        acc[6] = acc[6] + L * (0.315392 * (3.0 * w.z * w.z - 1.0));
        acc[7] = acc[7] + L * (1.092548 * w.x * w.z);
        acc[8] = acc[8] + L * (0.546274 * (w.x * w.x - w.y * w.y));
    }
    for (uint k = 0u; k < 9u; k = k + 1u) { partial[t * 9u + k] = acc[k]; }
    barrier();
    if (t == 0u) {
        for (uint k = 0u; k < 9u; k = k + 1u) {
            vec3 s = vec3(0.0);
            for (uint u = 0u; u < 64u; u = u + 1u) { s = s + partial[u * 9u + k]; }
            result.sh[k] = vec4(s, 0.0);
        }
    }
}
