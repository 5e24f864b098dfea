#version 450
// Fills the palette image with the checker, one invocation a texel. The
// cell size is a specialization constant: the application sets it when it
// builds the pipeline (the build keeps it, see build.rs).
#include <checker.glsl>
layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const int CELL = 8;
layout(set = 0, binding = 0, rgba8) uniform writeonly image2D palette;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(palette)))) { return; }
    imageStore(palette, p, checker(p, CELL));
}
