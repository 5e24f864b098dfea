//! The glTF 2.0 specification's "must" rules that the gltf crate (1.4)
//! does not check before it walks or reads (breaking them made it loop
//! forever, walk a node 2^depth times or panic in its readers), checked
//! on the JSON before anything else: the node hierarchy, animation
//! targets, and the types of the accessors each attribute, index list and
//! animation sampler reads, with their buffer views' strides.

use std::path::Path;

use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

use super::GltfError;

/// Every rule below, in order; `limit` bounds the bytes an accessor may
/// decode to.
pub(super) fn check(path: &Path, root: &gltf::json::Root, limit: u64) -> Result<(), GltfError> {
    check_forest(path, root)?;
    check_animation_targets(path, root)?;
    check_accessor_ranges(path, root, limit)?;
    check_accessor_kinds(path, root)?;
    super::number_rules::check_numbers(path, root)?;
    super::spec_rules::check(path, root)
}

/// Every accessor's elements lie inside its buffer view (offset, stride,
/// count), its view inside its buffer, and an accessor without a view
/// (zeros, perhaps with sparse values) decodes to at most `limit` bytes:
/// a count of 2e9 in a file of 1 KB would otherwise allocate until the
/// process aborts. Sparse counts stay within the accessor's.
fn check_accessor_ranges(
    path: &Path,
    root: &gltf::json::Root,
    limit: u64,
) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    for (v, view) in root.buffer_views.iter().enumerate() {
        let Some(buffer) = root.buffers.get(view.buffer.value()) else {
            return Err(fail(format!(
                "bufferViews[{v}] uses buffer {}, but the file has {}",
                view.buffer.value(),
                root.buffers.len()
            )));
        };
        let end = view
            .byte_offset
            .map_or(0, |o| o.0)
            .saturating_add(view.byte_length.0);
        if end > buffer.byte_length.0 {
            return Err(fail(format!(
                "bufferViews[{v}] ends at byte {end}, past the {} bytes of buffers[{}]",
                buffer.byte_length.0,
                view.buffer.value()
            )));
        }
    }
    for (a, accessor) in root.accessors.iter().enumerate() {
        let (Checked::Valid(ty), Checked::Valid(component)) =
            (&accessor.type_, &accessor.component_type)
        else {
            continue; // the gltf crate's validation names it
        };
        let element = (component.0.size() * ty.multiplicity()) as u64;
        let count = accessor.count.0;
        // The spec's minimum; the gltf crate's reader underflows on 0.
        if count == 0 {
            return Err(fail(format!(
                "accessors[{a}].count is 0: an accessor holds at least one element"
            )));
        }
        if accessor.sparse.as_ref().is_some_and(|s| s.count.0 == 0) {
            return Err(fail(format!(
                "accessors[{a}].sparse.count is 0: a sparse accessor replaces at least one element"
            )));
        }
        let decoded = count.saturating_mul(element);
        if decoded > limit {
            return Err(fail(format!(
                "accessors[{a}] holds {count} elements of {element} bytes, {decoded} bytes, more \
                 than the limit of {limit} bytes"
            )));
        }
        if let Some(view_index) = &accessor.buffer_view {
            let Some(view) = root.buffer_views.get(view_index.value()) else {
                return Err(fail(format!(
                    "accessors[{a}] uses buffer view {}, but the file has {}",
                    view_index.value(),
                    root.buffer_views.len()
                )));
            };
            let stride = view.byte_stride.map_or(element, |s| s.0 as u64);
            let offset = accessor.byte_offset.map_or(0, |o| o.0);
            let need = offset
                .saturating_add((count - 1).saturating_mul(stride))
                .saturating_add(element);
            if need > view.byte_length.0 {
                return Err(fail(format!(
                    "accessors[{a}] needs {need} bytes of bufferViews[{}] ({count} elements of \
                     {element} bytes, stride {stride}, from byte {offset}), which holds {}",
                    view_index.value(),
                    view.byte_length.0
                )));
            }
        }
        if let Some(sparse) = &accessor.sparse {
            if sparse.count.0 > count {
                return Err(fail(format!(
                    "accessors[{a}].sparse.count is {}, more than the accessor's {count} elements",
                    sparse.count.0
                )));
            }
        }
    }
    Ok(())
}

/// The glTF 2.0 rule for nodes: the hierarchy is a set of disjoint strict
/// trees (every child index in range, no node its own child, at most one
/// parent each, no cycle), and a scene lists only root nodes. Checked
/// before anything walks it: a cycle would walk forever, a node listed
/// twice at every level would be visited 2^depth times, and a node with
/// two parents would be drawn twice.
pub(super) fn check_forest(path: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    let n = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for (i, node) in root.nodes.iter().enumerate() {
        for (k, c) in node.children.iter().flatten().enumerate() {
            let c = c.value();
            if c >= n {
                return Err(fail(format!(
                    "nodes[{i}].children[{k}] is node {c}, but the file has {n} nodes"
                )));
            }
            if c == i {
                return Err(fail(format!("nodes[{i}].children[{k}] is node {i} itself")));
            }
            if let Some(p) = parent[c] {
                return Err(fail(format!(
                    "node {c} is a child of nodes[{p}] and of nodes[{i}]: glTF nodes form \
                     trees, each node with at most one parent"
                )));
            }
            parent[c] = Some(i);
        }
    }
    // One parent each: a cycle is a walk up that comes back to itself.
    // Each node is walked over once (a walk stops at a node an earlier walk
    // finished), so a chain of N nodes is checked in O(N), not O(N²).
    const UNSEEN: u8 = 0;
    const ON_PATH: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![UNSEEN; n];
    let mut path = Vec::new();
    for start in 0..n {
        let mut at = start;
        while state[at] == UNSEEN {
            state[at] = ON_PATH;
            path.push(at);
            match parent[at] {
                Some(p) => at = p,
                None => break,
            }
        }
        if state[at] == ON_PATH && parent[at].is_some() {
            return Err(fail(format!(
                "node {at} is its own ancestor (its parents' children lead back to it): \
                 glTF nodes form trees, without cycles"
            )));
        }
        for &k in &path {
            state[k] = DONE;
        }
        path.clear();
    }
    for (s, scene) in root.scenes.iter().enumerate() {
        for (k, node) in scene.nodes.iter().enumerate() {
            let i = node.value();
            if i >= n {
                return Err(fail(format!(
                    "scenes[{s}].nodes[{k}] is node {i}, but the file has {n} nodes"
                )));
            }
            if let Some(p) = parent[i] {
                return Err(fail(format!(
                    "scenes[{s}].nodes[{k}] is node {i}, a child of nodes[{p}]: a scene lists \
                     root nodes only"
                )));
            }
        }
    }
    for (k, skin) in root.skins.iter().enumerate() {
        for (j, joint) in skin.joints.iter().enumerate() {
            if joint.value() >= n {
                return Err(fail(format!(
                    "skins[{k}].joints[{j}] is node {}, but the file has {n} nodes",
                    joint.value()
                )));
            }
        }
    }
    Ok(())
}

/// Every animation channel targets a node that exists, through a sampler
/// of its animation, along a path glTF defines.
pub(super) fn check_animation_targets(
    path: &Path,
    root: &gltf::json::Root,
) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let at = format!("animations[{a}].channels[{c}]");
            let node = channel.target.node.value();
            if node >= root.nodes.len() {
                return Err(fail(format!(
                    "{at} targets node {node}, but the file has {} nodes",
                    root.nodes.len()
                )));
            }
            let sampler = channel.sampler.value();
            if sampler >= animation.samplers.len() {
                return Err(fail(format!(
                    "{at} uses sampler {sampler}, but the animation has {}",
                    animation.samplers.len()
                )));
            }
            if matches!(
                channel.target.path,
                gltf::json::validation::Checked::Invalid
            ) {
                return Err(fail(format!(
                    "{at}.target.path is none of translation, rotation, scale and weights"
                )));
            }
        }
    }
    Ok(())
}

/// What an accessor may be, by what reads it: its types, its component
/// types, and whether integer components must be normalized.
struct Kind {
    what: &'static str,
    types: &'static [Type],
    components: &'static [(ComponentType, Norm)],
}

/// Whether an integer component type must be normalized.
#[derive(Clone, Copy, PartialEq)]
enum Norm {
    Yes,
    No,
    Either,
}

use ComponentType as C;

const FLOAT: &[(ComponentType, Norm)] = &[(C::F32, Norm::Either)];
const FLOAT_OR_UNORM: &[(ComponentType, Norm)] = &[
    (C::F32, Norm::Either),
    (C::U8, Norm::Yes),
    (C::U16, Norm::Yes),
];
const FLOAT_OR_NORM: &[(ComponentType, Norm)] = &[
    (C::F32, Norm::Either),
    (C::I8, Norm::Yes),
    (C::U8, Norm::Yes),
    (C::I16, Norm::Yes),
    (C::U16, Norm::Yes),
];
/// KHR_mesh_quantization's: any 8- or 16-bit integer, normalized or not.
const QUANTIZED: &[(ComponentType, Norm)] = &[
    (C::F32, Norm::Either),
    (C::I8, Norm::Either),
    (C::U8, Norm::Either),
    (C::I16, Norm::Either),
    (C::U16, Norm::Either),
];

/// The kind an attribute semantic reads (glTF 2.0 "Meshes", and
/// KHR_mesh_quantization where the file uses it); `None`: an application
/// attribute (`_NAME`) or one Lanterna does not read.
fn attribute_kind(semantic: &str, quantized: bool) -> Option<Kind> {
    let q = |core: &'static [(ComponentType, Norm)]| if quantized { QUANTIZED } else { core };
    let (what, types, components): (&str, &'static [Type], _) = match semantic {
        "POSITION" => ("POSITION", &[Type::Vec3], q(FLOAT)),
        "NORMAL" => ("NORMAL", &[Type::Vec3], q(FLOAT)),
        "TANGENT" => ("TANGENT", &[Type::Vec4], q(FLOAT)),
        s if s.starts_with("TEXCOORD_") => ("TEXCOORD_n", &[Type::Vec2], q(FLOAT_OR_UNORM)),
        s if s.starts_with("COLOR_") => ("COLOR_n", &[Type::Vec3, Type::Vec4], FLOAT_OR_UNORM),
        s if s.starts_with("JOINTS_") => (
            "JOINTS_n",
            &[Type::Vec4],
            &[(C::U8, Norm::No), (C::U16, Norm::No)][..],
        ),
        s if s.starts_with("WEIGHTS_") => ("WEIGHTS_n", &[Type::Vec4], FLOAT_OR_UNORM),
        _ => return None,
    };
    Some(Kind {
        what,
        types,
        components,
    })
}

/// Every accessor a primitive's attributes and indices, and an
/// animation's samplers, read is of the kind the spec allows for it, and
/// a buffer view's stride holds the elements read through it.
fn check_accessor_kinds(path: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
    let quantized = root
        .extensions_used
        .iter()
        .any(|e| e == "KHR_mesh_quantization");
    let mut uses: Vec<(usize, String, Kind)> = Vec::new();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &prim.attributes {
                let Checked::Valid(semantic) = semantic else {
                    continue;
                };
                let name = semantic.to_string();
                if let Some(kind) = attribute_kind(&name, quantized) {
                    let at = format!("meshes[{m}].primitives[{p}].attributes.{name}");
                    uses.push((accessor.value(), at, kind));
                }
            }
            if let Some(indices) = &prim.indices {
                uses.push((
                    indices.value(),
                    format!("meshes[{m}].primitives[{p}].indices"),
                    Kind {
                        what: "indices",
                        types: &[Type::Scalar],
                        components: &[(C::U8, Norm::No), (C::U16, Norm::No), (C::U32, Norm::No)],
                    },
                ));
            }
        }
    }
    for (a, animation) in root.animations.iter().enumerate() {
        for (s, sampler) in animation.samplers.iter().enumerate() {
            uses.push((
                sampler.input.value(),
                format!("animations[{a}].samplers[{s}].input"),
                Kind {
                    what: "key times",
                    types: &[Type::Scalar],
                    components: FLOAT,
                },
            ));
        }
        for channel in &animation.channels {
            let Some(sampler) = animation.samplers.get(channel.sampler.value()) else {
                continue; // refused by check_animation_targets
            };
            use gltf::json::animation::Property;
            let kind = match channel.target.path {
                Checked::Valid(Property::Translation) => ("translations", &[Type::Vec3][..], FLOAT),
                Checked::Valid(Property::Scale) => ("scales", &[Type::Vec3][..], FLOAT),
                Checked::Valid(Property::Rotation) => {
                    ("rotations", &[Type::Vec4][..], FLOAT_OR_NORM)
                }
                Checked::Valid(Property::MorphTargetWeights) => {
                    ("morph weights", &[Type::Scalar][..], FLOAT_OR_NORM)
                }
                Checked::Invalid => continue,
            };
            uses.push((
                sampler.output.value(),
                format!(
                    "animations[{a}].samplers[{}].output",
                    channel.sampler.value()
                ),
                Kind {
                    what: kind.0,
                    types: kind.1,
                    components: kind.2,
                },
            ));
        }
    }
    for (k, skin) in root.skins.iter().enumerate() {
        if let Some(inverse) = &skin.inverse_bind_matrices {
            uses.push((
                inverse.value(),
                format!("skins[{k}].inverseBindMatrices"),
                Kind {
                    what: "inverse bind matrices",
                    types: &[Type::Mat4],
                    components: FLOAT,
                },
            ));
        }
    }
    for (index, at, kind) in uses {
        let Some(accessor) = root.accessors.get(index) else {
            return Err(GltfError::new(
                path,
                format!(
                    "{at} is accessor {index}, but the file has {}",
                    root.accessors.len()
                ),
            ));
        };
        check_kind(path, root, index, accessor, &at, &kind)?;
    }
    Ok(())
}

fn check_kind(
    path: &Path,
    root: &gltf::json::Root,
    index: usize,
    accessor: &gltf::json::Accessor,
    at: &str,
    kind: &Kind,
) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    let (Checked::Valid(ty), Checked::Valid(component)) =
        (&accessor.type_, &accessor.component_type)
    else {
        return Err(fail(format!(
            "accessor {index} ({at}) has an unknown type or component type"
        )));
    };
    let component = component.0;
    let allowed = kind.components.iter().any(|&(c, norm)| {
        c == component
            && match norm {
                Norm::Either => true,
                Norm::Yes => accessor.normalized,
                Norm::No => !accessor.normalized,
            }
    });
    if !kind.types.contains(ty) || !allowed {
        let types: Vec<String> = kind
            .types
            .iter()
            .map(|t| format!("{t:?}").to_uppercase())
            .collect();
        let components: Vec<String> = kind
            .components
            .iter()
            .map(|(c, n)| {
                let n = match n {
                    Norm::Yes => " normalized",
                    Norm::No => " (not normalized)",
                    Norm::Either => "",
                };
                format!("{c:?}{n}")
            })
            .collect();
        return Err(fail(format!(
            "accessor {index} ({at}) is {}{component:?} {ty:?}, but {} must be {} of {}",
            if accessor.normalized {
                "normalized "
            } else {
                ""
            },
            kind.what,
            types.join(" or "),
            components.join(", ")
        )));
    }
    // A stride shorter than an element makes the gltf crate assert.
    let view = accessor
        .buffer_view
        .as_ref()
        .and_then(|v| root.buffer_views.get(v.value()));
    if let Some(stride) = view.and_then(|v| v.byte_stride).map(|s| s.0) {
        let element = component.size() * ty.multiplicity();
        if stride < element || !(4..=252).contains(&stride) || stride % 4 != 0 {
            return Err(fail(format!(
                "accessor {index} ({at}) reads {element}-byte elements through buffer view {} \
                 whose byteStride is {stride}: a stride must hold the element, be a multiple \
                 of 4 and lie in 4..=252",
                accessor.buffer_view.as_ref().map_or(0, |v| v.value())
            )));
        }
    }
    Ok(())
}
