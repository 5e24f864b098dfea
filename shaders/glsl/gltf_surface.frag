#version 450
// glTF primitives' surfaces for the ray-traced passes (gltf.vert before
// it): the world position (w = 1 on a surface) and the unit normal turned
// toward the eye, as ray_traced_occlusion.comp.wgsl and
// ray_traced_shadows.comp.wgsl read a G-buffer. Materials are not applied:
// a MASK primitive's cut-out parts count as surface.

#include "lighting.glsl"

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 tangent;
layout(location = 3) in vec2 uv0;
layout(location = 4) in vec2 uv1;
layout(location = 5) in vec4 color;
layout(location = 0) out vec4 outPosition;
layout(location = 1) out vec4 outNormal;

void main() {
    vec3 n = dot(normal, normal) > 1e-12 ? normalize(normal) : vec3(0.0, 0.0, 1.0);
    if (!gl_FrontFacing) {
        n = -n;
    }
    outPosition = vec4(worldPos, 1.0);
    outNormal = vec4(n, 0.0);
}
