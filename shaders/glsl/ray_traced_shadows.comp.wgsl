enable wgpu_ray_query;
// Ray-traced hard shadows of a G-buffer (issue 31): for each pixel with a
// surface (position.w = 1) and each of the Scene block's lights, one ray
// toward the light (directional: along its direction, unbounded; point
// and spot: up to the light); bit i of the result is set where light i is
// seen. The result is stored as a float (the bits' value, exact up to
// 2^24) so that the lighting pass samples it as a texture; 255 where
// there is no surface.

@group(0) @binding(0) var tlas: acceleration_structure;
@group(0) @binding(1) var gPosition: texture_2d<f32>;
@group(0) @binding(2) var gNormal: texture_2d<f32>;
@group(0) @binding(3) var visibility: texture_storage_2d<r32float, write>;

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
};
var<immediate> settings: Settings;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= settings.size.x || id.y >= settings.size.y) {
        return;
    }
    let p = vec2<i32>(id.xy);
    let position = textureLoad(gPosition, p, 0);
    if (position.w < 0.5) {
        textureStore(visibility, p, vec4<f32>(255.0, 0.0, 0.0, 1.0));
        return;
    }
    let n = normalize(textureLoad(gNormal, p, 0).xyz);
    // Off the surface by more than a half-float position's error.
    let origin = position.xyz + n * 0.01;
    var seen = 0u;
    for (var i = 0u; i < min(scene.counts.x, 8u); i++) {
        let light = scene.lights[i];
        var d = normalize(light.position.xyz);
        var far = 1.0e30;
        if (u32(light.position.w) != 0u) {
            let v = light.position.xyz - origin;
            far = length(v);
            d = v / far;
        }
        var rq: ray_query;
        // 4: terminate on the first hit (a shadow needs any).
        rayQueryInitialize(&rq, tlas, RayDesc(4u, 0xFFu, 0.0, far, origin, d));
        rayQueryProceed(&rq);
        if (rayQueryGetCommittedIntersection(&rq).kind == 0u) {
            seen = seen | (1u << i);
        }
    }
    textureStore(visibility, p, vec4<f32>(f32(seen), 0.0, 0.0, 1.0));
}
