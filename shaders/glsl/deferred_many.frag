#version 450
// Deferred lighting with many point lights: the G-buffer of the geometry
// pass shaded per pixel by every light of a storage buffer (as many as it
// holds, up to 256, not the Scene block's eight), each docs/lighting.md's point light through
// lighting.glsl's lightTerm, plus the scene's ambient model and emission.
// What deferred shading is for: the cost is lights x pixels, not
// lights x pixels x overdraw.

#include "lighting.glsl"

layout(set = 1, binding = 0) uniform texture2D gPosition;
layout(set = 1, binding = 1) uniform texture2D gNormal;
layout(set = 1, binding = 2) uniform texture2D gDiffuse;
layout(set = 1, binding = 3) uniform texture2D gSpecular;
layout(set = 1, binding = 4) uniform texture2D gAmbient;
layout(set = 1, binding = 5) uniform texture2D gEmission;
layout(set = 1, binding = 6) uniform sampler gSampler;

struct PointLight { vec4 position; vec4 color; }; // position.w: range
layout(set = 1, binding = 7) readonly buffer Lights { uvec4 count; PointLight lights[256]; } many;

layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 outColor;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 position = texelFetch(sampler2D(gPosition, gSampler), p, 0);
    if (position.w < 0.5) {
        outColor = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec3 n = normalize(texelFetch(sampler2D(gNormal, gSampler), p, 0).xyz);
    vec4 diffuse = texelFetch(sampler2D(gDiffuse, gSampler), p, 0);
    vec4 specular = texelFetch(sampler2D(gSpecular, gSampler), p, 0);
    vec3 ambient = texelFetch(sampler2D(gAmbient, gSampler), p, 0).rgb;
    vec3 emission = texelFetch(sampler2D(gEmission, gSampler), p, 0).rgb;
    vec3 x = position.xyz;
    vec3 w = normalize(scene.eye.xyz - x);
    vec3 sum = vec3(0.0);
    uint count = min(many.count.x, 256u);
    for (uint i = 0u; i < count; i = i + 1u) {
        vec4 lp = many.lights[i].position;
        vec4 lc = many.lights[i].color;
        sum = sum + lightTerm(x, n, w, 1u, lp.xyz, lc.rgb, lp.w,
            vec3(0.0, 0.0, -1.0), 1.0, 0.0, diffuse.rgb, specular.rgb, specular.a,
            diffuse.a > 0.5);
    }
    outColor = vec4(clamp(sum + ambientLight(n) * ambient + emission, vec3(0.0), vec3(1.0)), 1.0);
}
