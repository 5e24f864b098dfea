#version 450
// glTF 2.0 materials with every KHR_materials extension the Khronos
// renderer draws, factors and textures (gltf_material.glsl).
#define KHR_MATERIALS_EXTENSIONS
#include "gltf_material.glsl"
