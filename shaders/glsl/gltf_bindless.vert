#version 450
// gltf.vert for bindless draws from a mesh pool: each draw's instance and
// material number a row of the Objects buffer at gl_InstanceIndex (the
// indirect command's firstInstance), so draws of different primitives and
// materials share every binding and batch into one indirect call.
#define BINDLESS
#include "gltf.vert.glsl"
