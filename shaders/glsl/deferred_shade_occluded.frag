#version 450
// Deferred lighting with the ambient term scaled by ray-traced occlusion
// (deferred_shade.glsl).
#define LANTERNA_OCCLUSION
#include "deferred_shade.glsl"
