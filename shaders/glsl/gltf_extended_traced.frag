#version 450
// glTF materials with every KHR_materials extension the Khronos renderer
// draws, with ray-traced shadows and ambient occlusion (gltf_material.glsl).
#define KHR_MATERIALS_EXTENSIONS
#define LANTERNA_TRACED
#include "gltf_material.glsl"
