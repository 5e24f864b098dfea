#version 450
// Resamples an equirectangular environment (bilinear) into the six faces
// of a cubemap (Vulkan face order +X, -X, +Y, -Y, +Z, -Z), mapping the
// panorama as the Khronos glTF Sample Renderer does at its default
// environment rotation (passes/src/ibl.rs).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform texture2D environment;
layout(set = 0, binding = 1) uniform sampler linear;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2DArray cube;
// lod: the environment's mip level to read (a smaller cube level reads a
// blurrier one, so a mip chain of the cube is filtered, not aliased).
layout(push_constant) uniform Size { uint faceSize; float lod; } size;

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
    vec3 w = normalize(faceDirection(id.z, st));
    // The panorama's mapping (ibl.rs): u = (atan(z, x) + pi/2) / 2 pi,
    // v = acos(y) / pi; +Z at the middle, +X a quarter across.
    float theta = acos(clamp(w.y, -1.0, 1.0));
    float u = fract((atan(w.z, w.x) + 1.57079632679) / 6.28318530718);
    vec2 uv = vec2(u, theta / 3.14159265359);
    vec4 c = textureLod(sampler2D(environment, linear), uv, size.lod);
    imageStore(cube, ivec3(int(id.x), int(id.y), int(id.z)), c);
}
