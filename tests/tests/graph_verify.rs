//! The barrier verifier (`Plan::verify`): every plan the compiler makes
//! passes it; every mutant of those plans (a barrier deleted, or one of its
//! masks weakened by one bit) that is really wrong is flagged; a sample of
//! the flagged mutants, executed on lavapipe, is reported by
//! synchronization validation too.

use lanterna::graph::verify::{verify_with, Chains};
use lanterna::graph::{
    Access, DepthLoad, HistoryInit, ImageHandle, ImageInfo, ImageRange, LoadOp, Output,
    RenderGraph, ResourceState, ShaderUse,
};
use lanterna::vk;
use lanterna_tests::mutation::{check_plan, mutations, Mutation, Tally};

/// A small deterministic generator (no seed files to keep).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

#[derive(Clone, Copy)]
struct Img {
    handle: ImageHandle,
    info: ImageInfo,
    depth: bool,
}

/// A random graph of images (mips, layers, a depth image), buffers, graphics,
/// compute and transfer passes, outputs of every kind, and sometimes a
/// history image: plain data, compiled without a device.
pub(crate) fn random_graph(seed: u64) -> RenderGraph<'static> {
    random_graph_async(seed, 0)
}

/// [`random_graph`] with `percent` of its compute and transfer passes
/// asking for the async queue.
pub(crate) fn random_graph_async(seed: u64, percent: u64) -> RenderGraph<'static> {
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut to_async = Rng(seed ^ 0x5851_f42d_4c95_7f2d);
    let mut lane = move || percent > 0 && to_async.chance(percent);
    let mut g = RenderGraph::new();
    let rgba = vk::Format::R8G8B8A8_UNORM;
    let mut images: Vec<Img> = Vec::new();
    for i in 0..2 + rng.below(4) {
        let info = ImageInfo::new_2d(rgba, 16, 16)
            .mips(1 + rng.below(3) as u32)
            .layers(1 + rng.below(2) as u32);
        images.push(Img {
            handle: g.image(&format!("image{i}"), info),
            info,
            depth: false,
        });
    }
    let depth_info = ImageInfo::new_2d(vk::Format::D32_SFLOAT, 16, 16);
    images.push(Img {
        handle: g.image("depth", depth_info),
        info: depth_info,
        depth: true,
    });
    let buffers: Vec<_> = (0..1 + rng.below(3))
        .map(|i| g.buffer(&format!("buffer{i}"), 256))
        .collect();
    let history = rng.chance(40).then(|| {
        let info = ImageInfo::new_2d(rgba, 16, 16);
        g.history_image("history", info, HistoryInit::Clear([0.0; 4]))
    });
    // Which subresources hold data (may be read).
    let mut written_img: Vec<Vec<bool>> = images
        .iter()
        .map(|i| vec![false; i.info.mip_levels as usize])
        .collect();
    let mut written_buf = vec![false; buffers.len()];
    let full = |i: &Img| ImageRange::all(&i.info);
    for p in 0..6 + rng.below(14) {
        let name = format!("pass{p}");
        match rng.below(4) {
            0 | 1 => {
                // Graphics: a colour attachment (one level, or all of a
                // one-level image), maybe depth, sampled inputs.
                let colour: Vec<usize> = (0..images.len()).filter(|&i| !images[i].depth).collect();
                let target = colour[rng.below(colour.len())];
                let level = rng.below(images[target].info.mip_levels as usize) as u32;
                let load = if written_img[target][level as usize] && rng.chance(50) {
                    LoadOp::Load
                } else {
                    LoadOp::Clear([0.0; 4])
                };
                let mut b = g.add_pass(&name).access(
                    images[target].handle,
                    Access::ColorAttachment(load),
                    Some(ImageRange::mip(level, &images[target].info)),
                );
                let depth = images.len() - 1;
                if rng.chance(40) {
                    let access = if written_img[depth][0] && rng.chance(40) {
                        Access::DepthRead
                    } else {
                        Access::DepthAttachment(DepthLoad::Clear(1.0))
                    };
                    b = b.access(images[depth].handle, access, None);
                    written_img[depth][0] |= access != Access::DepthRead;
                }
                for _ in 0..rng.below(3) {
                    let i = rng.below(images.len());
                    if i == target || i == depth || !written_img[i].iter().all(|&w| w) {
                        continue;
                    }
                    b = b.access(images[i].handle, Access::Sampled(ShaderUse::Fragment), None);
                }
                if let Some(h) = history.filter(|_| rng.chance(30)) {
                    b = b.access(h.previous, Access::Sampled(ShaderUse::Fragment), None);
                }
                if rng.chance(15) {
                    if let Some(k) = (0..buffers.len()).find(|&k| written_buf[k]) {
                        // Vertices or indirect commands, alike to the barriers
                        // but for their stage (and not drawing the rng again).
                        let read = if k % 2 == 0 {
                            Access::VertexBuffer
                        } else {
                            Access::IndirectRead
                        };
                        b = b.access(buffers[k], read, None);
                    }
                }
                let _ = b;
                written_img[target][level as usize] = true;
            }
            2 => {
                // Compute: storage reads and one write (image or buffer);
                // every third a ray-tracing pipeline's (its own stage).
                let shader = if p % 3 == 0 {
                    ShaderUse::RayTracing
                } else {
                    ShaderUse::Compute
                };
                let mut b = g.add_compute_pass(&name);
                if lane() {
                    b = b.on_async_queue();
                }
                let mut read = Vec::new();
                for _ in 0..rng.below(3) {
                    if rng.chance(50) {
                        let k = rng.below(buffers.len());
                        if written_buf[k] {
                            // Buffer 2 stands for an acceleration
                            // structure: traced, and refitted below.
                            let read = if k == 2 {
                                Access::AccelerationRead(shader)
                            } else {
                                Access::StorageRead(shader)
                            };
                            b = b.access(buffers[k], read, None);
                        }
                    } else {
                        let i = rng.below(images.len() - 1);
                        if written_img[i].iter().all(|&w| w) {
                            read.push(i);
                            b = b.access(images[i].handle, Access::Sampled(shader), None);
                        }
                    }
                }
                if let Some(h) = history.filter(|_| rng.chance(50)) {
                    b = b
                        .access(h.previous, Access::StorageRead(shader), None)
                        .access(h.current, Access::StorageWrite(shader), None);
                } else if rng.chance(50) || read.len() + 1 >= images.len() {
                    let k = rng.below(buffers.len());
                    let access = if written_buf[k] && rng.chance(50) {
                        if k == 2 {
                            Access::AccelerationBuild
                        } else {
                            Access::StorageReadWrite(shader)
                        }
                    } else {
                        Access::StorageWrite(shader)
                    };
                    b = b.access(buffers[k], access, None);
                    let bottom = (0..2.min(k)).find(|&j| written_buf[j]);
                    if let (2, Some(j)) = (k, bottom) {
                        // A written buffer 0 or 1 stands for a bottom level
                        // that buffer 2's build (or the pass writing it)
                        // reads (not drawing the rng).
                        b = b.access(buffers[j], Access::AccelerationBuildRead, None);
                    }
                    written_buf[k] = true;
                } else {
                    let free: Vec<usize> = (0..images.len() - 1)
                        .filter(|i| !read.contains(i))
                        .collect();
                    let i = free[rng.below(free.len())];
                    let level = rng.below(images[i].info.mip_levels as usize) as u32;
                    b = b.access(
                        images[i].handle,
                        Access::StorageWrite(shader),
                        Some(ImageRange::mip(level, &images[i].info)),
                    );
                    written_img[i][level as usize] = true;
                }
                let _ = b;
            }
            _ => {
                // Transfer: a copy between two colour images, or into a
                // buffer.
                let src = rng.below(images.len() - 1);
                let dst = rng.below(images.len() - 1);
                if src == dst || !written_img[src].iter().all(|&w| w) {
                    let k = rng.below(buffers.len());
                    let b = g.add_transfer_pass(&name);
                    let b = if lane() { b.on_async_queue() } else { b };
                    b.access(buffers[k], Access::TransferDst, None);
                    written_buf[k] = true;
                    continue;
                }
                let b = g.add_transfer_pass(&name);
                let b = if lane() { b.on_async_queue() } else { b };
                b.access(images[src].handle, Access::TransferSrc, None)
                    .access(
                        images[dst].handle,
                        Access::TransferDst,
                        Some(full(&images[dst])),
                    );
                written_img[dst].iter_mut().for_each(|w| *w = true);
            }
        }
    }
    // Outputs of each kind, on what was written.
    let done: Vec<usize> = (0..images.len() - 1)
        .filter(|&i| written_img[i].iter().all(|&w| w))
        .collect();
    for (n, &i) in done.iter().enumerate() {
        let output = match n % 3 {
            0 => Output::Readback,
            1 => Output::Export(None),
            _ => Output::Export(Some(ResourceState {
                layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
                access: vk::AccessFlags2::SHADER_SAMPLED_READ,
            })),
        };
        g.output(images[i].handle, output);
    }
    for (k, &b) in buffers.iter().enumerate() {
        if written_buf[k] && k % 2 == 0 {
            g.output(b, Output::Readback);
        }
    }
    g
}

#[test]
fn every_really_wrong_mutant_of_every_plan_is_flagged_and_no_compiled_plan_is() {
    let mut tally = Tally::default();
    let mut builds_read = 0;
    for seed in 0..150 {
        let mut g = random_graph(seed);
        let plan = match g.compile() {
            Ok(p) => p,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        check_plan(g.desc(), &plan, &mut tally);
        builds_read += g
            .desc()
            .passes
            .iter()
            .flat_map(|p| &p.uses)
            .filter(|u| u.access == Access::AccelerationBuildRead)
            .count();
    }
    eprintln!("verifier on 150 random plans: {tally:?}; {builds_read} build reads");
    assert!(
        builds_read >= 10,
        "top-level builds that read a bottom level: {builds_read}"
    );
    assert_eq!(tally.plans, 150);
    assert!(tally.mutants > 5000, "{tally:?}");
    // Most mutants of a plan with no redundant barrier are wrong.
    assert!(tally.wrong * 2 > tally.mutants, "{tally:?}");
}

#[test]
fn every_really_wrong_mutant_of_every_two_queue_plan_is_flagged() {
    use lanterna::graph::{compile_with, memory, CompileOptions, Queues};
    // The async lane on the main family (a second submission) and on a
    // family of its own (ownership transfers).
    for async_family in [0, 1] {
        let mut tally = Tally::default();
        let mut crossing = 0;
        for seed in 0..80 {
            let g = random_graph_async(seed, 50);
            let desc = g.desc().clone();
            let options = CompileOptions {
                queues: Queues {
                    main_family: 0,
                    async_family: Some(async_family),
                },
                ..Default::default()
            };
            let plan = compile_with(&desc, &|r| memory::estimate(&desc.resources[r]), options)
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            crossing += (plan.submissions.len() > 1) as usize;
            check_plan(&desc, &plan, &mut tally);
        }
        eprintln!("verifier on 80 two-queue plans (async family {async_family}): {tally:?}");
        assert!(crossing >= 60, "{crossing} of 80 plans use both queues");
        assert!(tally.wrong * 2 > tally.mutants, "{tally:?}");
    }
}

#[test]
fn the_verifier_names_the_resource_the_pass_and_the_hazard() {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);
    let a = g.image("albedo", info);
    let out = g.image("out", info);
    g.add_pass("gbuffer")
        .write_color(a, LoadOp::Clear([0.0; 4]));
    g.add_pass("shade")
        .read(a)
        .write_color(out, LoadOp::DontCare);
    g.output(out, Output::Readback);
    let mut plan = g.compile().unwrap();
    plan.barriers[1].retain(|b| b.resource != 0);
    let err = plan.verify(g.desc()).unwrap_err().to_string();
    assert!(
        err.contains("'albedo'") && err.contains("pass 'shade'"),
        "{err}"
    );
    assert!(err.contains("COLOR_ATTACHMENT_OPTIMAL"), "{err}");
}

/// A transient read in two stages after its write (no barrier between
/// two reads), whose bytes another takes over: the aliasing barrier waits
/// for both reads, not only the later one (seed 133 of the random graphs
/// found it once the bottom-level reads of acceleration-structure builds
/// joined them).
#[test]
fn a_transient_taking_over_bytes_waits_for_every_read_since_the_last_write() {
    use lanterna::graph::compile;
    let mut g = RenderGraph::new();
    let old = g.buffer("old", 256);
    let (seen, built, new) = (
        g.buffer("seen", 256),
        g.buffer("built", 256),
        g.buffer("new", 256),
    );
    g.add_transfer_pass("fill")
        .access(old, Access::TransferDst, None);
    g.add_compute_pass("read in compute")
        .access(old, Access::StorageRead(ShaderUse::Compute), None)
        .access(seen, Access::StorageWrite(ShaderUse::Compute), None);
    g.add_compute_pass("read by a build")
        .access(old, Access::AccelerationBuildRead, None)
        .access(built, Access::StorageWrite(ShaderUse::Compute), None);
    g.add_transfer_pass("overwrite")
        .access(new, Access::TransferDst, None);
    for h in [seen, built, new] {
        g.output(h, Output::Readback);
    }
    let plan = compile(g.desc()).unwrap();
    let (p_old, p_new) = (plan.placements[0].unwrap(), plan.placements[3].unwrap());
    assert_eq!(
        (p_old.group, p_old.offset),
        (p_new.group, p_new.offset),
        "'new' reuses 'old'"
    );
    let last = plan.order.iter().position(|&p| p == 3).unwrap();
    let handover = plan.barriers[last]
        .iter()
        .find(|b| b.resource == 3)
        .unwrap();
    let both = vk::PipelineStageFlags2::COMPUTE_SHADER
        | vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR;
    assert!(handover.src_stage.contains(both), "{handover:?}");
    plan.verify(g.desc()).unwrap();
}

/// A sample of the flagged mutants of executable random graphs, run on
/// lavapipe under synchronization validation: the layer reports them too.
#[test]
fn flagged_mutants_executed_on_lavapipe_are_reported_by_synchronization_validation() {
    use crate::graph_random::{normalize, run_case, run_case_with, strategy, Kit};
    use lanterna::{Context, ContextDesc, Validation, ValidationLog};
    use proptest::strategy::{Strategy, ValueTree};
    use proptest::test_runner::TestRunner;
    lanterna_tests::harness::init_logging();
    let log = std::sync::Arc::new(ValidationLog::default());
    let ctx = Context::with_log(
        ContextDesc::default().validation(Validation::Sync),
        log.clone(),
    )
    .unwrap();
    let kit = Kit::new(&ctx).unwrap();
    let mut gen = TestRunner::deterministic();
    let (mut sampled, mut confirmed) = (0usize, 0usize);
    let mut unconfirmed = Vec::new();
    for case in 0..6 {
        let (n_images, n_buffers, passes) = strategy().new_tree(&mut gen).unwrap().current();
        let planned = normalize(n_images, n_buffers, &passes);
        // The plan as compiled: clean.
        let mut compiled = None;
        run_case_with(&ctx, &kit, n_images, n_buffers, &planned, &mut |d, p| {
            compiled = Some((d.clone(), p.clone()));
        })
        .unwrap();
        assert!(
            log.take().is_empty(),
            "case {case}: the compiled plan is clean"
        );
        let (desc, plan) = compiled.expect("the plan was seen");
        let flagged: Vec<Mutation> = mutations(&plan)
            .into_iter()
            .filter(|m| {
                let mut mutant = plan.clone();
                m.apply(&mut mutant);
                verify_with(&desc, &mutant, Chains::Every).is_err()
            })
            .collect();
        // Every seventh, so each kind of mutation is sampled.
        for m in flagged.iter().step_by(7) {
            sampled += 1;
            let _ = run_case_with(&ctx, &kit, n_images, n_buffers, &planned, &mut |_, p| {
                m.apply(p)
            });
            let reported = !log.take().is_empty();
            // A clean frame puts back what the mutant left wrong (the
            // imported image's layout), so the next mutant is judged alone.
            let _ = run_case(&ctx, &kit, n_images, n_buffers, &planned);
            let _ = log.take();
            if !reported {
                unconfirmed.push(*m);
            } else {
                confirmed += 1;
            }
        }
    }
    drop(kit);
    drop(ctx);
    let kind = |m: &Mutation| match m {
        Mutation::DropWait(_) => "wait dropped",
        Mutation::Delete(_) => "deleted",
        Mutation::SrcStage(..) => "src stage",
        Mutation::SrcAccess(..) => "src access",
        Mutation::DstStage(..) => "dst stage",
        Mutation::DstAccess(..) => "dst access",
    };
    let mut missed: std::collections::BTreeMap<&str, usize> = Default::default();
    for m in &unconfirmed {
        *missed.entry(kind(m)).or_default() += 1;
    }
    eprintln!(
        "layer on {sampled} sampled flagged mutants: {confirmed} reported; not seen, by kind: {missed:?}"
    );
    assert!(sampled >= 30, "{sampled}");
    // The layer does not see every access-mask detail (measured: about
    // two in three reported); most of what it misses are single access
    // bits.
    assert!(confirmed * 10 >= sampled * 6, "{confirmed} of {sampled}");
}

/// In debug builds, a pass's commands may only touch what it declared: the
/// graph placed no barrier for anything else.
#[test]
fn a_pass_touching_an_undeclared_resource_is_a_typed_error_naming_both() {
    use lanterna::graph::GraphRunner;
    let err = lanterna_tests::try_with_context(lanterna::Validation::Sync, |ctx| {
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4);
        let a = g.image("albedo", info);
        let b = g.image("secret", info);
        g.add_transfer_pass("make").copy_dst(b).record(move |cx| {
            let img = cx.image(b)?;
            cx.commands()?.clear_color_image(img, [0.0; 4]);
            Ok(())
        });
        g.add_transfer_pass("clear").copy_dst(a).record(move |cx| {
            let _ = cx.image(a)?;
            let _ = cx.image(b)?; // not declared by this pass
            Ok(())
        });
        g.output(a, Output::Readback);
        g.output(b, Output::Readback);
        Ok(runner.run(g).map(|_| ()))
    })
    .unwrap_or_else(|e| panic!("{e}"))
    .unwrap_err();
    assert!(
        matches!(
            err.graph_error(),
            Some(lanterna::GraphError::Undeclared { pass, resource }) if pass == "clear" && resource == "secret"
        ),
        "{err}"
    );
}
