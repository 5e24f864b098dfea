// docs/lighting.md's equation, shared by the forward pass and the deferred shading
// pass (#include'd by the build script; naga has no #include).
//   L = clamp(sum_l L_l * f_r + l_A(n) * m_A + m_E),
//   f_r = m_D * clamp(d.n) + m_S * clamp(w.r)^gamma   (Phong, r = 2n(d.n) - d)
//   or  m_S * clamp(n.h)^gamma                         (Blinn-Phong, h = normalize(d + w)).
// Lights: type 0 directional (position.xyz = unit vector toward the light),
// 1 point, 2 spot; range attenuation clamp(1 - (d/range)^4)^2 / d^2; spot cone
// clamp((cos - cosOuter) / (cosInner - cosOuter))^2.
// Ambient models: 0 constant, 1 hemispheric, 2 SH order 1, 3 SH order 2
// (Ramamoorthi-Hanrahan irradiance / pi), 4 irradiance cubemap.
//
// Two variants are compiled from this file. The generic one reads the
// lights and the ambient model from the Scene block and loops over them.
// With LANTERNA_SPECIALIZED defined (lanterna-passes compiles such variants
// at run time, one per scene), LANTERNA_LIGHTS is the list of the scene's
// lights as calls of lightTerm with constant arguments and LANTERNA_AMBIENT
// one call of an ambient model, so the compiler folds every branch and
// value; the formulas are the same functions.

struct Light { vec4 position; vec4 color; vec4 direction; vec4 params; };
layout(set = 0, binding = 0) uniform Scene {
    mat4 viewProj;
    vec4 eye;
    vec4 ambient[9];
    uvec4 counts;
    Light lights[8];
} scene;
layout(set = 0, binding = 2) uniform textureCube irradiance;
layout(set = 0, binding = 3) uniform sampler linear;

vec3 constantAmbient(vec3 c) {
    return c;
}

vec3 hemisphericAmbient(vec3 n, vec3 up, vec3 down, vec3 d) {
    float t = dot(n, d);
    return (t + 1.0) * 0.5 * up + (1.0 - t) * 0.5 * down;
}

vec3 sh1Ambient(vec3 n, vec3 c, vec3 dx, vec3 dy, vec3 dz) {
    return c + n.x * dx + n.y * dy + n.z * dz;
}

vec3 sh2Ambient(vec3 n, vec3 l0, vec3 l1, vec3 l2, vec3 l3, vec3 l4, vec3 l5, vec3 l6, vec3 l7,
    vec3 l8) {
    float c1 = 0.429043;
    float c2 = 0.511664;
    float c3 = 0.743125;
    float c4 = 0.886227;
    float c5 = 0.247708;
    vec3 e = c1 * l8 * (n.x * n.x - n.y * n.y)
        + c3 * l6 * n.z * n.z
        + c4 * l0
        - c5 * l6
        + 2.0 * c1 * (l4 * n.x * n.y + l7 * n.x * n.z + l5 * n.y * n.z)
        + 2.0 * c2 * (l3 * n.x + l1 * n.y + l2 * n.z);
    return e / 3.14159265358979;
}

vec3 cubemapAmbient(vec3 n) {
    return texture(samplerCube(irradiance, linear), n).rgb;
}

// The generic dispatch on the Scene block's ambient model.
vec3 ambientLight(vec3 n) {
    uint model = scene.counts.y;
    if (model == 0u) {
        return constantAmbient(scene.ambient[0].rgb);
    }
    if (model == 1u) {
        return hemisphericAmbient(n, scene.ambient[0].rgb, scene.ambient[1].rgb,
            scene.ambient[2].xyz);
    }
    if (model == 4u) {
        return cubemapAmbient(n);
    }
    if (model == 2u) {
        return sh1Ambient(n, scene.ambient[0].rgb, scene.ambient[1].rgb, scene.ambient[2].rgb,
            scene.ambient[3].rgb);
    }
    return sh2Ambient(n, scene.ambient[0].rgb, scene.ambient[1].rgb, scene.ambient[2].rgb,
        scene.ambient[3].rgb, scene.ambient[4].rgb, scene.ambient[5].rgb, scene.ambient[6].rgb,
        scene.ambient[7].rgb, scene.ambient[8].rgb);
}

// clamp(...)^gamma of the specular term. A specialized variant whose
// exponent is a whole number defines LANTERNA_POW as this function made of
// multiplications (exponentiation by squaring), cheaper than pow's
// exp2(gamma * log2(s)) and as exact.
#ifdef LANTERNA_POW
LANTERNA_POW
#else
float specularPower(float s, float gamma) {
    return pow(s, gamma);
}
#endif

// The unit vector from `worldPos` toward a light: `kind` 0 directional
// (`position` is that vector already), 1 point, 2 spot.
vec3 lightDirection(vec3 worldPos, uint kind, vec3 position) {
    if (kind == 0u) {
        return position;
    }
    vec3 v = position - worldPos;
    return v / length(v);
}

// A light's colour at `worldPos`: range attenuation and the spot cone.
vec3 lightColorAt(vec3 worldPos, uint kind, vec3 position, vec3 color, float range,
    vec3 spotDirection, float cosInner, float cosOuter) {
    vec3 l = color;
    if (kind != 0u) {
        vec3 v = position - worldPos;
        float dist = length(v);
        vec3 d = v / dist;
        float r = pow(dist / range, 4.0);
        float window = clamp(1.0 - r, 0.0, 1.0);
        l = l * (window * window / max(dist * dist, 1e-8));
        if (kind == 2u) {
            float cosAngle = dot(-d, spotDirection);
            float t = clamp((cosAngle - cosOuter) / max(cosInner - cosOuter, 1e-6), 0.0, 1.0);
            l = l * (t * t);
        }
    }
    return l;
}

// Light i of the Scene block seen from `worldPos`: `d` the unit vector
// toward it, `l` its colour there, `position` its position (for a
// directional light, the unit vector toward it); returns its kind.
#ifdef LANTERNA_SHADOWS
// What of each of the Scene block's lights reaches this fragment (lights
// 0-3 in the first, 4-7 in the second; 0 in its shadow), set by the shader
// before it lights (ray_traced_shadows.comp.wgsl).
vec4 lightsSeenLow = vec4(1.0);
vec4 lightsSeenHigh = vec4(1.0);

float lightSeen(uint i) {
    vec4 v = i < 4u ? lightsSeenLow : lightsSeenHigh;
    uint k = i % 4u;
    return k == 0u ? v.x : (k == 1u ? v.y : (k == 2u ? v.z : v.w));
}
#endif

uint sceneLight(uint i, vec3 worldPos, out vec3 d, out vec3 l, out vec3 position) {
    Light light = scene.lights[i];
    uint kind = uint(light.position.w);
    position = kind == 0u ? normalize(light.position.xyz) : light.position.xyz;
    d = lightDirection(worldPos, kind, position);
    l = lightColorAt(worldPos, kind, position, light.color.rgb, light.color.a,
        normalize(light.direction.xyz), light.direction.w, light.params.x);
#ifdef LANTERNA_SHADOWS
    // In the light's shadow: only what reaches past the occluders arrives.
    l = l * lightSeen(i);
#endif
    return kind;
}

// L_l * f_r of one light: `kind` 0 directional (`position` is the unit
// vector toward it), 1 point, 2 spot; `w` the unit vector toward the eye.
vec3 lightTerm(vec3 worldPos, vec3 n, vec3 w, uint kind, vec3 position, vec3 color, float range,
    vec3 spotDirection, float cosInner, float cosOuter, vec3 mD, vec3 mS, float gamma,
    bool blinn) {
    vec3 d = lightDirection(worldPos, kind, position);
    vec3 l = lightColorAt(worldPos, kind, position, color, range, spotDirection, cosInner,
        cosOuter);
    vec3 diffuse = mD * clamp(dot(d, n), 0.0, 1.0);
    float s;
    if (blinn) {
        s = clamp(dot(n, normalize(d + w)), 0.0, 1.0);
    } else {
        vec3 r = 2.0 * n * dot(d, n) - d;
        s = clamp(dot(w, r), 0.0, 1.0);
    }
    vec3 specular = mS * specularPower(s, gamma);
    return l * (diffuse + specular);
}

// The equation at `worldPos`; `toEye` points from it to the eye (any
// length).
vec3 shade(vec3 worldPos, vec3 toEye, vec3 n, vec3 mD, vec3 mS, float gamma, vec3 mA, vec3 mE,
    bool blinn) {
    vec3 w = normalize(toEye);
    vec3 sum = vec3(0.0);
#ifdef LANTERNA_SPECIALIZED
    LANTERNA_LIGHTS
    vec3 ambient = LANTERNA_AMBIENT;
#else
    for (uint i = 0u; i < scene.counts.x; i = i + 1u) {
        Light light = scene.lights[i];
        vec3 position = light.position.xyz;
        uint kind = uint(light.position.w);
        if (kind == 0u) {
            position = normalize(position);
        }
#ifdef LANTERNA_SHADOWS
        float seen = lightSeen(i);
        if (seen <= 0.0) {
            continue;
        }
#else
        float seen = 1.0;
#endif
        sum = sum + seen * lightTerm(worldPos, n, w, kind, position, light.color.rgb, light.color.a,
            normalize(light.direction.xyz), light.direction.w, light.params.x, mD, mS, gamma,
            blinn);
    }
    vec3 ambient = ambientLight(n);
#endif
    return clamp(sum + ambient * mA + mE, vec3(0.0), vec3(1.0));
}
