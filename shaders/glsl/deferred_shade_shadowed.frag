#version 450
// Deferred lighting with ray-traced shadows (deferred_shade.glsl).
#define LANTERNA_SHADOWS
#include "deferred_shade.glsl"
