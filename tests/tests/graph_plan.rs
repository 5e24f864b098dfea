//! The render-graph compiler on plain data, without a device: order and
//! the exact barrier lists of real frame shapes (graph_rules.rs has culling,
//! errors and aliasing).

use lanterna::graph::{
    Access, Barrier, DepthLoad, ImageInfo, ImageRange, LoadOp, Origin, Output, PassDesc, PassKind,
    RenderGraph, ResourceDesc, ResourceKind, ResourceState, Use,
};
use lanterna::vk;
use vk::AccessFlags2 as A;
use vk::ImageLayout as L;
use vk::PipelineStageFlags2 as S;

const RGBA8: vk::Format = vk::Format::R8G8B8A8_UNORM;
const RGBA16F: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

fn range(mip: u32, count: u32) -> ImageRange {
    ImageRange {
        base_mip: mip,
        mip_count: count,
        base_layer: 0,
        layer_count: 1,
    }
}

#[allow(clippy::too_many_arguments)]
fn b(resource: usize, r: ImageRange, src: S, sa: A, dst: S, da: A, old: L, new: L) -> Barrier {
    Barrier {
        resource,
        range: r,
        src_stage: src,
        src_access: sa,
        dst_stage: dst,
        dst_access: da,
        old_layout: old,
        new_layout: new,
        queue_families: None,
    }
}

const DEPTH_STAGES: S =
    S::from_raw(S::EARLY_FRAGMENT_TESTS.as_raw() | S::LATE_FRAGMENT_TESTS.as_raw());
const DEPTH_RW: A = A::from_raw(
    A::DEPTH_STENCIL_ATTACHMENT_READ.as_raw() | A::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
);

/// A 4×4 RGBA8 image resource.
pub(crate) fn image4(name: &str, origin: Origin) -> ResourceDesc {
    ResourceDesc {
        name: name.into(),
        kind: ResourceKind::Image(ImageInfo::new_2d(RGBA8, 4, 4)),
        origin,
        output: None,
    }
}

/// A pass of `kind` using whole 4×4 images.
pub(crate) fn pass4(name: &str, kind: PassKind, uses: Vec<(usize, Access)>) -> PassDesc {
    let full = ImageRange::all(&ImageInfo::new_2d(RGBA8, 4, 4));
    PassDesc {
        name: name.into(),
        kind,
        uses: uses
            .into_iter()
            .map(|(resource, access)| Use {
                resource,
                access,
                range: full,
            })
            .collect(),
        after: vec![],
        async_queue: false,
    }
}

#[test]
fn gbuffer_lighting_tonemap_readback() {
    let mut g = RenderGraph::new();
    let albedo = g.image("albedo", ImageInfo::new_2d(RGBA8, 64, 64));
    let normal = g.image("normal", ImageInfo::new_2d(RGBA16F, 64, 64));
    let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, 64, 64));
    let hdr = g.image("hdr", ImageInfo::new_2d(RGBA16F, 64, 64));
    let ldr = g.image("ldr", ImageInfo::new_2d(RGBA8, 64, 64));
    let debug = g.image("debug", ImageInfo::new_2d(RGBA8, 64, 64));
    g.add_pass("gbuffer")
        .write_color(albedo, LoadOp::Clear([0.0; 4]))
        .write_color(normal, LoadOp::Clear([0.0; 4]))
        .depth(depth, DepthLoad::Clear(1.0));
    g.add_pass("lighting")
        .read(albedo)
        .read(normal)
        .write_color(hdr, LoadOp::Clear([0.0; 4]));
    g.add_pass("tonemap")
        .read(hdr)
        .write_color(ldr, LoadOp::DontCare);
    g.add_pass("debug-view")
        .read(albedo)
        .write_color(debug, LoadOp::DontCare);
    g.output(ldr, Output::Readback);
    let plan = g.compile().unwrap();

    assert_eq!(plan.order, vec![0, 1, 2]);
    assert_eq!(plan.culled, vec![3], "nothing needs the debug view");
    let life: Vec<_> = plan
        .lifetimes
        .iter()
        .map(|l| l.map(|l| (l.first, l.last)))
        .collect();
    assert_eq!(
        life,
        vec![
            Some((0, 1)),
            Some((0, 1)),
            Some((0, 0)),
            Some((1, 2)),
            Some((2, 2)),
            None
        ]
    );

    // First fit by size: normal @0, hdr @32K, albedo @64K; depth (dead
    // after pass 0) shares hdr's bytes, ldr (born in pass 2) shares normal's.
    let offsets: Vec<_> = plan
        .placements
        .iter()
        .map(|p| p.map(|p| p.offset))
        .collect();
    assert_eq!(
        offsets,
        vec![
            Some(65536),
            Some(0),
            Some(32768),
            Some(32768),
            Some(0),
            None
        ]
    );
    assert_eq!(plan.memory.aliased_bytes, 81920);
    assert_eq!(plan.memory.unaliased_bytes, 114688);

    let color_first = |r| {
        b(
            r,
            range(0, 1),
            S::NONE,
            A::NONE,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            L::UNDEFINED,
            L::COLOR_ATTACHMENT_OPTIMAL,
        )
    };
    let to_sampled = |r| {
        b(
            r,
            range(0, 1),
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            S::FRAGMENT_SHADER,
            A::SHADER_SAMPLED_READ,
            L::COLOR_ATTACHMENT_OPTIMAL,
            L::SHADER_READ_ONLY_OPTIMAL,
        )
    };
    assert_eq!(
        plan.barriers[0],
        vec![
            color_first(0),
            color_first(1),
            b(
                2,
                range(0, 1),
                S::NONE,
                A::NONE,
                DEPTH_STAGES,
                DEPTH_RW,
                L::UNDEFINED,
                L::DEPTH_ATTACHMENT_OPTIMAL
            ),
        ]
    );
    assert_eq!(
        plan.barriers[1],
        vec![
            to_sampled(0),
            to_sampled(1),
            // hdr reuses depth's bytes: wait for depth's last (writing) use.
            b(
                3,
                range(0, 1),
                DEPTH_STAGES,
                A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::UNDEFINED,
                L::COLOR_ATTACHMENT_OPTIMAL
            ),
        ]
    );
    assert_eq!(
        plan.barriers[2],
        vec![
            to_sampled(3),
            // ldr reuses normal's bytes: wait for normal's last read.
            b(
                4,
                range(0, 1),
                S::FRAGMENT_SHADER,
                A::NONE,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::UNDEFINED,
                L::COLOR_ATTACHMENT_OPTIMAL
            ),
        ]
    );
    assert_eq!(
        plan.final_barriers,
        vec![b(
            4,
            range(0, 1),
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            S::COPY,
            A::TRANSFER_READ,
            L::COLOR_ATTACHMENT_OPTIMAL,
            L::TRANSFER_SRC_OPTIMAL
        )]
    );

    let dot = g.to_dot(&plan);
    assert!(dot.starts_with("digraph lanterna {"));
    assert!(
        dot.contains("debug-view\\n(culled)") && dot.contains("color=grey"),
        "{dot}"
    );
    assert!(dot.contains("group 0 @ 32768"), "{dot}");
}

#[test]
fn compute_writes_a_storage_image_that_a_fragment_pass_samples() {
    let mut g = RenderGraph::new();
    let field = g.image(
        "field",
        ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, 32, 32),
    );
    let out = g.image("out", ImageInfo::new_2d(RGBA8, 32, 32));
    g.add_compute_pass("simulate").storage_write(field);
    g.add_pass("shade")
        .read(field)
        .write_color(out, LoadOp::Clear([0.0; 4]));
    g.output(out, Output::Readback);
    let plan = g.compile().unwrap();
    assert_eq!(plan.order, vec![0, 1]);
    assert_eq!(
        plan.barriers[0],
        vec![b(
            0,
            range(0, 1),
            S::NONE,
            A::NONE,
            S::COMPUTE_SHADER,
            A::SHADER_STORAGE_WRITE,
            L::UNDEFINED,
            L::GENERAL
        )]
    );
    assert_eq!(
        plan.barriers[1],
        vec![
            b(
                0,
                range(0, 1),
                S::COMPUTE_SHADER,
                A::SHADER_STORAGE_WRITE,
                S::FRAGMENT_SHADER,
                A::SHADER_SAMPLED_READ,
                L::GENERAL,
                L::SHADER_READ_ONLY_OPTIMAL
            ),
            b(
                1,
                range(0, 1),
                S::NONE,
                A::NONE,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                L::UNDEFINED,
                L::COLOR_ATTACHMENT_OPTIMAL
            ),
        ]
    );
    // Both live in pass 1: no aliasing.
    assert_eq!(plan.memory.aliased_bytes, plan.memory.unaliased_bytes);
}

#[test]
fn a_mip_chain_reads_level_k_and_writes_level_k_plus_1() {
    let mut g = RenderGraph::new();
    let pyramid = g.image("pyramid", ImageInfo::new_2d(RGBA8, 64, 64).mips(4));
    g.add_pass("level0")
        .write_color_mip(pyramid, 0, LoadOp::Clear([1.0; 4]));
    for k in 1..4 {
        g.add_pass(&format!("down{k}"))
            .read_mip(pyramid, k - 1)
            .write_color_mip(pyramid, k, LoadOp::DontCare);
    }
    let sampled = ResourceState {
        layout: L::SHADER_READ_ONLY_OPTIMAL,
        stage: S::FRAGMENT_SHADER,
        access: A::SHADER_SAMPLED_READ,
    };
    g.output(pyramid, Output::Export(Some(sampled)));
    let plan = g.compile().unwrap();
    assert_eq!(plan.order, vec![0, 1, 2, 3]);
    let write_first = |k| {
        b(
            0,
            range(k, 1),
            S::NONE,
            A::NONE,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            L::UNDEFINED,
            L::COLOR_ATTACHMENT_OPTIMAL,
        )
    };
    let read_prev = |k| {
        b(
            0,
            range(k, 1),
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            S::FRAGMENT_SHADER,
            A::SHADER_SAMPLED_READ,
            L::COLOR_ATTACHMENT_OPTIMAL,
            L::SHADER_READ_ONLY_OPTIMAL,
        )
    };
    assert_eq!(plan.barriers[0], vec![write_first(0)]);
    for k in 1..4u32 {
        assert_eq!(
            plan.barriers[k as usize],
            vec![read_prev(k - 1), write_first(k)],
            "pass down{k}"
        );
    }
    // Levels 0-2 are already sampled-readable by fragment shaders; only the
    // last level moves.
    assert_eq!(plan.final_barriers, vec![read_prev(3)]);
}

#[test]
fn two_reads_in_one_layout_need_no_barrier_and_write_after_read_is_execution_only() {
    let mut g = RenderGraph::new();
    let s = g.image("state", ImageInfo::new_2d(RGBA8, 8, 8));
    let out = g.image("out", ImageInfo::new_2d(RGBA8, 8, 8));
    g.add_compute_pass("write").storage_write(s);
    g.add_compute_pass("read-a")
        .storage_read(s)
        .storage_write(out);
    g.add_compute_pass("read-b")
        .storage_read(s)
        .storage_read_write(out);
    g.add_compute_pass("rewrite")
        .storage_write(s)
        .storage_read_write(out);
    g.output(s, Output::Export(None));
    g.output(out, Output::Export(None));
    let plan = g.compile().unwrap();
    assert_eq!(plan.order, vec![0, 1, 2, 3]);
    let state_barriers = |i: usize| {
        plan.barriers[i]
            .iter()
            .filter(|b| b.resource == 0)
            .copied()
            .collect::<Vec<_>>()
    };
    assert_eq!(
        state_barriers(1),
        vec![b(
            0,
            range(0, 1),
            S::COMPUTE_SHADER,
            A::SHADER_STORAGE_WRITE,
            S::COMPUTE_SHADER,
            A::SHADER_STORAGE_READ,
            L::GENERAL,
            L::GENERAL
        )]
    );
    assert_eq!(
        state_barriers(2),
        vec![],
        "a second read in the same layout and stage"
    );
    assert_eq!(
        state_barriers(3),
        vec![b(
            0,
            range(0, 1),
            S::COMPUTE_SHADER,
            A::NONE,
            S::COMPUTE_SHADER,
            A::NONE,
            L::GENERAL,
            L::GENERAL
        )],
        "write after read: execution dependency only"
    );
    assert!(plan.final_barriers.is_empty());
}

#[test]
fn buffers_get_buffer_barriers() {
    let mut g = RenderGraph::new();
    let verts = g.buffer("vertices", 4096);
    let color = g.image("color", ImageInfo::new_2d(RGBA8, 8, 8));
    g.add_compute_pass("generate").storage_write(verts);
    g.add_pass("draw")
        .vertex_buffer(verts)
        .write_color(color, LoadOp::Clear([0.0; 4]));
    g.output(color, Output::Readback);
    let plan = g.compile().unwrap();
    assert_eq!(plan.barriers[0], vec![], "a fresh buffer needs no barrier");
    assert_eq!(
        plan.barriers[1][0],
        b(
            0,
            range(0, 1),
            S::COMPUTE_SHADER,
            A::SHADER_STORAGE_WRITE,
            S::VERTEX_ATTRIBUTE_INPUT,
            A::VERTEX_ATTRIBUTE_READ,
            L::UNDEFINED,
            L::UNDEFINED
        )
    );
    assert_eq!(
        plan.memory.groups.len(),
        2,
        "buffers and images never share a block"
    );
}
