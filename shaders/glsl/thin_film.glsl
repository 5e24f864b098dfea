// KHR_materials_iridescence: the Fresnel of a thin film (index filmIor,
// thickness in nanometres) over a base of reflectance baseF0, seen at
// cosine cos1 from outside index outsideIor (Belcour and Barla 2017, as
// the Khronos glTF Sample Renderer evaluates it: the Airy sum to second
// order, its phase shifts integrated against the CIE sensitivities and
// taken to linear Rec. 709). Included by gltf.frag.

float sq(float x) {
    return x * x;
}

vec3 fresnel0ToIor(vec3 f0) {
    vec3 s = sqrt(f0);
    return (vec3(1.0) + s) / (vec3(1.0) - s);
}

vec3 iorToFresnel0(vec3 transmitted, float incident) {
    vec3 r = (transmitted - vec3(incident)) / (transmitted + vec3(incident));
    return r * r;
}

float iorToFresnel0(float transmitted, float incident) {
    return sq((transmitted - incident) / (transmitted + incident));
}

// The CIE XYZ sensitivities' Fourier transform at optical path difference
// opd (nm) and phase shift, in linear Rec. 709.
vec3 filmSensitivity(float opd, vec3 shift) {
    float phase = 2.0 * PI * opd * 1.0e-9;
    vec3 val = vec3(5.4856e-13, 4.4201e-13, 5.2481e-13);
    vec3 pos = vec3(1.6810e+06, 1.7953e+06, 2.2084e+06);
    vec3 var = vec3(4.3278e+09, 9.3046e+09, 6.6121e+09);
    vec3 xyz = val * sqrt(2.0 * PI * var) * cos(pos * phase + shift) * exp(-phase * phase * var);
    xyz.x += 9.7470e-14 * sqrt(2.0 * PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x)
        * exp(-4.5282e+09 * phase * phase);
    xyz /= 1.0685e-7;
    mat3 toRec709 = mat3(3.2404542, -0.9692660, 0.0556434, -1.5371385, 1.8760108, -0.2040259,
        -0.4985314, 0.0415560, 1.0572252);
    return toRec709 * xyz;
}

vec3 thinFilmFresnel(float outsideIor, float filmIor, float cos1, float thickness, vec3 baseF0) {
    // The film fades in over its first 30 nm.
    float eta = mix(outsideIor, filmIor, smoothstep(0.0, 0.03, thickness));
    float sin2Sq = sq(outsideIor / eta) * (1.0 - sq(cos1));
    float cos2Sq = 1.0 - sin2Sq;
    if (cos2Sq < 0.0) {
        return vec3(1.0);
    }
    float cos2 = sqrt(cos2Sq);
    float r12 = schlick(vec3(iorToFresnel0(eta, outsideIor)), cos1).x;
    float t121 = 1.0 - r12;
    float phi12 = eta < outsideIor ? PI : 0.0;
    float phi21 = PI - phi12;
    vec3 baseIor = fresnel0ToIor(clamp(baseF0, vec3(0.0), vec3(0.9999)));
    vec3 r23 = schlick(iorToFresnel0(baseIor, eta), cos2);
    vec3 phi23 = vec3(baseIor.x < eta ? PI : 0.0, baseIor.y < eta ? PI : 0.0,
        baseIor.z < eta ? PI : 0.0);
    float opd = 2.0 * eta * thickness * cos2;
    vec3 phi = vec3(phi21) + phi23;
    vec3 r123 = clamp(r12 * r23, vec3(1e-5), vec3(0.9999));
    vec3 r = sqrt(r123);
    vec3 rs = sq(t121) * r23 / (vec3(1.0) - r123);
    vec3 sum = r12 + rs;
    vec3 cm = rs - t121;
    for (int m = 1; m <= 2; m++) {
        cm *= r;
        sum += cm * 2.0 * filmSensitivity(float(m) * opd, float(m) * phi);
    }
    return max(sum, vec3(0.0));
}

// (1 - max(x)) base + x layer: a mix by a colour.
vec3 rgbMix(vec3 base, vec3 layer, vec3 x) {
    return (1.0 - max(x.r, max(x.g, x.b))) * base + x * layer;
}
