//! Specialization constants, checked against reflection: values set by
//! name or by `constant_id`, typed as the shader declares them, resolved
//! into each stage's `VkSpecializationInfo`.
//!
//! ```
//! use lanterna::pipeline::Specialization;
//!
//! let spec = Specialization::new()
//!     .set("LIGHT_COUNT", 2u32) // by name
//!     .set(7u32, 0.5f32); // by constant_id
//! assert_eq!(spec.len(), 2);
//! ```

use ash::vk;

pub use crate::error::SpecializeError;
use crate::reflect::{Reflection, ScalarKind, ShaderType, SpecConstant, SpecValue};

/// How a specialization constant is named: by its name in the module
/// (`OpName`, the GLSL identifier) or by its `constant_id`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SpecKey {
    /// The constant's name.
    Name(String),
    /// The constant's `constant_id` (`SpecId`).
    Id(u32),
}

impl From<&str> for SpecKey {
    fn from(s: &str) -> Self {
        SpecKey::Name(s.to_string())
    }
}

impl From<String> for SpecKey {
    fn from(s: String) -> Self {
        SpecKey::Name(s)
    }
}

impl From<u32> for SpecKey {
    fn from(id: u32) -> Self {
        SpecKey::Id(id)
    }
}

impl std::fmt::Display for SpecKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpecKey::Name(n) => write!(f, "'{n}'"),
            SpecKey::Id(id) => write!(f, "constant_id {id}"),
        }
    }
}

/// Values for a pipeline's specialization constants. Setting a constant
/// twice keeps the last value. Checked when the pipeline is built: every
/// key must name a constant of one of its shaders, with the value's type.
///
/// Both ways of getting `layout(constant_id = N)` constants work: SPIR-V
/// that keeps them (glslc's, any `OpSpecConstant`) gets a
/// `VkSpecializationInfo`; Lanterna's own GLSL path
/// ([`ShaderModule::from_glsl`](crate::ShaderModule::from_glsl), and
/// [`ShaderModule::from_glsl_source`](crate::ShaderModule::from_glsl_source)
/// for `build::Shaders`' output) keeps naga's module and writes words with
/// the values applied, once per set of values.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct Specialization {
    entries: Vec<(SpecKey, SpecValue)>,
}

impl Specialization {
    /// No values: every constant keeps its default.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the constant named (or numbered) `key` to `value`.
    pub fn set(mut self, key: impl Into<SpecKey>, value: impl Into<SpecValue>) -> Self {
        self.insert(key, value);
        self
    }

    /// Sets the constant `key` to `value`, in place.
    pub fn insert(&mut self, key: impl Into<SpecKey>, value: impl Into<SpecValue>) {
        let key = key.into();
        let value = value.into();
        match self.entries.iter_mut().find(|(k, _)| *k == key) {
            Some(entry) => entry.1 = value,
            None => self.entries.push((key, value)),
        }
    }

    /// The values set, in the order first set.
    pub fn entries(&self) -> &[(SpecKey, SpecValue)] {
        &self.entries
    }

    /// How many constants are set.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

fn describe(c: &SpecConstant) -> String {
    let name = c.name.as_deref().unwrap_or("(unnamed)");
    format!("{name} (id {}, {})", c.id, c.ty.glsl_name())
}

/// A specialization resolved for one stage: what `VkSpecializationInfo`
/// points at, and the (id, value) pairs a cache key hashes.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub(crate) struct StageSpecialization {
    pub values: Vec<(u32, SpecValue)>,
}

impl StageSpecialization {
    /// The map entries and data of `VkSpecializationInfo`.
    pub fn info_parts(&self) -> (Vec<vk::SpecializationMapEntry>, Vec<u8>) {
        let mut entries = Vec::with_capacity(self.values.len());
        let mut data = Vec::new();
        for &(id, v) in &self.values {
            let bytes = v.to_bytes();
            entries.push(vk::SpecializationMapEntry {
                constant_id: id,
                offset: data.len() as u32,
                size: bytes.len(),
            });
            data.extend_from_slice(&bytes);
        }
        (entries, data)
    }
}

fn type_fits(ty: &ShaderType, v: SpecValue) -> bool {
    match ty {
        ShaderType::Scalar(s) => {
            let given = v.scalar();
            if s.kind == ScalarKind::Bool {
                given.kind == ScalarKind::Bool
            } else {
                *s == given
            }
        }
        _ => false,
    }
}

/// Resolves `spec` against the pipeline's stages (one result per stage, in
/// the order given). A key must match a constant in at least one stage; in
/// every stage where it matches, the value's type must be the constant's.
pub(crate) fn resolve(
    pipeline: &str,
    spec: &Specialization,
    stages: &[&Reflection],
) -> Result<Vec<StageSpecialization>, Box<SpecializeError>> {
    let mut out = vec![StageSpecialization::default(); stages.len()];
    if spec.is_empty() {
        return Ok(out);
    }
    let known = || {
        let mut k: Vec<String> = Vec::new();
        for r in stages {
            for c in &r.spec_constants {
                let d = describe(c);
                if !k.contains(&d) {
                    k.push(d);
                }
            }
        }
        k
    };
    for (key, value) in spec.entries() {
        let mut found = false;
        for (stage, r) in stages.iter().enumerate() {
            let constant = r.spec_constants.iter().find(|c| match key {
                SpecKey::Name(n) => c.name.as_deref() == Some(n.as_str()),
                SpecKey::Id(id) => c.id == *id,
            });
            let Some(c) = constant else { continue };
            found = true;
            if !type_fits(&c.ty, *value) {
                return Err(Box::new(SpecializeError::WrongType {
                    pipeline: pipeline.to_string(),
                    shader: r.module.clone(),
                    constant: format!("{} (id {})", c.name.as_deref().unwrap_or("(unnamed)"), c.id),
                    expected: c.ty.glsl_name(),
                    given: value.type_name(),
                    value: value.to_string(),
                }));
            }
            let values = &mut out[stage].values;
            match values.iter_mut().find(|(id, _)| *id == c.id) {
                Some(slot) => slot.1 = *value,
                None => values.push((c.id, *value)),
            }
        }
        if !found {
            return Err(Box::new(match key {
                SpecKey::Name(name) => SpecializeError::UnknownName {
                    pipeline: pipeline.to_string(),
                    name: name.clone(),
                    known: known(),
                },
                SpecKey::Id(id) => SpecializeError::UnknownId {
                    pipeline: pipeline.to_string(),
                    id: *id,
                    known: known(),
                },
            }));
        }
    }
    for s in &mut out {
        s.values.sort_by_key(|(id, _)| *id);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reflect::Scalar;
    use crate::shader::Stage;

    fn reflection(module: &str, constants: &[(u32, &str, Scalar)]) -> Reflection {
        Reflection {
            module: module.to_string(),
            stage: Stage::Fragment,
            entry_point: "main".to_string(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            descriptors: Vec::new(),
            push_constants: Vec::new(),
            spec_constants: constants
                .iter()
                .map(|&(id, name, s)| SpecConstant {
                    id,
                    name: Some(name.to_string()),
                    ty: ShaderType::Scalar(s),
                    default: None,
                })
                .collect(),
            workgroup_size: None,
        }
    }

    const U32: Scalar = Scalar {
        kind: ScalarKind::UInt,
        bits: 32,
    };
    const BOOL: Scalar = Scalar {
        kind: ScalarKind::Bool,
        bits: 8,
    };

    #[test]
    fn resolves_by_name_and_id_per_stage() {
        let vs = reflection("a.vert", &[(0, "COUNT", U32)]);
        let fs = reflection("a.frag", &[(0, "COUNT", U32), (3, "SCALE", Scalar::F32)]);
        let spec = Specialization::new()
            .set("COUNT", 4u32)
            .set(3u32, 2.5f32)
            .set("COUNT", 5u32);
        let r = resolve("p", &spec, &[&vs, &fs]).unwrap();
        assert_eq!(r[0].values, vec![(0, SpecValue::U32(5))]);
        assert_eq!(
            r[1].values,
            vec![(0, SpecValue::U32(5)), (3, SpecValue::F32(2.5))]
        );
        let (entries, data) = r[1].info_parts();
        assert_eq!(entries.len(), 2);
        assert_eq!(
            (entries[1].constant_id, entries[1].offset, entries[1].size),
            (3, 4, 4)
        );
        assert_eq!(data[4..8], 2.5f32.to_ne_bytes());
    }

    #[test]
    fn unknown_names_and_ids_list_the_known_ones() {
        let fs = reflection("a.frag", &[(0, "COUNT", U32), (1, "TOON", BOOL)]);
        let e = resolve("p", &Specialization::new().set("CONUT", 1u32), &[&fs]).unwrap_err();
        assert!(
            matches!(&*e, SpecializeError::UnknownName { name, known, .. }
            if name == "CONUT" && known.len() == 2)
        );
        assert!(
            e.to_string()
                .contains("COUNT (id 0, uint), TOON (id 1, bool)"),
            "{e}"
        );
        let e = resolve("p", &Specialization::new().set(9u32, 1u32), &[&fs]).unwrap_err();
        assert!(
            matches!(*e, SpecializeError::UnknownId { id: 9, .. }),
            "{e}"
        );
        let none = reflection("b.frag", &[]);
        let e = resolve("p", &Specialization::new().set("X", 1u32), &[&none]).unwrap_err();
        assert!(e.to_string().ends_with("they declare none"), "{e}");
    }

    #[test]
    fn a_wrong_type_names_both_types() {
        let fs = reflection("a.frag", &[(0, "COUNT", U32), (1, "TOON", BOOL)]);
        let e = resolve("p", &Specialization::new().set("COUNT", 1.0f32), &[&fs]).unwrap_err();
        match &*e {
            SpecializeError::WrongType {
                expected, given, ..
            } => assert_eq!((expected.as_str(), given.as_str()), ("uint", "float")),
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .contains("is a uint, but the value given is a float"),
            "{e}"
        );
        // A signed value for an unsigned constant is a different type too.
        assert!(resolve("p", &Specialization::new().set("COUNT", 1i32), &[&fs]).is_err());
        // Bools match whatever width reflection gives them.
        assert!(resolve("p", &Specialization::new().set("TOON", true), &[&fs]).is_ok());
    }
}
