#version 450
// Deferred lighting, shading stage (deferred_shade.glsl).
#include "deferred_shade.glsl"
