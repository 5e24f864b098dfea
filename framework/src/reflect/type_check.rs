//! The type rules of the id check (spirv-val's rules that reflection and
//! drivers rely on): a type uses only types declared before it (so no
//! struct contains itself, directly or through other types, except through
//! a pointer declared by `OpTypeForwardPointer`), types nest at most
//! [`MAX_TYPE_DEPTH`] deep, vectors have 2, 3, 4, 8 or 16 components and
//! matrices 2 to 4 columns, and no `ArrayStride` or `MatrixStride` is 0.

use std::collections::{HashMap, HashSet};

use rspirv::dr::{Instruction, Operand};
use rspirv::spirv::{Decoration, Op};

/// The deepest nesting of types accepted (a struct of an array of a
/// struct ... counts one level each). glslang and naga write a few levels;
/// a module nested 20,000 deep made reflection quadratic in time and
/// memory.
pub const MAX_TYPE_DEPTH: u32 = 64;

/// Tracks declared types while the module is walked in order.
#[derive(Default)]
pub(crate) struct TypeRules {
    /// Nesting depth of each declared type.
    depth: HashMap<u32, u32>,
    /// Pointer types declared ahead by `OpTypeForwardPointer`.
    forward: HashSet<u32>,
}

impl TypeRules {
    /// Checks one instruction; `defined` holds every id defined before it.
    /// `Err` is the broken rule, in words.
    pub(crate) fn check<V>(
        &mut self,
        inst: &Instruction,
        defined: &HashMap<u32, V>,
    ) -> Result<(), String> {
        let op = inst.class.opcode;
        match op {
            Op::TypeForwardPointer => {
                if let Some(Operand::IdRef(p)) = inst.operands.first() {
                    self.forward.insert(*p);
                }
                return Ok(());
            }
            Op::Decorate | Op::MemberDecorate => return zero_stride(inst),
            _ => {}
        }
        if !inst.class.opname.starts_with("Type") {
            return Ok(());
        }
        let result = inst.result_id.unwrap_or(0);
        let mut depth = 1u32;
        for operand in &inst.operands {
            let Operand::IdRef(id) = operand else {
                continue;
            };
            if *id == result {
                return Err(format!("type %{result} contains itself"));
            }
            let declared_ahead = self.forward.contains(id);
            if !defined.contains_key(id) && !declared_ahead {
                return Err(format!(
                    "type %{result} uses %{id} before it is declared (types must be declared \
                     before use; a struct that contains itself is refused)"
                ));
            }
            let inner = if declared_ahead && !self.depth.contains_key(id) {
                1
            } else {
                self.depth.get(id).copied().unwrap_or(0)
            };
            depth = depth.max(inner.saturating_add(1));
        }
        if depth > MAX_TYPE_DEPTH {
            return Err(format!(
                "type %{result} nests {depth} types deep; at most {MAX_TYPE_DEPTH} are accepted"
            ));
        }
        let literal = |n: usize| match inst.operands.get(n) {
            Some(Operand::LiteralBit32(v)) => Some(*v),
            _ => None,
        };
        match (op, literal(1)) {
            (Op::TypeVector, Some(n)) if ![2, 3, 4, 8, 16].contains(&n) => {
                return Err(format!(
                    "vector type %{result} has {n} components (2, 3, 4, 8 or 16 are allowed)"
                ));
            }
            (Op::TypeMatrix, Some(n)) if !(2..=4).contains(&n) => {
                return Err(format!(
                    "matrix type %{result} has {n} columns (2 to 4 are allowed)"
                ));
            }
            _ => {}
        }
        self.depth.insert(result, depth);
        Ok(())
    }
}

/// `ArrayStride 0` or `MatrixStride 0`: elements or columns on top of each
/// other.
fn zero_stride(inst: &Instruction) -> Result<(), String> {
    let ops = &inst.operands;
    // OpDecorate target decoration value; OpMemberDecorate adds the member.
    let at = if inst.class.opcode == Op::Decorate {
        1
    } else {
        2
    };
    match (ops.first(), ops.get(at), ops.get(at + 1)) {
        (
            Some(Operand::IdRef(target)),
            Some(Operand::Decoration(d @ (Decoration::ArrayStride | Decoration::MatrixStride))),
            Some(Operand::LiteralBit32(0)),
        ) => Err(format!(
            "%{target} is decorated {d:?} 0 (a stride must be positive)"
        )),
        _ => Ok(()),
    }
}
