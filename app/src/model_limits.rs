//! The model loader's resource limits as command-line options, for every
//! program that opens glTF files.

use lanterna_scene::gltf_model::LoadOptions;

/// --max-file-bytes, --max-image-bytes, --max-instances,
/// --max-vertices, --max-triangles: raise (or lower) the loader's
/// limits (LoadOptions); each defaults to the documented constant.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct ModelLimitArgs {
    /// The most bytes the model file and each file it names may hold
    /// (default 1 GiB).
    #[arg(long, value_name = "BYTES")]
    pub max_file_bytes: Option<u64>,
    /// The most bytes the model's used images may decode to together, at 8
    /// bytes a texel (default 1 GiB).
    #[arg(long, value_name = "BYTES")]
    pub max_image_bytes: Option<u64>,
    /// The most mesh primitives the scene may place (default 1,048,576).
    #[arg(long, value_name = "N")]
    pub max_instances: Option<u64>,
    /// The most vertices the scene may build, over all instances (default
    /// 33,554,432).
    #[arg(long, value_name = "N")]
    pub max_vertices: Option<u64>,
    /// The most triangles the scene may hold, over all instances; lines
    /// and points count one each (default 16,777,216).
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<u64>,
}

impl ModelLimitArgs {
    /// `options` with these limits.
    pub fn apply(self, options: LoadOptions) -> LoadOptions {
        LoadOptions {
            max_file_bytes: self.max_file_bytes,
            max_image_bytes: self.max_image_bytes,
            max_instances: self.max_instances,
            max_vertices: self.max_vertices,
            max_triangles: self.max_triangles,
            ..options
        }
    }
}
