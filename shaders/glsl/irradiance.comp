#version 450
// The irradiance cubemap E(n) = (1/pi) sum L(w) max(0, n.w) dw over every
// texel of the source cubemap, dw = (4 / N^2) / (1 + s^2 + t^2)^(3/2).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2DArray source;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2DArray irradiance;
layout(push_constant) uniform Size { uint sourceSize; uint faceSize; } size;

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

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= size.faceSize || id.y >= size.faceSize) { return; }
    vec2 st = (vec2(id.xy) + 0.5) / float(size.faceSize) * 2.0 - 1.0;
    vec3 n = normalize(faceDirection(id.z, st));
    vec3 sum = vec3(0.0);
    float n2 = float(size.sourceSize);
    for (uint f = 0u; f < 6u; f = f + 1u) {
        for (uint y = 0u; y < size.sourceSize; y = y + 1u) {
            for (uint x = 0u; x < size.sourceSize; x = x + 1u) {
                vec2 q = (vec2(float(x), float(y)) + 0.5) / n2 * 2.0 - 1.0;
                vec3 d = faceDirection(f, q);
                float len2 = dot(d, d);
                vec3 w = d / sqrt(len2);
                float dw = 4.0 / (n2 * n2) / (len2 * sqrt(len2));
                vec3 L = imageLoad(source, ivec3(int(x), int(y), int(f))).rgb;
                sum = sum + L * (max(dot(n, w), 0.0) * dw);
            }
        }
    }
    imageStore(irradiance, ivec3(int(id.x), int(id.y), int(id.z)), vec4(sum / 3.14159265359, 1.0));
}
