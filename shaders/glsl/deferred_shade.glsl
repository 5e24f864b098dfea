// Deferred lighting, shading stage: the equation of lighting.glsl per pixel
// of the G-buffer; uncovered pixels (position.w = 0) keep the clear color.
// A specialized variant (LANTERNA_SPECIALIZED) has the scene's lights and
// ambient model as constants; the material comes from the G-buffer. With
// LANTERNA_OCCLUSION (deferred_shade_occluded.frag) the ambient term is
// scaled by a ray-traced occlusion image; with LANTERNA_SHADOWS
// (deferred_shade_shadowed.frag) each light counts as much as reaches the
// pixel.

#include "lighting.glsl"

layout(set = 1, binding = 0) uniform texture2D gPosition;
layout(set = 1, binding = 1) uniform texture2D gNormal;
layout(set = 1, binding = 2) uniform texture2D gDiffuse;
layout(set = 1, binding = 3) uniform texture2D gSpecular;
layout(set = 1, binding = 4) uniform texture2D gAmbient;
layout(set = 1, binding = 5) uniform texture2D gEmission;
layout(set = 1, binding = 6) uniform sampler gSampler;
#ifdef LANTERNA_OCCLUSION
// What of the ambient light reaches each pixel (ray_traced_occlusion.comp.wgsl).
layout(set = 1, binding = 7) uniform texture2D occlusion;
#endif
#ifdef LANTERNA_SHADOWS
// What of lights 0-3 and 4-7 reaches each pixel
// (ray_traced_shadows.comp.wgsl).
layout(set = 1, binding = 8) uniform texture2D visibility;
layout(set = 1, binding = 9) uniform texture2D visibility2;
#endif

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
#ifdef LANTERNA_OCCLUSION
    ambient = ambient * texelFetch(sampler2D(occlusion, gSampler), p, 0).r;
#endif
#ifdef LANTERNA_SHADOWS
    lightsSeenLow = texelFetch(sampler2D(visibility, gSampler), p, 0);
    lightsSeenHigh = texelFetch(sampler2D(visibility2, gSampler), p, 0);
#endif
    vec3 emission = texelFetch(sampler2D(gEmission, gSampler), p, 0).rgb;
    vec3 c = shade(position.xyz, scene.eye.xyz - position.xyz, n, diffuse.rgb, specular.rgb, specular.a, ambient, emission, diffuse.a > 0.5);
    outColor = vec4(c, 1.0);
}
