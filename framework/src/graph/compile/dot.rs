//! The plan as a Graphviz dot graph: passes (culled ones greyed), resources
//! (coloured by aliasing group, with their memory offset) and the edges of
//! every use.

use std::fmt::Write as _;

use crate::graph::compile::plan::Plan;
use crate::graph::declare::desc::{GraphDesc, Origin};

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

const GROUP_COLORS: [&str; 6] = [
    "#a6cee3", "#b2df8a", "#fb9a99", "#fdbf6f", "#cab2d6", "#ffff99",
];

/// The dot source of `plan` for `desc`.
pub fn to_dot(desc: &GraphDesc, plan: &Plan) -> String {
    let mut s =
        String::from("digraph lanterna {\n  rankdir=LR;\n  node [fontname=\"sans-serif\"];\n");
    for (p, pass) in desc.passes.iter().enumerate() {
        let culled = plan.culled.contains(&p);
        let position = plan.order.iter().position(|&q| q == p);
        let label = match position {
            Some(i) => format!(
                "{}. {}\\n{:?}, {} barrier(s)",
                i + 1,
                escape(&pass.name),
                pass.kind,
                plan.barriers[i].len()
            ),
            None => format!("{}\\n(culled)", escape(&pass.name)),
        };
        let style = if culled {
            "style=\"rounded,dashed\", color=grey, fontcolor=grey"
        } else {
            "style=\"rounded,filled\", fillcolor=\"#eeeeee\""
        };
        let _ = writeln!(s, "  p{p} [shape=box, {style}, label=\"{label}\"];");
    }
    for (r, res) in desc.resources.iter().enumerate() {
        let mut label = escape(&res.name);
        let mut fill = "white".to_string();
        if let Some(pl) = plan.placements[r] {
            let _ = write!(
                label,
                "\\ngroup {} @ {} ({} B)",
                pl.group, pl.offset, pl.size
            );
            fill = GROUP_COLORS[pl.group % GROUP_COLORS.len()].to_string();
        }
        if let Origin::Imported(_) = res.origin {
            label.push_str("\\n(imported)");
        }
        if let Some(out) = res.output {
            let _ = write!(label, "\\n→ {out:?}");
        }
        let unused = plan.lifetimes[r].is_none();
        let extra = if unused {
            ", color=grey, fontcolor=grey"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "  r{r} [shape=ellipse, style=filled, fillcolor=\"{fill}\", label=\"{label}\"{extra}];"
        );
    }
    for (p, pass) in desc.passes.iter().enumerate() {
        let culled = plan.culled.contains(&p);
        let grey = if culled { ", color=grey" } else { "" };
        for u in &pass.uses {
            if u.access.reads() {
                let _ = writeln!(
                    s,
                    "  r{} -> p{p} [label=\"{:?}\"{grey}];",
                    u.resource, u.access
                );
            }
            if u.access.writes() {
                let _ = writeln!(
                    s,
                    "  p{p} -> r{} [label=\"{:?}\"{grey}];",
                    u.resource, u.access
                );
            }
        }
    }
    s.push_str("}\n");
    s
}

impl crate::graph::declare::builder::RenderGraph<'_> {
    /// The dot graph of `plan`.
    pub fn to_dot(&self, plan: &Plan) -> String {
        to_dot(&self.desc, plan)
    }
}
