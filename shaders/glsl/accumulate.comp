#version 450
// Temporal accumulation: this frame's image blended into the history,
// `current = mix(previous, input, weight)`; weight 1 restarts it. The
// sampler only spells texelFetch (no filtering), so the module keeps none.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform texture2D frame_image;
layout(set = 0, binding = 1) uniform sampler nearest;
layout(set = 0, binding = 2, rgba16f) uniform readonly image2D previous;
layout(set = 0, binding = 3, rgba16f) uniform writeonly image2D current;
layout(push_constant) uniform Push { float weight; } push;
void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(q, imageSize(current)))) {
        return;
    }
    vec4 c = texelFetch(sampler2D(frame_image, nearest), q, 0);
    vec4 p = push.weight >= 1.0 ? c : imageLoad(previous, q);
    imageStore(current, q, mix(p, c, push.weight));
}
