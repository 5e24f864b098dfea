#version 450
#extension GL_EXT_nonuniform_qualifier : require
// gltf_extended.frag's materials, bindless (gltf_material.glsl).
#define BINDLESS
#define KHR_MATERIALS_EXTENSIONS
#include "gltf_material.glsl"
