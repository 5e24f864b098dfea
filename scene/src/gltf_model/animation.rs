//! Posing a file at a time: its animations' translation, rotation and
//! scale channels sampled (STEP, LINEAR with slerp for rotations, and
//! CUBICSPLINE), every node's world transform from them, and skins' joint
//! matrices (joint world × inverse bind) that skinned primitives' vertices
//! are blended with. Morph-target weight channels are not applied (warned).

use lanterna::glam::{Mat4, Quat, Vec3, Vec4};

/// Node transforms of the whole document at one time.
pub(super) struct Pose {
    /// World transform of every node (by index), in the posed scene.
    pub world: Vec<Mat4>,
}

/// One channel's keys and values.
struct Track {
    node: usize,
    times: Vec<f32>,
    /// Values as vec4 (translations and scales with w = 0); cubic splines
    /// hold (in-tangent, value, out-tangent) a key.
    values: Vec<Vec4>,
    kind: Kind,
    interpolation: gltf::animation::Interpolation,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Translation,
    Rotation,
    Scale,
}

/// The local transforms of every node at `time` (seconds; every animation
/// of the file plays from 0), then every node's world transform under
/// `roots` (the scene's nodes).
pub(super) fn pose<'a>(
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    roots: impl Iterator<Item = gltf::Node<'a>>,
    time: Option<f32>,
) -> Result<Pose, String> {
    let mut local: Vec<(Vec3, Quat, Vec3)> = doc
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            (
                Vec3::from(t),
                Quat::from_array(r).normalize(),
                Vec3::from(s),
            )
        })
        .collect();
    // A node given as a matrix keeps it exactly unless a channel moves it.
    let mut matrix_nodes: Vec<Option<Mat4>> = doc
        .nodes()
        .map(|n| match n.transform() {
            gltf::scene::Transform::Matrix { matrix } => Some(Mat4::from_cols_array_2d(&matrix)),
            _ => None,
        })
        .collect();
    if let Some(t) = time {
        for track in tracks(doc, buffers)? {
            let Some(slot) = local.get_mut(track.node) else {
                continue;
            };
            let v = sample(&track, t);
            match track.kind {
                Kind::Translation => slot.0 = v.truncate(),
                Kind::Rotation => slot.1 = Quat::from_vec4(v).normalize(),
                Kind::Scale => slot.2 = v.truncate(),
            }
            matrix_nodes[track.node] = None;
        }
    }
    let mut world = vec![Mat4::IDENTITY; local.len()];
    // The scene's roots, then every other root of the forest: a skin's
    // joints may lie outside the drawn scene, and they still need their
    // world transforms (identity would collapse the mesh).
    let mut has_parent = vec![false; local.len()];
    for n in doc.nodes() {
        for c in n.children() {
            if let Some(p) = has_parent.get_mut(c.index()) {
                *p = true;
            }
        }
    }
    let roots: Vec<gltf::Node> = roots.collect();
    let mut listed = vec![false; local.len()];
    for r in &roots {
        if let Some(l) = listed.get_mut(r.index()) {
            *l = true;
        }
    }
    let others = doc
        .nodes()
        .filter(|n| !has_parent[n.index()] && !listed[n.index()]);
    let mut stack: Vec<(gltf::Node, Mat4)> = roots
        .iter()
        .cloned()
        .chain(others)
        .map(|n| (n, Mat4::IDENTITY))
        .collect();
    while let Some((node, parent)) = stack.pop() {
        let k = node.index();
        let m = matrix_nodes[k].unwrap_or_else(|| {
            let (t, r, s) = local[k];
            Mat4::from_scale_rotation_translation(s, r, t)
        });
        world[k] = parent * m;
        stack.extend(node.children().map(|c| (c, world[k])));
    }
    Ok(Pose { world })
}

/// Every translation, rotation and scale channel of every animation.
fn tracks(doc: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<Vec<Track>, String> {
    use gltf::animation::util::ReadOutputs;
    let mut out = Vec::new();
    for animation in doc.animations() {
        for channel in animation.channels() {
            let reader = channel.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let (Some(inputs), Some(outputs)) = (reader.read_inputs(), reader.read_outputs())
            else {
                continue;
            };
            let times: Vec<f32> = inputs.collect();
            let at = || {
                format!(
                    "animations[{}].samplers[{}] (channel {})",
                    animation.index(),
                    channel.sampler().index(),
                    channel.index()
                )
            };
            if let Some(k) = times.iter().position(|t| !t.is_finite()) {
                return Err(format!(
                    "{}: key time {k} is {}: key times must be finite",
                    at(),
                    times[k]
                ));
            }
            if let Some(k) = times.windows(2).position(|w| w[1] <= w[0]) {
                return Err(format!(
                    "{}: key times must increase strictly, but key {} is {} after {}",
                    at(),
                    k + 1,
                    times[k + 1],
                    times[k]
                ));
            }
            let (kind, values): (Kind, Vec<Vec4>) = match outputs {
                ReadOutputs::Translations(v) => (
                    Kind::Translation,
                    v.map(|t| Vec3::from(t).extend(0.0)).collect(),
                ),
                ReadOutputs::Rotations(r) => {
                    (Kind::Rotation, r.into_f32().map(Vec4::from).collect())
                }
                ReadOutputs::Scales(v) => {
                    (Kind::Scale, v.map(|s| Vec3::from(s).extend(0.0)).collect())
                }
                ReadOutputs::MorphTargetWeights(_) => continue,
            };
            let interpolation = channel.sampler().interpolation();
            let per_key = if interpolation == gltf::animation::Interpolation::CubicSpline {
                3
            } else {
                1
            };
            if times.is_empty() {
                continue;
            }
            if values.len() != times.len() * per_key {
                return Err(format!(
                    "{}: {} key times need {} output values for {:?} interpolation, but the \
                     output accessor has {}",
                    at(),
                    times.len(),
                    times.len() * per_key,
                    interpolation,
                    values.len()
                ));
            }
            if let Some(k) = values.iter().position(|v| {
                !(v.is_finite() && v.abs().max_element() <= super::primitive::MAX_VERTEX_COORDINATE)
            }) {
                return Err(format!(
                    "{}: output value {k} is {}: it must be finite and within ±{:e} (a cubic \
                     tangent past that overflows the interpolation)",
                    at(),
                    values[k],
                    super::primitive::MAX_VERTEX_COORDINATE
                ));
            }
            // A rotation key (not a cubic tangent) must be a unit
            // quaternion; a zero one has no direction to normalize to.
            let is_key = |k: usize| per_key == 1 || k % 3 == 1;
            if kind == Kind::Rotation {
                if let Some(k) = (0..values.len()).find(|&k| is_key(k) && values[k].length() < 1e-6)
                {
                    return Err(format!(
                        "{}: rotation output {k} is {:?}: a rotation must be a unit quaternion",
                        at(),
                        values[k].to_array()
                    ));
                }
            }
            out.push(Track {
                node: channel.target().node().index(),
                times,
                values,
                kind,
                interpolation,
            });
        }
    }
    Ok(out)
}

/// The track's value at `t`, clamped to its first and last keys.
fn sample(track: &Track, t: f32) -> Vec4 {
    use gltf::animation::Interpolation;
    let times = &track.times;
    let cubic = track.interpolation == Interpolation::CubicSpline;
    let value = |k: usize| {
        if cubic {
            track.values[3 * k + 1]
        } else {
            track.values[k]
        }
    };
    let last = times.len() - 1;
    if !t.is_finite() || t <= times[0] || last == 0 {
        return value(0);
    }
    if t >= times[last] {
        return value(last);
    }
    // Finite, strictly increasing times (checked when read) and t between
    // the first and the last: k is in 0..last. Saturated all the same.
    let k = times
        .partition_point(|&x| x <= t)
        .saturating_sub(1)
        .min(last.saturating_sub(1));
    let (t0, t1) = (times[k], times[k + 1]);
    let dt = (t1 - t0).max(1e-9);
    let u = (t - t0) / dt;
    let rotation = track.kind == Kind::Rotation;
    match track.interpolation {
        Interpolation::Step => value(k),
        Interpolation::Linear => {
            let (a, b) = (value(k), value(k + 1));
            if rotation {
                let (qa, qb) = (
                    Quat::from_vec4(a).normalize(),
                    Quat::from_vec4(b).normalize(),
                );
                Vec4::from(qa.slerp(qb, u))
            } else {
                a.lerp(b, u)
            }
        }
        Interpolation::CubicSpline => {
            // Hermite: p0 = v_k, m0 = dt * out-tangent_k, p1 = v_k+1,
            // m1 = dt * in-tangent_k+1 (glTF 2.0 Appendix C).
            let p0 = track.values[3 * k + 1];
            let m0 = track.values[3 * k + 2] * dt;
            let p1 = track.values[3 * (k + 1) + 1];
            let m1 = track.values[3 * (k + 1)] * dt;
            let (u2, u3) = (u * u, u * u * u);
            let v = p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                + m0 * (u3 - 2.0 * u2 + u)
                + p1 * (-2.0 * u3 + 3.0 * u2)
                + m1 * (u3 - u2);
            if rotation {
                Vec4::from(Quat::from_vec4(v).normalize())
            } else {
                v
            }
        }
    }
}

/// The joint matrices of `skin` under `pose`: joint world × inverse bind.
/// glTF 2.0 requires at least one inverse bind matrix per joint when the
/// skin has them, each finite.
pub(super) fn joint_matrices(
    skin: &gltf::Skin,
    buffers: &[gltf::buffer::Data],
    pose: &Pose,
) -> Result<Vec<Mat4>, String> {
    let reader = skin.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let inverse: Option<Vec<Mat4>> = reader
        .read_inverse_bind_matrices()
        .map(|m| m.map(|c| Mat4::from_cols_array_2d(&c)).collect());
    let joints = skin.joints().len();
    if let Some(inverse) = &inverse {
        if inverse.len() < joints {
            return Err(format!(
                "skins[{}] has {joints} joints but {} inverse bind matrices: glTF requires one \
                 for each joint",
                skin.index(),
                inverse.len()
            ));
        }
        if let Some(k) = inverse.iter().position(|m| !m.is_finite()) {
            return Err(format!(
                "skins[{}]: inverse bind matrix {k} is not finite",
                skin.index()
            ));
        }
    }
    let inverse = inverse.unwrap_or_default();
    Ok(skin
        .joints()
        .enumerate()
        .map(|(k, joint)| {
            let world = pose
                .world
                .get(joint.index())
                .copied()
                .unwrap_or(Mat4::IDENTITY);
            world * inverse.get(k).copied().unwrap_or(Mat4::IDENTITY)
        })
        .collect())
}

/// The duration of the file's longest animation, seconds (0 without any).
pub(super) fn duration(doc: &gltf::Document) -> f32 {
    doc.animations()
        .flat_map(|a| a.samplers().collect::<Vec<_>>())
        .filter_map(|s| s.input().max())
        .filter_map(|m| {
            m.as_array()
                .and_then(|a| a.first())
                .and_then(|v| v.as_f64())
        })
        .fold(0.0f32, |d, m| d.max(m as f32))
}
