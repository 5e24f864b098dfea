// GPU frustum culling (lanterna-passes' `culling`): one invocation an
// object tests its bounding sphere against the six planes of the view and,
// when it is not wholly outside one, appends its indexed draw command to
// `commands` (compacted by an atomic counter, which the draw's
// vkCmdDrawIndexedIndirectCount reads as its count). The command's
// firstInstance is the object's row, so the vertex shader finds its data
// at gl_InstanceIndex. Written in WGSL: naga's GLSL front end has no
// atomics.

struct Object {
    // World-space centre (xyz) and radius (w).
    sphere: vec4<f32>,
    index_count: u32,
    first_index: u32,
    vertex_offset: i32,
    // The row the draw reads (its firstInstance).
    row: u32,
}

struct Command {
    index_count: u32,
    instance_count: u32,
    first_index: u32,
    vertex_offset: i32,
    first_instance: u32,
}

struct Cull {
    // Inward-facing planes (xyz normal, w distance): a point p is inside
    // when dot(n, p) + w >= 0 for all six.
    // (naga allows no array among immediates, so six fields.)
    p0: vec4<f32>,
    p1: vec4<f32>,
    p2: vec4<f32>,
    p3: vec4<f32>,
    p4: vec4<f32>,
    p5: vec4<f32>,
    count: u32,
}

@group(0) @binding(0) var<storage, read> objects: array<Object>;
@group(0) @binding(1) var<storage, read_write> commands: array<Command>;
@group(0) @binding(2) var<storage, read_write> drawn: atomic<u32>;
var<immediate> cull: Cull;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= cull.count) {
        return;
    }
    let o = objects[i];
    let c = vec4<f32>(o.sphere.xyz, 1.0);
    let r = -o.sphere.w;
    if (dot(cull.p0, c) < r || dot(cull.p1, c) < r || dot(cull.p2, c) < r
        || dot(cull.p3, c) < r || dot(cull.p4, c) < r || dot(cull.p5, c) < r) {
        return;
    }
    let slot = atomicAdd(&drawn, 1u);
    commands[slot] = Command(o.index_count, 1u, o.first_index, o.vertex_offset, o.row);
}
