#version 450
// glTF primitives drawn per primitive, instances a vertex buffer
// (gltf.vert.glsl).
#include "gltf.vert.glsl"
