enable wgpu_ray_query;
// Ray-traced shadows of a G-buffer (issue 31): for each pixel with a
// surface (position.w = 1) and each of the Scene block's lights, the
// fraction of rays toward the light that reach it. A light of radius 0
// casts one ray (directional: along its direction, unbounded; point and
// spot: up to the light): a hard shadow, 0 or 1. A light with a radius
// (point and spot: a ball of that radius; directional: a disc of that
// angular radius, radians) casts strata x strata rays toward points of
// the disc it shows the surface, one in each stratum of the unit square,
// at a place in the stratum of the pixel's own (interleaved gradient
// noise: neighbours' rays differ, a penumbra is fine-grained noise rather
// than strata^2 copies of the occluder) and shifted by the frame's offset
// (frames that accumulate shift it each frame): a soft shadow.
// Lights 0-3 go to visibility's r, g, b, a; lights 4-7 to visibility2's;
// 1 where there is no surface.

@group(0) @binding(0) var tlas: acceleration_structure;
@group(0) @binding(1) var gPosition: texture_2d<f32>;
@group(0) @binding(2) var gNormal: texture_2d<f32>;
@group(0) @binding(3) var visibility: texture_storage_2d<rgba16float, write>;
@group(0) @binding(5) var visibility2: texture_storage_2d<rgba16float, write>;

struct Light {
    position: vec4<f32>,
    color: vec4<f32>,
    direction: vec4<f32>,
    params: vec4<f32>,
};
// lighting.glsl's Scene block (std140: vectors and a matrix only).
struct Scene {
    viewProj: mat4x4<f32>,
    eye: vec4<f32>,
    ambient: array<vec4<f32>, 9>,
    counts: vec4<u32>,
    lights: array<Light, 8>,
};
@group(0) @binding(4) var<uniform> scene: Scene;

struct Settings {
    size: vec2<u32>,
    strata: u32,
    pad: u32,
    // Shifts every sample in the unit square (wrapped), for frames that
    // accumulate.
    offset: vec2<f32>,
    pad2: vec2<f32>,
    // Each light's radius (0: a point, a hard shadow): lights 0-3, 4-7.
    radii_low: vec4<f32>,
    radii_high: vec4<f32>,
};
var<immediate> settings: Settings;

// Whether the ray from `origin` along unit `d` reaches `far` unblocked.
fn reaches(origin: vec3<f32>, d: vec3<f32>, far: f32) -> bool {
    var rq: ray_query;
    // 4: terminate on the first hit (a shadow needs any).
    rayQueryInitialize(&rq, tlas, RayDesc(4u, 0xFFu, 0.0, far, origin, d));
    rayQueryProceed(&rq);
    return rayQueryGetCommittedIntersection(&rq).kind == 0u;
}

// Jimenez's interleaved gradient noise at pixel p, and a second value.
fn noise(p: vec2<u32>) -> vec2<f32> {
    let a = fract(52.9829189 * fract(0.06711056 * f32(p.x) + 0.00583715 * f32(p.y)));
    let b = fract(52.9829189 * fract(0.06711056 * f32(p.y + 17u) + 0.00583715 * f32(p.x + 29u)));
    return vec2<f32>(a, b);
}

// The fraction of light i that reaches `origin`.
fn seen(i: u32, origin: vec3<f32>, within: vec2<f32>) -> f32 {
    let light = scene.lights[i];
    let radii = select(settings.radii_high, settings.radii_low, i < 4u);
    let radius = radii[i % 4u];
    // Toward the light's centre, and how far it is.
    var toward = normalize(light.position.xyz);
    var far = 1.0e30;
    let directional = u32(light.position.w) == 0u;
    if (!directional) {
        let v = light.position.xyz - origin;
        far = length(v);
        toward = v / far;
    }
    if (radius <= 0.0) {
        return select(0.0, 1.0, reaches(origin, toward, far));
    }
    // The disc the light shows: across `toward`, of radius `spread` at
    // distance 1 (a ball's, or a directional light's angular radius).
    var spread = tan(min(radius, 1.5));
    if (!directional) {
        spread = radius / max(far, radius * 1.0001);
    }
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(toward.x) > 0.5);
    let t = normalize(cross(a, toward));
    let b = cross(toward, t);
    let m = max(settings.strata, 1u);
    var open = 0.0;
    for (var k = 0u; k < m; k++) {
        for (var j = 0u; j < m; j++) {
            let u = fract((f32(k) + within.x) / f32(m) + settings.offset.x);
            let v = fract((f32(j) + within.y) / f32(m) + settings.offset.y);
            // Uniform on the disc.
            let r = sqrt(u) * spread;
            let phi = 6.28318530718 * v;
            let d = normalize(toward + t * (r * cos(phi)) + b * (r * sin(phi)));
            if (reaches(origin, d, far)) {
                open += 1.0;
            }
        }
    }
    return open / f32(m * m);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= settings.size.x || id.y >= settings.size.y) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let position = textureLoad(gPosition, p, 0);
    if (position.w < 0.5) {
        textureStore(visibility, p, vec4<f32>(1.0));
        textureStore(visibility2, p, vec4<f32>(1.0));
        return;
    }
    let n = normalize(textureLoad(gNormal, p, 0).xyz);
    // Off the surface by more than a half-float position's error.
    let origin = position.xyz + n * 0.01;
    let within = noise(id.xy);
    var low = vec4<f32>(1.0);
    var high = vec4<f32>(1.0);
    let count = min(scene.counts.x, 8u);
    for (var i = 0u; i < count; i++) {
        let f = seen(i, origin, within);
        if (i < 4u) {
            low[i] = f;
        } else {
            high[i - 4u] = f;
        }
    }
    textureStore(visibility, p, low);
    textureStore(visibility2, p, high);
}
