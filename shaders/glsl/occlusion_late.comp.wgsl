// Two-phase occlusion culling, phase two (see occlusion_early.comp.wgsl):
// every object in the view is tested against this frame's depth pyramid
// (built from what phase one drew); one no pyramid texel under its screen
// rectangle is farther than is hidden. The result is next frame's
// `visible`; an object visible now that phase one did not draw is drawn
// by phase two. Conservative: the rectangle bounds the sphere's box, and
// an object that reaches the near plane is visible.

struct Object {
    sphere: vec4<f32>,
    index_count: u32,
    first_index: u32,
    vertex_offset: i32,
    row: u32,
}

struct Command {
    index_count: u32,
    instance_count: u32,
    first_index: u32,
    vertex_offset: i32,
    first_instance: u32,
}

struct Params {
    view_proj: mat4x4<f32>,
    planes: array<vec4<f32>, 6>,
    depth_size: vec2<u32>,
    count: u32,
    levels: u32,
}

@group(0) @binding(0) var<storage, read> objects: array<Object>;
@group(0) @binding(1) var<storage, read_write> commands: array<Command>;
@group(0) @binding(2) var<storage, read_write> drawn: atomic<u32>;
@group(0) @binding(3) var<storage, read_write> visible: array<u32>;
@group(0) @binding(4) var<uniform> params: Params;
@group(0) @binding(5) var pyramid: texture_2d<f32>;

fn hidden(o: Object) -> bool {
    var lo = vec3<f32>(1e30, 1e30, 1e30);
    var hi = vec3<f32>(-1e30, -1e30, -1e30);
    for (var k = 0u; k < 8u; k = k + 1u) {
        let s = vec3<f32>(f32(k & 1u), f32((k >> 1u) & 1u), f32((k >> 2u) & 1u)) * 2.0 - 1.0;
        let clip = params.view_proj * vec4<f32>(o.sphere.xyz + s * o.sphere.w, 1.0);
        if (clip.w <= 1e-6) {
            return false;
        }
        let ndc = clip.xyz / clip.w;
        lo = min(lo, ndc);
        hi = max(hi, ndc);
    }
    if (lo.z <= 0.0) {
        return false;
    }
    // The rectangle in depth pixels, clamped to the image.
    let size = vec2<f32>(params.depth_size);
    let last = vec2<i32>(params.depth_size) - 1;
    let p0 = clamp(vec2<i32>(floor((lo.xy * 0.5 + 0.5) * size)), vec2<i32>(0, 0), last);
    let p1 = clamp(vec2<i32>(floor((hi.xy * 0.5 + 0.5) * size)), vec2<i32>(0, 0), last);
    let span = max(p1.x - p0.x, p1.y - p0.y) + 1;
    // Pyramid level L's texel covers 2^(L+1) depth pixels a side: the level
    // at which the rectangle spans at most two texels.
    var level = 0u;
    while ((2 << level) < span && level + 1u < params.levels) {
        level = level + 1u;
    }
    let dims = vec2<i32>(textureDimensions(pyramid, level));
    let t0 = min(p0 >> vec2<u32>(level + 1u), dims - 1);
    let t1 = min(p1 >> vec2<u32>(level + 1u), dims - 1);
    var far = 0.0;
    for (var y = t0.y; y <= t1.y; y = y + 1) {
        for (var x = t0.x; x <= t1.x; x = x + 1) {
            far = max(far, textureLoad(pyramid, vec2<i32>(x, y), i32(level)).r);
        }
    }
    return lo.z > far;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= params.count) {
        return;
    }
    let o = objects[i];
    let c = vec4<f32>(o.sphere.xyz, 1.0);
    var seen = true;
    for (var p = 0u; p < 6u; p = p + 1u) {
        if (dot(params.planes[p], c) < -o.sphere.w) {
            seen = false;
        }
    }
    if (seen) {
        seen = !hidden(o);
    }
    let before = visible[i];
    visible[i] = select(0u, 1u, seen);
    if (seen && before == 0u) {
        let slot = atomicAdd(&drawn, 1u);
        commands[slot] = Command(o.index_count, 1u, o.first_index, o.vertex_offset, o.row);
    }
}
