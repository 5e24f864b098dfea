//! `lanterna reflect FILE.spv [--json]`: what a module's entry points take
//! and give, and the vertex input state and layout Lanterna derives.

use std::fmt::Write as _;
use std::path::Path;

use lanterna::reflect::{reflect_bytes, InterfaceVar, Reflection};
use lanterna::vertex::VertexLayout;
use lanterna::Stage;
use serde_json::{json, Value};

use lanterna::shader::SPIRV_FILE_LIMIT;

/// Reflects `path`; the text (or JSON) to print, or a one-line error.
pub fn run(path: &Path, as_json: bool) -> Result<String, String> {
    let name = path.display().to_string();
    let bytes = lanterna::files::read_bounded(path, SPIRV_FILE_LIMIT).map_err(|e| e.to_string())?;
    let reflections = reflect_bytes(&bytes, &name).map_err(|e| e.to_string())?;
    let mut values = Vec::new();
    let mut text = String::new();
    for r in &reflections {
        let layout = if r.stage == Stage::Vertex {
            Some(VertexLayout::packed(r).map_err(|e| e.to_string())?)
        } else {
            None
        };
        if as_json {
            values.push(to_json(r, layout.as_ref()));
        } else {
            text.push_str(&to_text(r, layout.as_ref()));
        }
    }
    if !as_json {
        return Ok(text);
    }
    let value = if values.len() == 1 {
        values.remove(0)
    } else {
        Value::Array(values)
    };
    serde_json::to_string(&value).map_err(|e| e.to_string())
}

fn io_json(v: &InterfaceVar, with_format: bool) -> Value {
    let mut o = json!({
        "location": v.location,
        "name": v.name,
        "type": v.ty.glsl_name(),
    });
    if v.component != 0 {
        o["component"] = json!(v.component);
    }
    if with_format {
        let format =
            v.ty.vertex_slots()
                .and_then(|s| s.first().copied().flatten())
                .map(|(f, _)| format!("{f:?}"));
        o["format"] = json!(format);
    }
    o
}

fn to_json(r: &Reflection, layout: Option<&VertexLayout>) -> Value {
    let mut o = json!({
        "stage": r.stage.name(),
        "entry_point": r.entry_point,
        "inputs": r.inputs.iter().map(|v| io_json(v, layout.is_some())).collect::<Vec<_>>(),
    });
    if let Some(l) = layout {
        o["vertex_input"] = json!({
            "bindings": l.bindings.iter().map(|b| json!({
                "binding": b.binding,
                "stride": b.stride,
                "input_rate": if b.input_rate == lanterna::vk::VertexInputRate::INSTANCE { "instance" } else { "vertex" },
            })).collect::<Vec<_>>(),
            "attributes": l.attributes.iter().map(|a| json!({
                "location": a.location,
                "binding": a.binding,
                "format": format!("{:?}", a.format),
                "offset": a.offset,
            })).collect::<Vec<_>>(),
        });
    }
    o["descriptors"] = r
        .descriptors
        .iter()
        .map(|d| {
            json!({
                "set": d.set,
                "binding": d.binding,
                "name": d.name,
                "type": d.kind.name(),
                "count": d.count,
                "runtime_array": d.count == 0,
                "non_uniform": d.non_uniform,
                "size": d.block_size,
            })
        })
        .collect();
    o["push_constants"] = r
        .push_constants
        .iter()
        .map(|p| json!({ "offset": p.offset, "size": p.size }))
        .collect();
    o["outputs"] = r.outputs.iter().map(|v| io_json(v, false)).collect();
    if !r.spec_constants.is_empty() {
        o["spec_constants"] = r
            .spec_constants
            .iter()
            .map(|s| {
                json!({
                    "id": s.id,
                    "name": s.name,
                    "type": s.ty.glsl_name(),
                    "default": s.default.map(|d| d.to_string()),
                })
            })
            .collect();
    }
    o
}

fn to_text(r: &Reflection, layout: Option<&VertexLayout>) -> String {
    let mut t = String::new();
    let name = |n: &Option<String>| n.clone().unwrap_or_else(|| "-".to_string());
    let _ = writeln!(
        t,
        "{} shader, entry point '{}' ({})",
        r.stage, r.entry_point, r.module
    );
    let _ = writeln!(t, "inputs:");
    for v in &r.inputs {
        let _ = writeln!(
            t,
            "  location {:<2} {:<8} {}",
            v.location,
            v.ty.glsl_name(),
            name(&v.name)
        );
    }
    if let Some(l) = layout {
        let _ = writeln!(t, "vertex input (packed, no Rust type):");
        for b in &l.bindings {
            let _ = writeln!(
                t,
                "  binding {} stride {} {:?}",
                b.binding, b.stride, b.input_rate
            );
        }
        for a in &l.attributes {
            let _ = writeln!(
                t,
                "  location {:<2} binding {} offset {:<3} {:?}",
                a.location, a.binding, a.offset, a.format
            );
        }
    }
    let _ = writeln!(t, "descriptors:");
    for d in &r.descriptors {
        let size = d
            .block_size
            .map(|s| format!(" {s} bytes"))
            .unwrap_or_default();
        let _ = writeln!(
            t,
            "  set {} binding {} {} [{}] {}{size}{}",
            d.set,
            d.binding,
            d.kind.name(),
            if d.count == 0 {
                "runtime".to_string()
            } else {
                d.count.to_string()
            },
            name(&d.name),
            if d.non_uniform {
                " (indexed non-uniformly)"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(t, "push constants:");
    for p in &r.push_constants {
        let _ = writeln!(t, "  offset {} size {} {}", p.offset, p.size, name(&p.name));
    }
    let _ = writeln!(t, "outputs:");
    for v in &r.outputs {
        let _ = writeln!(
            t,
            "  location {:<2} {:<8} {}",
            v.location,
            v.ty.glsl_name(),
            name(&v.name)
        );
    }
    t
}
