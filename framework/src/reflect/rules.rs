//! Rules checked on what reflection found, which spirv-val enforces and
//! pipelines rely on: no two interface variables of a vertex or fragment
//! shader share a location component, and no two members of a block
//! overlap. (A workgroup size is checked against the device's limits when
//! the compute pipeline is made.)

use std::collections::HashMap;

use super::types::{Member, Reflection, ShaderType, Stage, MAX_INTERFACE_SLOTS};
use super::InterfaceVar;

/// The first rule `r` breaks, in words.
pub(crate) fn check(r: &Reflection) -> Result<(), String> {
    if matches!(r.stage, Stage::Vertex | Stage::Fragment) {
        locations(&r.inputs, "inputs")?;
        locations(&r.outputs, "outputs")?;
    }
    for d in &r.descriptors {
        let what = format!("the block at set {} binding {}", d.set, d.binding);
        members(&d.members, &what)?;
    }
    for p in &r.push_constants {
        members(&p.members, "the push-constant block")?;
    }
    Ok(())
}

/// The (location, component mask) cells a variable takes; `None` when it
/// takes more locations than any device has (refused elsewhere).
fn cells(v: &InterfaceVar) -> Option<Vec<(u32, u8)>> {
    let width = |bits: u32| if bits == 64 { 2 } else { 1 };
    let components = match &v.ty {
        ShaderType::Scalar(s) => Some(width(s.bits)),
        ShaderType::Vector { scalar, count } => Some(width(scalar.bits) * count),
        _ => None,
    };
    let mut out = Vec::new();
    match components {
        Some(n) => {
            // Components run on into the next location (a dvec3 takes 6).
            for c in v.component..v.component.saturating_add(n).min(4 * MAX_INTERFACE_SLOTS) {
                let location = v.location.checked_add(c / 4)?;
                out.push((location, 1u8 << (c % 4)));
            }
        }
        None => {
            let n = v.ty.locations();
            if n > MAX_INTERFACE_SLOTS {
                return None;
            }
            for l in 0..n {
                out.push((v.location.checked_add(l)?, 0b1111));
            }
        }
    }
    Some(out)
}

fn name(v: &InterfaceVar) -> String {
    match &v.name {
        Some(n) => format!("'{n}' (location {})", v.location),
        None => format!("location {}", v.location),
    }
}

fn locations(vars: &[InterfaceVar], what: &str) -> Result<(), String> {
    let mut taken: HashMap<u32, (u8, usize)> = HashMap::new();
    for (i, v) in vars.iter().enumerate() {
        let Some(cells) = cells(v) else { continue };
        for (location, mask) in cells {
            let entry = taken.entry(location).or_insert((0, i));
            if entry.0 & mask != 0 {
                let other = &vars[entry.1];
                return Err(format!(
                    "{what} {} and {} share location {location}",
                    name(other),
                    name(v)
                ));
            }
            entry.0 |= mask;
            entry.1 = i;
        }
    }
    Ok(())
}

/// The fewest bytes `ty` can take in a block (its last column, row or
/// element need not fill a stride).
fn size(ty: &ShaderType) -> u64 {
    match ty {
        ShaderType::Scalar(s) => s.bytes() as u64,
        // Saturating: a hostile module's counts multiply past u64 (arrays
        // of two nested 64 deep are 2^64 elements).
        ShaderType::Vector { scalar, count } => {
            (scalar.bytes() as u64).saturating_mul(*count as u64)
        }
        ShaderType::Matrix {
            scalar,
            columns,
            rows,
            stride,
        } => {
            // Column- or row-major is not kept: the smaller of the two.
            let k = (*columns).min(*rows) as u64;
            let packed = (scalar.bytes() as u64).saturating_mul(k);
            stride.map_or(packed.saturating_mul(k), |s| {
                (s as u64)
                    .saturating_mul(k.saturating_sub(1))
                    .saturating_add(packed)
            })
        }
        ShaderType::Array {
            element,
            count,
            stride,
        } => match (count, stride) {
            (Some(0), _) => 0,
            (Some(n), Some(s)) => (*s as u64)
                .saturating_mul(*n as u64 - 1)
                .saturating_add(size(element)),
            (Some(n), None) => size(element).saturating_mul(*n as u64),
            (None, _) => size(element),
        },
        ShaderType::Struct { members, .. } => members
            .iter()
            .map(|m| (m.offset.unwrap_or(0) as u64).saturating_add(size(&m.ty)))
            .max()
            .unwrap_or(0),
        ShaderType::Opaque(_) => 0,
    }
}

fn member_name(m: &Member, i: usize) -> String {
    match &m.name {
        Some(n) => format!("'{n}'"),
        None => format!("#{i}"),
    }
}

/// Members with offsets, in offset order, may not overlap; nor may those
/// of structs inside them.
fn members(list: &[Member], what: &str) -> Result<(), String> {
    let mut placed: Vec<(u64, u64, usize)> = list
        .iter()
        .enumerate()
        .filter_map(|(i, m)| m.offset.map(|o| (o as u64, size(&m.ty), i)))
        .collect();
    placed.sort_unstable();
    // An Offset so near 4 GiB that not even one 32-bit scalar fits below
    // it (0xFFFFFFFF, which spirv-val reads as no Offset at all). Large
    // arrays past 4 GiB are valid SPIR-V, and stay accepted.
    if let Some(&(o, _, i)) = placed
        .iter()
        .find(|(o, _, _)| o.saturating_add(4) > u64::from(u32::MAX))
    {
        return Err(format!(
            "in {what}, member {} has Offset {o}, where no member fits below 4 GiB",
            member_name(&list[i], i)
        ));
    }
    for pair in placed.windows(2) {
        let ((a, a_size, ai), (b, _, bi)) = (pair[0], pair[1]);
        if a + a_size > b {
            return Err(format!(
                "in {what}, member {} (bytes {a}..{}) overlaps member {} (from byte {b})",
                member_name(&list[ai], ai),
                a + a_size,
                member_name(&list[bi], bi)
            ));
        }
    }
    for m in list {
        let mut ty = &m.ty;
        while let ShaderType::Array { element, .. } = ty {
            ty = element;
        }
        if let ShaderType::Struct { members: inner, .. } = ty {
            members(inner, what)?;
        }
    }
    Ok(())
}
