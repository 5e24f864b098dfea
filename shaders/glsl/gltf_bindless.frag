#version 450
#extension GL_EXT_nonuniform_qualifier : require
// gltf.frag's materials, bindless: the material a row of the Materials
// buffer, its textures in the heap of set 1 (gltf_material.glsl).
#define BINDLESS
#include "gltf_material.glsl"
