//! Why a pipeline's shaders do not fit each other, its attachments or the
//! device.

/// Why a pipeline's shaders do not fit each other, its attachments or the
/// device. Every variant names the pipeline, the shaders and the location
/// or binding, with both sides' types.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InterfaceError {
    /// A stage that declares more descriptors of a kind than the device
    /// binds to one stage (or more sets than it binds).
    #[error(
        "pipeline '{pipeline}': the {stage} stage declares {count} {kind}, and this device binds \
         at most {limit}: declare fewer (share samplers, merge textures into arrays or atlases) \
         or split the work over more passes"
    )]
    TooManyDescriptors {
        /// The pipeline.
        pipeline: String,
        /// The stage ("every" for the set count).
        stage: String,
        /// What is counted: "sampled images", "samplers", ...
        kind: String,
        /// How many it declares.
        count: u32,
        /// The device's limit.
        limit: u32,
    },
    /// A name given to be bound with a dynamic offset that is no uniform
    /// block of the pipeline's shaders.
    #[error(
        "pipeline '{pipeline}': '{name}' was asked to be a dynamic uniform buffer, but the \
         shaders {}: per-draw uniform data needs a `uniform` block of that name",
        match found { Some(k) => format!("declare it as a {k}"), None => "declare nothing of that name".to_string() }
    )]
    NotDynamic {
        /// The pipeline.
        pipeline: String,
        /// The name asked for.
        name: String,
        /// What the shaders declare under that name, if anything.
        found: Option<&'static str>,
    },
    /// A shader of another stage where one stage was expected.
    #[error("pipeline '{pipeline}': shader '{shader}' is a {found} shader, given as the {expected} shader")]
    WrongStage {
        /// The pipeline.
        pipeline: String,
        /// The shader.
        shader: String,
        /// Its stage.
        found: crate::stage::Stage,
        /// The stage it was given as.
        expected: crate::stage::Stage,
    },
    /// A compute shader that declares location inputs or outputs: compute
    /// has no stage before or after it to pass them (valid SPIR-V, but
    /// nothing reads or writes them).
    #[error(
        "pipeline '{pipeline}': compute shader '{shader}' declares the {direction} \
         Location[{location}]{}: compute shaders have none; write through a storage buffer or \
         image",
        .name.as_ref().map(|n| format!(" '{n}'")).unwrap_or_default()
    )]
    ComputeInterface {
        /// The pipeline.
        pipeline: String,
        /// The shader.
        shader: String,
        /// `input` or `output`.
        direction: &'static str,
        /// Its location.
        location: u32,
        /// Its name, if the module kept it.
        name: Option<String>,
    },
    /// An interface location past what the device has (valid SPIR-V: the
    /// limit is the device's).
    #[error(
        "pipeline '{pipeline}': the {what} {variable} of shader '{shader}' is at Location \
         {location}, past this device's {limit_name} ({limit}): use a lower location"
    )]
    LocationPastLimit {
        /// The pipeline.
        pipeline: String,
        /// The shader.
        shader: String,
        /// `vertex input`, `fragment output`, ...
        what: &'static str,
        /// The variable, as named in messages.
        variable: String,
        /// Its location.
        location: u32,
        /// The device's limit.
        limit: u32,
        /// The limit's Vulkan name.
        limit_name: &'static str,
    },
    /// A fragment input no vertex output writes.
    #[error(
        "pipeline '{pipeline}': Location[{location}] {input} of the fragment shader '{fragment}' \
         is not provided by the previous stage outputs (vertex shader '{vertex}' writes \
         locations {written:?})"
    )]
    MissingInput {
        /// The pipeline.
        pipeline: String,
        /// The location.
        location: u32,
        /// The input: its name and type.
        input: String,
        /// The fragment shader.
        fragment: String,
        /// The vertex shader.
        vertex: String,
        /// The locations the vertex shader writes.
        written: Vec<u32>,
    },
    /// A vertex output and a fragment input of different types.
    #[error(
        "pipeline '{pipeline}': Location[{location}]: the vertex shader '{vertex}' writes \
         {written_type} {written} but the fragment shader '{fragment}' reads {read_type} {read}"
    )]
    TypeMismatch {
        /// The pipeline.
        pipeline: String,
        /// The location.
        location: u32,
        /// The vertex shader.
        vertex: String,
        /// The output's type.
        written_type: String,
        /// The output: name and type.
        written: String,
        /// The fragment shader.
        fragment: String,
        /// The input's type.
        read_type: String,
        /// The input: name and type.
        read: String,
    },
    /// A fragment output without a color attachment.
    #[error(
        "pipeline '{pipeline}': the fragment shader '{shader}' writes output {output} at location \
         {location}, but the pipeline has {attachments} color attachment(s)"
    )]
    NoAttachment {
        /// The pipeline.
        pipeline: String,
        /// The fragment shader.
        shader: String,
        /// The output: name and type.
        output: String,
        /// Its location.
        location: u32,
        /// The attachments there are.
        attachments: usize,
    },
    /// A fragment output of another numeric kind than its attachment.
    #[error(
        "pipeline '{pipeline}': the fragment shader '{shader}' writes {ty} {output} to location \
         {location}, but color attachment {location} is {format:?}, which holds {holds}"
    )]
    AttachmentKind {
        /// The pipeline.
        pipeline: String,
        /// The fragment shader.
        shader: String,
        /// The output's type.
        ty: String,
        /// The output: name and type.
        output: String,
        /// Its location.
        location: u32,
        /// The attachment's format.
        format: ash::vk::Format,
        /// What that format holds.
        holds: &'static str,
    },
    /// One binding declared as two different things by two stages.
    #[error(
        "pipeline '{pipeline}': set {set} binding {binding} is a {first} in the {first_stage} \
         shader '{first_shader}' but a {second} in the {second_stage} shader '{second_shader}'"
    )]
    BindingConflict {
        /// The pipeline.
        pipeline: String,
        /// The set.
        set: u32,
        /// The binding.
        binding: u32,
        /// What the first stage declares (kind and count).
        first: String,
        /// That stage.
        first_stage: crate::stage::Stage,
        /// Its shader.
        first_shader: String,
        /// What the second stage declares.
        second: String,
        /// That stage.
        second_stage: crate::stage::Stage,
        /// Its shader.
        second_shader: String,
    },
    /// A compute shader's workgroup size (after specialization) that is 0
    /// in some dimension or past the device's limits.
    #[error(
        "pipeline '{pipeline}': shader '{shader}' has a workgroup size of {size:?}, but the \
         device ({device}) takes 1 to {max_size:?} in each dimension and at most \
         {max_invocations} invocations in all; set a smaller local_size (or its \
         specialization constant)"
    )]
    WorkgroupSize {
        /// The pipeline.
        pipeline: String,
        /// Its shader.
        shader: String,
        /// The workgroup size asked for.
        size: [u32; 3],
        /// The device's name.
        device: String,
        /// `maxComputeWorkGroupSize`.
        max_size: [u32; 3],
        /// `maxComputeWorkGroupInvocations`.
        max_invocations: u32,
    },
    /// More push-constant bytes than the device allows.
    #[error(
        "pipeline '{pipeline}': push constants take bytes {offset}..{end} but the device allows {limit}"
    )]
    PushConstantsTooLarge {
        /// The pipeline.
        pipeline: String,
        /// First byte.
        offset: u32,
        /// One past the last byte.
        end: u32,
        /// `maxPushConstantsSize`.
        limit: u32,
    },
    /// A ray-tracing pipeline asked to nest traces deeper than the device
    /// allows (or not at all: depth 0).
    #[error(
        "ray-tracing pipeline '{pipeline}': a recursion depth of {depth} was asked for, and the \
         device ({device}) takes 1 to {limit}: trace secondary rays from the ray-generation \
         shader in a loop instead of from hit shaders"
    )]
    RecursionDepth {
        /// The pipeline.
        pipeline: String,
        /// The depth asked for.
        depth: u32,
        /// The device's name.
        device: String,
        /// `maxRayRecursionDepth`.
        limit: u32,
    },
    /// A trace of more rays than the device launches at once.
    #[error(
        "ray-tracing pipeline '{pipeline}': a trace of {size:?} rays is past the device's \
         ({device}) limits ({max_size:?} in each dimension, {max_invocations} in all): split \
         it into several traces"
    )]
    TraceSize {
        /// The pipeline.
        pipeline: String,
        /// The trace's width, height and depth.
        size: [u32; 3],
        /// The device's name.
        device: String,
        /// The most rays in each dimension (`maxComputeWorkGroupCount` ×
        /// `maxComputeWorkGroupSize`).
        max_size: [u64; 3],
        /// `maxRayDispatchInvocationCount`.
        max_invocations: u32,
    },
}
