#version 450
// The hot-reload lesson's fragment shader. Run
//   cargo run -p lanterna-samples --bin hot-reload -- --window --watch
// then edit this file (or rings.glsl) and save: the window shows the new
// shader at the next frame. Save a mistake and the window keeps the last
// good shader and prints the error once, with its line and column.
#include "rings.glsl"

layout(set = 0, binding = 0) uniform Params {
    vec4 timeSize; // x: seconds, zw: the target's size in pixels
} params;
layout(location = 0) out vec4 outColor;

void main() {
    vec2 uv = gl_FragCoord.xy / params.timeSize.zw;
    float r = rings(uv - vec2(0.5), params.timeSize.x);
    outColor = vec4(mix(vec3(0.05, 0.1, 0.3), vec3(1.0, 0.6, 0.2), r), 1.0);
}
