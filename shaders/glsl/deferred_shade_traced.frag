#version 450
// Deferred lighting with ray-traced shadows and ambient occlusion
// (deferred_shade.glsl).
#define LANTERNA_OCCLUSION
#define LANTERNA_SHADOWS
#include "deferred_shade.glsl"
