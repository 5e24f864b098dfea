#version 450
// The lit image tinted by the palette, texel for texel. texelFetch takes
// no filtering, so naga drops the sampler from the module: the draw binds
// only the two textures.
layout(set = 0, binding = 0) uniform texture2D lit;
layout(set = 0, binding = 1) uniform texture2D palette;
layout(set = 0, binding = 2) uniform sampler nearest;
layout(location = 0) out vec4 color;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 l = texelFetch(sampler2D(lit, nearest), p, 0);
    vec4 t = texelFetch(sampler2D(palette, nearest), p, 0);
    color = vec4(l.rgb * t.rgb, 1.0);
}
