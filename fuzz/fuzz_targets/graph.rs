//! Render graphs: declarations driven by the input's bytes (resources of
//! any size and format, passes of every kind with any use, `after` edges,
//! outputs) compile to a plan or are refused; never a panic.
#![no_main]
use lanterna::graph::{DepthLoad, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::vk;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut bytes = data.iter().copied();
    let mut next = move || bytes.next().unwrap_or(0) as usize;
    let formats = [
        vk::Format::R8G8B8A8_UNORM,
        vk::Format::R16G16B16A16_SFLOAT,
        vk::Format::D32_SFLOAT,
    ];
    let mut g = RenderGraph::new();
    let images: Vec<_> = (0..1 + next() % 6)
        .map(|i| {
            let info = ImageInfo::new_2d(formats[next() % 3], next() as u32 % 9, 1 + next() as u32 % 9)
                .mips(1 + next() as u32 % 4);
            g.image(&format!("img{i}"), info)
        })
        .collect();
    let buffers: Vec<_> = (0..next() % 4)
        .map(|i| g.buffer(&format!("buf{i}"), (next() % 4) as u64 * 16))
        .collect();
    let passes = 1 + next() % 16;
    for p in 0..passes {
        let name = format!("p{p}");
        let mut b = match next() % 3 {
            0 => g.add_pass(&name),
            1 => g.add_compute_pass(&name),
            _ => g.add_transfer_pass(&name),
        };
        for _ in 0..next() % 6 {
            let img = images[next() % images.len()];
            b = match (next() % 11, buffers.is_empty()) {
                (0, _) => b.read(img),
                (1, _) => b.write_color(img, LoadOp::Clear([0.0; 4])),
                (2, _) => b.depth(img, DepthLoad::Clear(1.0)),
                (3, _) => b.storage_write(img),
                (4, _) => b.read_mip(img, next() as u32 % 5),
                (5, _) => b.write_color_mip(img, next() as u32 % 5, LoadOp::Load),
                (6, _) => b.copy_dst(img),
                (7, false) => b.storage_read(buffers[next() % buffers.len()]),
                (8, false) => b.storage_write(buffers[next() % buffers.len()]),
                (9, false) => b.uniform(buffers[next() % buffers.len()]),
                _ => b.copy_src(img),
            };
        }
        if next() % 4 == 0 {
            b = b.after(&format!("p{}", next() % (passes + 2)));
        }
        let _ = b;
    }
    for _ in 0..1 + next() % 3 {
        let img = images[next() % images.len()];
        g.output(img, [Output::Readback, Output::Present, Output::Export(None)][next() % 3]);
    }
    let _ = g.compile();
});
