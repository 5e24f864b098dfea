#version 450
// glTF 2.0 materials that use none of the KHR_materials extensions beyond
// ior, specular's factors, emissive_strength and unlit (gltf_material.glsl;
// the others draw with gltf_extended.frag).
#include "gltf_material.glsl"
