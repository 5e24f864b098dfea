#version 450
// Forward lighting, fragment stage: the equation of lighting.glsl with the
// draw's material. A specialized variant (LANTERNA_SPECIALIZED) takes the
// material as constants (LANTERNA_M_*) and, with LANTERNA_CAMERA_RELATIVE,
// its position input relative to the eye (forward.vert compiled the same
// way), so that only lights with a position read the eye.

#include "lighting.glsl"

layout(set = 0, binding = 1) uniform Material {
    vec4 diffuse;
    vec4 specular;
    vec4 ambient;
    vec4 emission;
    uvec4 flags;
} material;

#ifndef LANTERNA_SPECIALIZED
#define LANTERNA_M_DIFFUSE material.diffuse.rgb
#define LANTERNA_M_SPECULAR material.specular.rgb
#define LANTERNA_M_EXPONENT material.specular.a
#define LANTERNA_M_AMBIENT material.ambient.rgb
#define LANTERNA_M_EMISSION material.emission.rgb
#define LANTERNA_M_BLINN (material.flags.x == 1u)
#endif

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 normal;
layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(normal);
#ifdef LANTERNA_CAMERA_RELATIVE
    vec3 p = worldPos + scene.eye.xyz;
    vec3 toEye = -worldPos;
#else
    vec3 p = worldPos;
    vec3 toEye = scene.eye.xyz - worldPos;
#endif
    vec3 c = shade(p, toEye, n, LANTERNA_M_DIFFUSE, LANTERNA_M_SPECULAR, LANTERNA_M_EXPONENT,
        LANTERNA_M_AMBIENT, LANTERNA_M_EMISSION, LANTERNA_M_BLINN);
    outColor = vec4(c, 1.0);
}
