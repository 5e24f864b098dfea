#version 450
// glTF materials without the KHR_materials extensions beyond gltf.frag's,
// with ray-traced shadows and ambient occlusion (gltf_material.glsl).
#define LANTERNA_TRACED
#include "gltf_material.glsl"
