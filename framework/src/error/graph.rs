//! Why a render graph was refused.

/// Why a render graph was refused: at declaration, compilation or
/// execution. Every variant names its passes and resources.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// Several declaration mistakes, in the order made.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Declaration(Vec<GraphError>),
    /// An image with a zero extent, level count or layer count.
    #[error("image '{image}' has an empty extent, level or layer count: {info}")]
    EmptyImage {
        /// The image.
        image: String,
        /// Its description.
        info: String,
    },
    /// An image whose sample count is not a power of two from 1 to 64.
    #[error("image '{image}' has {samples} samples a texel: give 1, 2, 4, 8, 16, 32 or 64")]
    InvalidSamples {
        /// The image.
        image: String,
        /// The count given.
        samples: u32,
    },
    /// A multisampled image of more samples than the device renders its
    /// kind of attachment (colour or depth) with.
    #[error(
        "image '{image}' has {samples} samples a texel, which this device does not render {kind} \
         with (it does {supported:?}): ask the device first (DeviceInfo's limits) or use fewer"
    )]
    UnsupportedSamples {
        /// The image.
        image: String,
        /// The count declared.
        samples: u32,
        /// "colour attachments" or "depth attachments".
        kind: String,
        /// The counts the device supports for them.
        supported: Vec<u32>,
    },
    /// A buffer of zero bytes.
    #[error("buffer '{buffer}' has size 0")]
    EmptyBuffer {
        /// The buffer.
        buffer: String,
    },
    /// Two passes with one name.
    #[error("two passes are named '{pass}'")]
    DuplicatePass {
        /// The name.
        pass: String,
    },
    /// A plan's barriers leave a hazard uncovered ([`Plan::verify`](crate::graph::Plan::verify)).
    #[error("the plan leaves '{resource}' (mip {mip}, layer {layer}) unsynchronized {at}: {why}; this is a bug in Lanterna's barrier placement (or in a plan edited by hand), please report it with the graph")]
    Unsynchronized {
        /// The resource.
        resource: String,
        /// Its mip level.
        mip: u32,
        /// Its array layer.
        layer: u32,
        /// Where in the plan.
        at: String,
        /// Which access is not covered, and how.
        why: String,
    },
    /// A graphics pass asked for the async compute queue.
    #[error("graphics pass '{pass}' asks for the async compute queue, which runs compute and transfer passes only; make it a compute pass or drop on_async_queue")]
    AsyncGraphics {
        /// The pass.
        pass: String,
    },
    /// Two history images of one graph share a name.
    #[error("two history images are named '{history}'; give each its own name (the runner keeps them by name)")]
    DuplicateHistory {
        /// The name.
        history: String,
    },
    /// A pass writes last frame's image of a history pair.
    #[error("pass '{pass}' writes '{resource}', last frame's image of a history pair, which is read only; write the pair's current image")]
    HistoryWritten {
        /// The pass.
        pass: String,
        /// The resource.
        resource: String,
    },
    /// A pass reads this frame's image of a history pair before anything
    /// wrote it this frame (last frame's contents are in `previous`).
    #[error(
        "pass '{pass}' reads '{resource}', this frame's image of a history pair, before anything \
         wrote it this frame; last frame's image is '{previous}': read the pair's `previous` \
         handle and write `current`"
    )]
    HistoryCurrentRead {
        /// The pass.
        pass: String,
        /// This frame's image.
        resource: String,
        /// Last frame's image (the resource to read).
        previous: String,
    },
    /// Two attachments of one pass with different sample counts.
    #[error(
        "pass '{pass}' renders to '{first}' ({first_samples} samples a pixel) and '{second}' \
         ({second_samples}): a pass's colour and depth attachments take one sample count; make \
         the depth image with ImageInfo::with_samples({first_samples}) (and resolve the colour \
         with write_color_resolved)"
    )]
    SampleCountMismatch {
        /// The pass.
        pass: String,
        /// The attachment declared first.
        first: String,
        /// Its samples a pixel.
        first_samples: u32,
        /// The attachment that differs.
        second: String,
        /// Its samples a pixel.
        second_samples: u32,
    },
    /// A history image is marked as an output.
    #[error("history image '{resource}' is marked as an output; copy it into a graph image in a pass and mark that one")]
    HistoryOutput {
        /// The resource.
        resource: String,
    },
    /// `after` names no pass of the graph.
    #[error("pass '{pass}' is declared after '{after}', which is no pass of this graph")]
    AfterUnknown {
        /// The pass.
        pass: String,
        /// The name it gave.
        after: String,
    },
    /// `after` by index names no pass.
    #[error("pass '{pass}' is declared after pass #{index}, which does not exist")]
    AfterIndex {
        /// The pass.
        pass: String,
        /// The index.
        index: usize,
    },
    /// A handle made by another graph.
    #[error("{what}: the handle belongs to another graph")]
    ForeignHandle {
        /// Where it was used.
        what: String,
    },
    /// A pass uses a resource in a way its kind cannot.
    #[error("pass '{pass}' ({kind}) cannot use '{resource}' as {access}")]
    WrongAccess {
        /// The pass.
        pass: String,
        /// Its kind.
        kind: String,
        /// The resource.
        resource: String,
        /// The use.
        access: String,
    },
    /// A subresource range outside its image.
    #[error("pass '{pass}': {range} lies outside image '{image}' ({info})")]
    OutsideImage {
        /// The pass.
        pass: String,
        /// The range asked for.
        range: String,
        /// The image.
        image: String,
        /// Its description.
        info: String,
    },
    /// A draw declared on a pass that is not a graphics pass.
    #[error("pass '{pass}' is not a graphics pass: it cannot draw")]
    DrawOutsideGraphics {
        /// The pass.
        pass: String,
    },
    /// A dispatch declared on a pass that is not a compute pass.
    #[error("pass '{pass}' is not a compute pass: declare it with add_compute_pass to dispatch")]
    DispatchOutsideCompute {
        /// The pass.
        pass: String,
    },
    /// A declared dispatch binds a name as another kind of resource than
    /// its shader declares it.
    #[error(
        "pass '{pass}': the dispatch binds '{name}' as {given}, but pipeline '{pipeline}' \
         declares it as {declared}; use the Dispatch method for {declared}"
    )]
    BindingKind {
        /// The pass.
        pass: String,
        /// The pipeline.
        pipeline: String,
        /// The name bound.
        name: String,
        /// What the shader declares (`storage image`, `uniform buffer`, ...).
        declared: String,
        /// What the dispatch bound it as.
        given: String,
    },
    /// A pass uses an acceleration structure that is not built, and no
    /// pass of the graph builds it before.
    #[error(
        "pass '{pass}' uses acceleration structure '{structure}', which is not built: build it \
         in this graph before the pass (RenderGraph::build_bottom_levels or build_top_level, \
         and trace it through the handle those return), or at once \
         (AccelerationStructure::bottom_level or top_level)"
    )]
    AccelerationNotBuilt {
        /// The pass.
        pass: String,
        /// The structure.
        structure: String,
    },
    /// A read of something nothing wrote before and nothing imports.
    #[error(
        "pass '{pass}' reads '{resource}', which nothing writes before it and nothing imports{}",
        .written_by_later.as_ref().map(|w| format!(" ('{w}' writes it, but is declared after)")).unwrap_or_default()
    )]
    ReadBeforeWrite {
        /// The pass.
        pass: String,
        /// The resource.
        resource: String,
        /// A pass declared later that writes it, if any.
        written_by_later: Option<String>,
    },
    /// The passes' dependencies form a cycle.
    #[error("the passes {} form a cycle", .passes.iter().map(|p| format!("'{p}'")).collect::<Vec<_>>().join(" → "))]
    Cycle {
        /// The cycle, its first pass repeated at the end.
        passes: Vec<String>,
    },
    /// One subresource used in two layouts by one pass.
    #[error(
        "pass '{pass}' uses '{resource}' (mip {mip}, layer {layer}) in two layouts at once \
         ({first:?} and {second:?}): a pass cannot read and render to the same subresource"
    )]
    TwoLayouts {
        /// The pass.
        pass: String,
        /// The image.
        resource: String,
        /// The mip level.
        mip: u32,
        /// The layer.
        layer: u32,
        /// One layout.
        first: ash::vk::ImageLayout,
        /// The other.
        second: ash::vk::ImageLayout,
    },
    /// `PassContext::rendering` in a pass that is not a graphics pass.
    #[error("pass '{pass}' is not a graphics pass: use commands()")]
    NotGraphics {
        /// The pass.
        pass: String,
    },
    /// `PassContext::commands` in a graphics pass.
    #[error("pass '{pass}' is a graphics pass: use rendering()")]
    NotCommands {
        /// The pass.
        pass: String,
    },
    /// A pass asked for a resource of another graph or of no running pass.
    #[error("pass '{pass}' asked for {what} of another graph, or one no running pass uses")]
    NotInFrame {
        /// The pass.
        pass: String,
        /// `an image` or `a buffer`.
        what: &'static str,
    },
    /// A pass's commands use a resource the pass did not declare (checked
    /// in debug builds).
    #[error("pass '{pass}' records commands on '{resource}', which it did not declare: declare the use (read, write_color, storage_read, copy_src, ...) so the graph places its barriers")]
    Undeclared {
        /// The pass.
        pass: String,
        /// The resource.
        resource: String,
    },
    /// A read-back the frame does not have.
    #[error("no such read-back image in this frame (mark it Output::Readback)")]
    NotReadBack,
    /// `rgba8` of an image of another format.
    #[error("image is {format:?}, not RGBA8: use image_bytes")]
    NotRgba8 {
        /// Its format.
        format: ash::vk::Format,
    },
    /// A barrier for a resource without memory (an internal inconsistency).
    #[error("barrier for '{resource}', which has no physical resource")]
    NoPhysical {
        /// The resource.
        resource: String,
    },
    /// A pass binds a name (for all its draws) that none of its draws'
    /// shaders declare.
    #[error(
        "pass '{pass}': '{name}' is bound for every draw of the pass, but no draw's shaders \
         declare it: check the name, or bind it on the draw that uses it"
    )]
    UnusedPassBinding {
        /// The pass.
        pass: String,
        /// The name bound.
        name: String,
    },
    /// A declared draw binds a name its shaders do not declare.
    #[error(
        "pass '{pass}': the draw or dispatch binds '{name}', which its shaders do not declare; they declare {}",
        if .declared.is_empty() { "nothing".to_string() } else { .declared.join(", ") }
    )]
    UnknownBinding {
        /// The pass.
        pass: String,
        /// The name bound.
        name: String,
        /// The names the shaders declare.
        declared: Vec<String>,
    },
    /// A declared draw binds a handle of another graph.
    #[error("pass '{pass}': '{name}' is bound to a handle of another graph")]
    ForeignBinding {
        /// The pass.
        pass: String,
        /// The binding.
        name: String,
    },
    /// A graphics pass with nothing to render to.
    #[error("graphics pass '{pass}' has no color or depth attachment")]
    NoAttachment {
        /// The pass.
        pass: String,
    },
    /// A presented graph that does not render into the frame.
    #[error("the graph presented does not import the frame (RenderGraph::import_swapchain)")]
    FrameNotImported,
}
