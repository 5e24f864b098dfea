// Two-phase occlusion culling, phase one (lanterna-passes' `occlusion`):
// the objects visible last frame (`visible`, written by phase two) and in
// the view now are drawn first, their commands compacted by an atomic
// counter. Their depth builds this frame's pyramid, which phase two tests
// the rest against.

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
@group(0) @binding(3) var<storage, read> visible: array<u32>;
@group(0) @binding(4) var<uniform> params: Params;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= params.count || visible[i] == 0u) {
        return;
    }
    let o = objects[i];
    let c = vec4<f32>(o.sphere.xyz, 1.0);
    for (var p = 0u; p < 6u; p = p + 1u) {
        if (dot(params.planes[p], c) < -o.sphere.w) {
            return;
        }
    }
    let slot = atomicAdd(&drawn, 1u);
    commands[slot] = Command(o.index_count, 1u, o.first_index, o.vertex_offset, o.row);
}
