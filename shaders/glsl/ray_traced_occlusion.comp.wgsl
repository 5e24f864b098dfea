enable wgpu_ray_query;
// Ray-traced ambient occlusion of a G-buffer (issue 31): for each pixel
// with a surface (position.w = 1), strata x strata cosine-weighted rays
// about its normal, one in each stratum of the unit square (at a place in
// the stratum of the pixel's own, hashed from its coordinates, so that
// neighbours' rays differ and an occluder casts noise rather than m^2 hard
// copies of itself; shifted by the frame's offset, wrapped: frames that
// accumulate shift it each frame), traced up to `radius`; the fraction
// that escapes is what the ambient term keeps (1 where there is no
// surface).

@group(0) @binding(0) var scene: acceleration_structure;
@group(0) @binding(1) var gPosition: texture_2d<f32>;
@group(0) @binding(2) var gNormal: texture_2d<f32>;
@group(0) @binding(3) var occlusion: texture_storage_2d<r32float, write>;

struct Settings {
    size: vec2<u32>,
    strata: u32,
    radius: f32,
    // Shifts every sample in the unit square (wrapped), for frames that
    // accumulate.
    offset: vec2<f32>,
};
var<immediate> settings: Settings;

// PCG's output permutation of one word (Jarzynski and Olano, "Hash
// Functions for GPU Rendering", 2020).
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Two numbers in [0, 1) of pixel p.
fn jitter(p: vec2<u32>) -> vec2<f32> {
    let a = pcg(p.x + pcg(p.y));
    let b = pcg(a);
    return vec2<f32>(f32(a >> 8u), f32(b >> 8u)) / 16777216.0;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= settings.size.x || id.y >= settings.size.y) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let position = textureLoad(gPosition, p, 0);
    if (position.w < 0.5) {
        textureStore(occlusion, p, vec4<f32>(1.0, 0.0, 0.0, 1.0));
        return;
    }
    let n = normalize(textureLoad(gNormal, p, 0).xyz);
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.5);
    let t = normalize(cross(a, n));
    let b = cross(n, t);
    // Off the surface by more than a half-float position's error.
    let origin = position.xyz + n * 0.01;
    let m = max(settings.strata, 1u);
    let within = jitter(id.xy);
    var open = 0.0;
    for (var i = 0u; i < m; i++) {
        for (var j = 0u; j < m; j++) {
            let u = fract((f32(i) + within.x) / f32(m) + settings.offset.x);
            let v = fract((f32(j) + within.y) / f32(m) + settings.offset.y);
            let r = sqrt(u);
            let phi = 6.28318530718 * v;
            let d = t * (r * cos(phi)) + b * (r * sin(phi)) + n * sqrt(1.0 - u);
            var rq: ray_query;
            // 4: terminate on the first hit (occlusion needs any).
            rayQueryInitialize(&rq, scene, RayDesc(4u, 0xFFu, 0.0, settings.radius, origin, d));
            rayQueryProceed(&rq);
            if (rayQueryGetCommittedIntersection(&rq).kind == 0u) {
                open += 1.0;
            }
        }
    }
    textureStore(occlusion, p, vec4<f32>(open / f32(m * m), 0.0, 0.0, 1.0));
}
