// Level k of a depth pyramid from level k - 1 (see
// depth_pyramid_first.comp.wgsl): the farthest of the texels it covers.

@group(0) @binding(0) var above: texture_storage_2d<r32float, read>;
@group(0) @binding(1) var level: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let out = textureDimensions(level);
    if (id.x >= out.x || id.y >= out.y) {
        return;
    }
    let size = vec2<i32>(textureDimensions(above));
    let base = vec2<i32>(id.xy) * 2;
    let last = vec2<i32>(out) - 1;
    var reach = vec2<i32>(1, 1);
    if (i32(id.x) == last.x && size.x % 2 == 1) { reach.x = 2; }
    if (i32(id.y) == last.y && size.y % 2 == 1) { reach.y = 2; }
    var far = 0.0;
    for (var dy = 0; dy <= reach.y; dy = dy + 1) {
        for (var dx = 0; dx <= reach.x; dx = dx + 1) {
            let p = min(base + vec2<i32>(dx, dy), size - 1);
            far = max(far, textureLoad(above, p).r);
        }
    }
    textureStore(level, vec2<i32>(id.xy), vec4<f32>(far, 0.0, 0.0, 0.0));
}
