//! What a load takes besides the file: the scene, pose and variant to draw,
//! whether URIs may leave the model's folder, and the limits on files,
//! images and the scene's size.

/// Which parts of a file to load.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// The scene to draw; `None`: the file's `scene`, else its first.
    pub scene: Option<usize>,
    /// Pose the model at this time (seconds; every animation plays from
    /// 0, clamped to its keys); `None`: the rest pose (skins still bind).
    pub time: Option<f32>,
    /// Draw the KHR_materials_variants variant of this name (each
    /// primitive with its mapping for it, else its own material); `None`:
    /// the default materials. A name the file does not have is an error
    /// that lists the ones it has.
    pub variant: Option<String>,
    /// Let buffer and image URIs name files outside the model's folder
    /// (absolute paths, `file://`, `..` that climbs out). Off: such a URI
    /// is refused with its name, so a model cannot make a viewer read
    /// other files on the machine.
    pub allow_outside_uris: bool,
    /// The most bytes the model file and each file it names may hold;
    /// `None`: [`MODEL_FILE_LIMIT`].
    pub max_file_bytes: Option<u64>,
    /// The most bytes the model's images may decode to together (each
    /// counted at 8 bytes a texel); `None`: [`IMAGE_BYTES_LIMIT`](super::IMAGE_BYTES_LIMIT). No
    /// image may be wider or taller than [`MAX_IMAGE_SIDE`](super::MAX_IMAGE_SIDE) either.
    pub max_image_bytes: Option<u64>,
    /// The most mesh primitives the scene may place (each node's mesh
    /// counts its primitives); `None`: [`INSTANCE_LIMIT`](super::INSTANCE_LIMIT).
    pub max_instances: Option<u64>,
    /// The most vertices the scene may build, summed over its instances
    /// (node transforms are baked in, so every instance is a copy);
    /// `None`: [`VERTEX_LIMIT`](super::VERTEX_LIMIT).
    pub max_vertices: Option<u64>,
    /// The most triangles the scene may hold, summed over its instances
    /// (lines and points count one each); `None`: [`TRIANGLE_LIMIT`](super::TRIANGLE_LIMIT).
    pub max_triangles: Option<u64>,
}

/// The most bytes a glTF, `.glb` or a buffer or image file it names may
/// hold unless [`LoadOptions::max_file_bytes`] says otherwise: 1 GiB.
pub const MODEL_FILE_LIMIT: u64 = lanterna::files::DEFAULT_FILE_LIMIT;

impl LoadOptions {
    pub(crate) fn file_limit(&self) -> u64 {
        self.max_file_bytes.unwrap_or(MODEL_FILE_LIMIT)
    }
}
