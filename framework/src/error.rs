//! The one error type of the `lanterna` crate.

use ash::vk;

/// Everything that can go wrong in `lanterna`, with the context a person needs
/// to act on it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan loader (`libvulkan.so.1`) could not be loaded.
    #[error(
        "could not load the Vulkan loader from {path}: {reason}. \
         Install it with `apt-get install libvulkan1` (Debian/Ubuntu), \
         or point LANTERNA_VULKAN_LIBRARY at a libvulkan.so.1"
    )]
    LoaderMissing {
        /// The library that was tried.
        path: String,
        /// What the dynamic loader said.
        reason: String,
    },

    /// The loader works but offers no Vulkan 1.3 instance.
    #[error(
        "the Vulkan loader supports only Vulkan {found}, Lanterna needs 1.3; \
         update libvulkan1"
    )]
    InstanceVersionTooOld {
        /// The version the loader reported, as `major.minor.patch`.
        found: String,
    },

    /// A layer that was asked for is not installed.
    #[error(
        "the Vulkan layer {layer} is not installed: install `{package}` \
         (apt-get install {package}), or set LANTERNA_VALIDATION=0"
    )]
    LayerMissing {
        /// The layer name.
        layer: String,
        /// The Debian package that provides it.
        package: &'static str,
    },

    /// No physical device fits Lanterna's needs.
    #[error(
        "no usable Vulkan device: {details}. Install a Vulkan driver: \
         `apt-get install mesa-vulkan-drivers` gives lavapipe, a CPU device \
         that always works"
    )]
    NoDevice {
        /// Every device that was seen and why it was passed over, or that
        /// none was seen at all.
        details: String,
    },

    /// A Vulkan call failed.
    #[error("{call} failed: {result:?}")]
    Vulkan {
        /// The Vulkan function that failed.
        call: &'static str,
        /// Its result code.
        result: vk::Result,
    },

    /// The memory allocator refused an allocation.
    #[error("could not allocate {size} bytes for '{name}': {source}")]
    Allocation {
        /// The name given to the allocation.
        name: String,
        /// The size asked for, in bytes.
        size: u64,
        /// What gpu-allocator said.
        #[source]
        source: gpu_allocator::AllocationError,
    },

    /// Strict mode: the validation layer reported an error while this
    /// submission was recorded or submitted. The work was submitted (and
    /// its resources are kept until it ends); what it computed is not to be
    /// trusted.
    #[error(
        "the validation layer reported {count} error(s) during {during}; the first: {vuid}: \
         {message}"
    )]
    Validation {
        /// What was being submitted (`Context::submit`, `graph frame`, ...).
        during: String,
        /// The first error's message id, usually a VUID.
        vuid: String,
        /// The first error's text.
        message: String,
        /// How many errors arrived.
        count: u64,
    },

    /// An input file that is not a regular file, too large, or unreadable.
    #[error(transparent)]
    File(Box<crate::files::FileError>),

    /// GLSL that did not compile (see [`ShaderModule::from_glsl`](crate::ShaderModule::from_glsl)):
    /// the file, line and column, and naga's message.
    #[error(transparent)]
    Compile(Box<lanterna_glsl::CompileError>),

    /// A value passed to the library is not valid.
    #[error("invalid {what}: {why}")]
    InvalidInput {
        /// What was invalid (a buffer size, an image extent, a SPIR-V module).
        what: String,
        /// Why, and what would be valid.
        why: String,
    },

    /// A SPIR-V module could not be reflected.
    #[error(transparent)]
    Reflect(Box<ReflectError>),

    /// The vertex shader's inputs and the vertex types do not fit.
    #[error(transparent)]
    VertexLayout(Box<VertexLayoutError>),

    /// Two shader stages, or a shader and its attachments, disagree.
    #[error(transparent)]
    Interface(Box<InterfaceError>),

    /// A render graph could not be declared, compiled or executed.
    #[error("render graph: {0}")]
    Graph(Box<GraphError>),

    /// A pass of a frame failed: the error keeps its kind, with the pass
    /// named.
    #[error("pass '{pass}': {source}")]
    InPass {
        /// The pass.
        pass: String,
        /// What failed in it.
        #[source]
        source: Box<Error>,
    },

    /// The device was lost (a driver reset, a hang, a removed GPU): nothing
    /// made from its context works any more.
    #[error(
        "the Vulkan device was lost during {call}: drop everything made from \
         the context (it tears down cleanly) and create a new one"
    )]
    DeviceLost {
        /// The call that reported it.
        call: &'static str,
    },

    /// Device memory ran out.
    #[error(
        "out of device memory: {size} bytes asked for '{what}', about {available} bytes \
         left in the largest heap that fits"
    )]
    OutOfMemory {
        /// What the memory was for.
        what: String,
        /// Bytes asked for.
        size: u64,
        /// Bytes the heap still had (its size less what this context holds).
        available: u64,
    },

    /// The window's surface is gone (the window was closed or its display
    /// went away): make a new surface and swapchain, or stop presenting.
    #[error("the window's surface was lost (the window closed, or its display went away)")]
    SurfaceLost,

    /// A window surface or swapchain cannot be made or used.
    #[error("presenting to a window: {reason}")]
    Presentation {
        /// What is missing or failed, and what to do about it.
        reason: String,
    },

    /// Specialization values that do not fit the pipeline's shaders.
    #[error(transparent)]
    Specialize(Box<SpecializeError>),

    /// A data size does not match what it is written into or read from.
    #[error("{what}: {given} bytes given, {expected} bytes expected")]
    SizeMismatch {
        /// What was written or read.
        what: String,
        /// Bytes given.
        given: u64,
        /// Bytes the destination holds.
        expected: u64,
    },
}

impl From<ReflectError> for Error {
    fn from(e: ReflectError) -> Self {
        Error::Reflect(Box::new(e))
    }
}

impl From<VertexLayoutError> for Error {
    fn from(e: VertexLayoutError) -> Self {
        Error::VertexLayout(Box::new(e))
    }
}

impl From<InterfaceError> for Error {
    fn from(e: InterfaceError) -> Self {
        Error::Interface(Box::new(e))
    }
}

impl From<Box<InterfaceError>> for Error {
    fn from(e: Box<InterfaceError>) -> Self {
        Error::Interface(e)
    }
}

impl From<GraphError> for Error {
    fn from(e: GraphError) -> Self {
        Error::Graph(Box::new(e))
    }
}

impl Error {
    /// The reflection error inside, through any [`Error::InPass`].
    pub fn reflect_error(&self) -> Option<&ReflectError> {
        match self.root() {
            Error::Reflect(e) => Some(e),
            _ => None,
        }
    }

    /// The vertex-layout error inside, through any [`Error::InPass`].
    pub fn vertex_layout_error(&self) -> Option<&VertexLayoutError> {
        match self.root() {
            Error::VertexLayout(e) => Some(e),
            _ => None,
        }
    }

    /// The interface error inside, through any [`Error::InPass`].
    pub fn interface_error(&self) -> Option<&InterfaceError> {
        match self.root() {
            Error::Interface(e) => Some(e),
            _ => None,
        }
    }

    /// The graph error inside, through any [`Error::InPass`].
    pub fn graph_error(&self) -> Option<&GraphError> {
        match self {
            Error::Graph(g) => Some(g),
            Error::InPass { source, .. } => source.graph_error(),
            _ => None,
        }
    }

    /// This error without the passes it happened in.
    pub fn root(&self) -> &Error {
        match self {
            Error::InPass { source, .. } => source.root(),
            e => e,
        }
    }
}

impl From<Box<SpecializeError>> for Error {
    fn from(e: Box<SpecializeError>) -> Self {
        Error::Specialize(e)
    }
}

/// `Result` with [`enum@Error`] as its error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Turns a `vk::Result` error into [`Error::Vulkan`] naming the call.
pub(crate) trait VkContext<T> {
    /// Attaches the name of the Vulkan function that produced this result.
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost { call },
            result => Error::Vulkan { call, result },
        })
    }
}

/// Why a specialization does not fit a pipeline's shaders.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecializeError {
    /// No shader of the pipeline has a constant of this name.
    #[error(
        "pipeline '{pipeline}': no specialization constant named '{name}' in its shaders; \
         they declare {}", list(.known)
    )]
    UnknownName {
        /// The pipeline.
        pipeline: String,
        /// The name asked for.
        name: String,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// No shader of the pipeline has a constant with this `constant_id`.
    #[error(
        "pipeline '{pipeline}': no specialization constant has constant_id {id}; \
         its shaders declare {}", list(.known)
    )]
    UnknownId {
        /// The pipeline.
        pipeline: String,
        /// The id asked for.
        id: u32,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// The value's type is not the constant's.
    #[error(
        "pipeline '{pipeline}': specialization constant {constant} of shader '{shader}' is a \
         {expected}, but the value given is a {given} ({value}); pass a {expected}"
    )]
    WrongType {
        /// The pipeline.
        pipeline: String,
        /// The shader that declares the constant.
        shader: String,
        /// The constant, as `NAME (id N)`.
        constant: String,
        /// Its declared type.
        expected: String,
        /// The value's type.
        given: String,
        /// The value.
        value: String,
    },
}

fn list(known: &[String]) -> String {
    if known.is_empty() {
        "none".to_string()
    } else {
        known.join(", ")
    }
}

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

/// Why a pipeline's shaders do not fit each other, its attachments or the
/// device. Every variant names the pipeline, the shaders and the location
/// or binding, with both sides' types.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InterfaceError {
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
        found: crate::reflect::Stage,
        /// The stage it was given as.
        expected: crate::reflect::Stage,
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
        first_stage: crate::reflect::Stage,
        /// Its shader.
        first_shader: String,
        /// What the second stage declares.
        second: String,
        /// That stage.
        second_stage: crate::reflect::Stage,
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
}

/// Why a vertex shader's inputs and the Rust vertex types do not fit. Every
/// variant names the shader, the input (name, location, type) and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VertexLayoutError {
    /// A vertex format the device cannot fetch (3-component 8- and 16-bit
    /// formats are often missing on desktop GPUs).
    #[error(
        "pipeline '{pipeline}': the device ({device}) cannot fetch vertex attributes of format \
         {format:?} (location {location}); pad the field to 4 components (a [u8; 4] instead of \
         a [u8; 3]) or use 32-bit floats"
    )]
    FormatUnsupported {
        /// The pipeline.
        pipeline: String,
        /// The device's name.
        device: String,
        /// The attribute's location.
        location: u32,
        /// Its format.
        format: ash::vk::Format,
    },
    /// An input of a type vertex input cannot carry (a struct, a bool).
    #[error("vertex input of shader '{shader}': {input} cannot be a vertex attribute")]
    NotAnAttribute {
        /// The vertex shader.
        shader: String,
        /// The input: name, location, type.
        input: String,
    },
    /// Two bindings with one number.
    #[error("vertex input of shader '{shader}': binding {binding} is given twice")]
    BindingTwice {
        /// The vertex shader.
        shader: String,
        /// The binding number.
        binding: u32,
    },
    /// A field that ends past its binding's stride.
    #[error(
        "vertex input of shader '{shader}': field '{field}' of {vertex_type} ends at byte {end}, \
         past the stride {stride}"
    )]
    PastStride {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its Rust type.
        vertex_type: String,
        /// Its end, in bytes.
        end: u32,
        /// The stride.
        stride: u32,
    },
    /// An input no field provides.
    #[error(
        "vertex input of shader '{shader}': vertex shader {input} is provided by no field of {}; \
         add a field with its name, mark one #[vertex(location = {location})], or feed it from \
         another binding (per-instance data: Mesh::with_instances)",
        if .types.is_empty() { "the (empty) bindings".to_string() } else { .types.join(", ") }
    )]
    NoField {
        /// The vertex shader.
        shader: String,
        /// The input: name, location, type.
        input: String,
        /// Its location.
        location: u32,
        /// The vertex types given.
        types: Vec<String>,
    },
    /// A field of a type without a vertex format.
    #[error("vertex input of shader '{shader}': field '{field}' ({ty}) has no vertex format")]
    NoFormat {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its GLSL type.
        ty: String,
    },
    /// A field that cannot feed its input.
    #[error(
        "vertex input of shader '{shader}': field '{field}' of {vertex_type} ({field_type}) does \
         not fit vertex shader {input}: {misfit}"
    )]
    Misfit {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its Rust type.
        vertex_type: String,
        /// The field's GLSL type.
        field_type: String,
        /// The input: name, location, type.
        input: String,
        /// How they differ.
        misfit: Misfit,
    },
}

/// How a vertex field differs from the input it would feed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Misfit {
    /// Floating point against integer, signed against unsigned.
    #[error("{field} against {input}")]
    Kind {
        /// The field's numeric kind.
        field: &'static str,
        /// The input's.
        input: &'static str,
    },
    /// 32-bit against 64-bit components.
    #[error("{field}-bit components against {input}-bit")]
    Bits {
        /// The field's component width.
        field: u32,
        /// The input's.
        input: u32,
    },
    /// An array input (fed one field per element).
    #[error("arrays are fed by one field per element")]
    Array,
    /// An 8- or 16-bit integer field against a float input.
    #[error(
        "a {bits}-bit integer field feeds a float input only normalized: mark the field \
         #[vertex(normalized)] (0..max maps to 0.0..1.0), or declare the input uint / int"
    )]
    NotNormalized {
        /// The field's component width.
        bits: u32,
    },
    /// A matrix of another column count.
    #[error("{field} column(s) against {input}")]
    Columns {
        /// The field's columns.
        field: u32,
        /// The input's.
        input: u32,
    },
    /// Fewer components than the input has.
    #[error("too few components, {field} against {input}")]
    Components {
        /// The field's components.
        field: u32,
        /// The input's.
        input: u32,
    },
}

/// Why a SPIR-V module was refused before any driver saw it. Every variant
/// names the module (its file, usually).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReflectError {
    /// Not a SPIR-V 1.0–1.6 module: the byte count, magic number, version,
    /// id bound or reserved word.
    #[error("SPIR-V module '{module}': {reason}")]
    NotSpirv {
        /// The module.
        module: String,
        /// What is wrong with its header.
        reason: String,
    },
    /// An instruction that cannot be walked (a zero or too long word count,
    /// an unknown opcode) or access chains based on themselves.
    #[error("SPIR-V module '{module}': {reason}")]
    Malformed {
        /// The module.
        module: String,
        /// The word the instruction starts at (0 for a loop of chains).
        word: usize,
        /// What is wrong.
        reason: String,
    },
    /// No entry point.
    #[error("SPIR-V module '{module}': the module has no OpEntryPoint")]
    NoEntryPoint {
        /// The module.
        module: String,
    },
    /// An instruction uses an id that nothing in the module defines (a
    /// module cut short, or a broken compiler or tool).
    #[error(
        "SPIR-V module '{module}': {instruction} at word {word} uses %{id}, which the module \
         never defines (truncated? spirv-val reports this as a forward reference to an \
         undefined id)"
    )]
    UndefinedId {
        /// The module.
        module: String,
        /// The first undefined id used.
        id: u32,
        /// The instruction using it (`OpFunctionCall`, ...).
        instruction: String,
        /// Where that instruction starts.
        word: usize,
    },
    /// An instruction breaks a rule spirv-val enforces and reflection or
    /// drivers rely on: an id at or above the header's bound or defined
    /// twice, a type used before it is declared (a struct containing
    /// itself), types nested deeper than
    /// [`MAX_TYPE_DEPTH`](crate::reflect::MAX_TYPE_DEPTH), a vector or
    /// matrix of a size SPIR-V has no such type for, a zero stride.
    #[error(
        "SPIR-V module '{module}': {instruction} at word {word}: {reason} (spirv-val refuses \
         this module; rebuild it with a conforming compiler)"
    )]
    Invalid {
        /// The module.
        module: String,
        /// The instruction breaking the rule (`OpTypeStruct`, ...).
        instruction: String,
        /// Where that instruction starts.
        word: usize,
        /// The rule broken, in words.
        reason: String,
    },
    /// An entry point's interface breaks a rule spirv-val enforces:
    /// vertex or fragment variables sharing a location component, or block
    /// members that overlap.
    #[error(
        "SPIR-V module '{module}', entry point '{entry_point}': {reason} (spirv-val refuses \
         this module; rebuild it with a conforming compiler)"
    )]
    Interface {
        /// The module.
        module: String,
        /// The entry point.
        entry_point: String,
        /// The rule broken, in words.
        reason: String,
    },
    /// A function without its `OpFunctionEnd`.
    #[error(
        "SPIR-V module '{module}': function %{function} has no OpFunctionEnd (the module is \
         truncated)"
    )]
    UnendedFunction {
        /// The module.
        module: String,
        /// The function's id.
        function: u32,
    },
    /// An entry point naming an id that is not a function.
    #[error(
        "SPIR-V module '{module}': entry point '{entry_point}' names %{id}, which is not an \
         OpFunction"
    )]
    EntryPointNotFunction {
        /// The module.
        module: String,
        /// The entry point's name.
        entry_point: String,
        /// The id it names.
        id: u32,
    },
    /// The reflector refused what it read.
    #[error("SPIR-V module '{module}': {reason}")]
    Unsupported {
        /// The module.
        module: String,
        /// The reflector's reason.
        reason: String,
    },
    /// The reflector panicked on it (caught).
    #[error("SPIR-V module '{module}': the reflector could not make sense of it ({what})")]
    ReflectorPanicked {
        /// The module.
        module: String,
        /// The panic's message.
        what: String,
    },
}

impl ReflectError {
    /// The module refused (as named to reflection).
    pub fn module(&self) -> &str {
        match self {
            ReflectError::NotSpirv { module, .. }
            | ReflectError::Malformed { module, .. }
            | ReflectError::NoEntryPoint { module }
            | ReflectError::UndefinedId { module, .. }
            | ReflectError::Invalid { module, .. }
            | ReflectError::Interface { module, .. }
            | ReflectError::UnendedFunction { module, .. }
            | ReflectError::EntryPointNotFunction { module, .. }
            | ReflectError::Unsupported { module, .. }
            | ReflectError::ReflectorPanicked { module, .. } => module,
        }
    }
}

impl From<lanterna_glsl::CompileError> for Error {
    fn from(e: lanterna_glsl::CompileError) -> Self {
        Error::Compile(Box::new(e))
    }
}

impl From<crate::files::FileError> for Error {
    fn from(e: crate::files::FileError) -> Self {
        Error::File(Box::new(e))
    }
}
