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
/// struct ... counts one level each): a resource limit of Lanterna's, not
/// a SPIR-V rule (spirv-val accepts any depth of arrays). glslang and naga
/// write a few levels; reflection's time and memory grow with the square
/// of the depth (a module nested 20,000 deep took minutes), and at this
/// depth one module takes about 0.5 s and 200 MB to reflect (measured in a
/// debug build: `tests/tests/spirv_rules.rs`).
pub const MAX_TYPE_DEPTH: u32 = 2560;

/// The deepest nesting of structs SPIR-V allows (its universal limit, which
/// spirv-val enforces).
pub const MAX_STRUCT_DEPTH: u32 = 255;

/// A type rule broken, or the depth limit passed.
#[derive(Debug)]
pub(crate) enum TypeError {
    /// A rule of SPIR-V's (spirv-val refuses the module), in words.
    Rule(String),
    /// Types nested deeper than [`MAX_TYPE_DEPTH`].
    TooDeep {
        /// The depth of the type.
        depth: u32,
    },
}

impl From<String> for TypeError {
    fn from(s: String) -> Self {
        TypeError::Rule(s)
    }
}

/// Tracks declared types while the module is walked in order.
#[derive(Default)]
pub(crate) struct TypeRules {
    /// Nesting depth of each declared type.
    depth: HashMap<u32, u32>,
    /// Nesting depth of structs in each declared type (an array passes its
    /// element's on).
    struct_depth: HashMap<u32, u32>,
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
    ) -> Result<(), TypeError> {
        let op = inst.class.opcode;
        match op {
            Op::TypeForwardPointer => {
                if let Some(Operand::IdRef(p)) = inst.operands.first() {
                    self.forward.insert(*p);
                }
                return Ok(());
            }
            Op::Decorate | Op::MemberDecorate => return Ok(zero_stride(inst)?),
            _ => {}
        }
        if inst.class.opname.starts_with("Constant")
            || inst.class.opname.starts_with("SpecConstant")
        {
            return constant_operands(inst, defined);
        }
        if !inst.class.opname.starts_with("Type") {
            return Ok(());
        }
        let result = inst.result_id.unwrap_or(0);
        let mut depth = 1u32;
        let mut structs = 0u32;
        for operand in &inst.operands {
            let Operand::IdRef(id) = operand else {
                continue;
            };
            if *id == result {
                return Err(format!("type %{result} contains itself").into());
            }
            let declared_ahead = self.forward.contains(id);
            if !defined.contains_key(id) && !declared_ahead {
                return Err(format!(
                    "type %{result} uses %{id} before it is declared (types must be declared \
                     before use; a struct that contains itself is refused)"
                )
                .into());
            }
            let inner = if declared_ahead && !self.depth.contains_key(id) {
                1
            } else {
                self.depth.get(id).copied().unwrap_or(0)
            };
            depth = depth.max(inner.saturating_add(1));
            // A pointer's pointee does not nest in it.
            if op != Op::TypePointer {
                structs = structs.max(self.struct_depth.get(id).copied().unwrap_or(0));
            }
        }
        if op == Op::TypeStruct {
            structs += 1;
            if structs > MAX_STRUCT_DEPTH {
                return Err(format!(
                    "structs nest {structs} deep in type %{result}; SPIR-V allows at most \
                     {MAX_STRUCT_DEPTH}"
                )
                .into());
            }
        }
        if depth > MAX_TYPE_DEPTH {
            return Err(TypeError::TooDeep { depth });
        }
        let literal = |n: usize| match inst.operands.get(n) {
            Some(Operand::LiteralBit32(v)) => Some(*v),
            _ => None,
        };
        match (op, literal(1)) {
            (Op::TypeVector, Some(n)) if ![2, 3, 4, 8, 16].contains(&n) => {
                return Err(format!(
                    "vector type %{result} has {n} components (2, 3, 4, 8 or 16 are allowed)"
                )
                .into());
            }
            (Op::TypeMatrix, Some(n)) if !(2..=4).contains(&n) => {
                return Err(
                    format!("matrix type %{result} has {n} columns (2 to 4 are allowed)").into(),
                );
            }
            _ => {}
        }
        self.depth.insert(result, depth);
        if structs > 0 {
            self.struct_depth.insert(result, structs);
        }
        Ok(())
    }
}

/// A constant's operands are ids defined before it: a composite that holds
/// itself (spirv-val: "has not been defined") is refused.
fn constant_operands<V>(inst: &Instruction, defined: &HashMap<u32, V>) -> Result<(), TypeError> {
    let result = inst.result_id.unwrap_or(0);
    for operand in &inst.operands {
        if let Operand::IdRef(id) = operand {
            if *id == result || !defined.contains_key(id) {
                return Err(format!(
                    "constant %{result} uses %{id} before it is defined (a constant holds only \
                     constants declared before it)"
                )
                .into());
            }
        }
    }
    Ok(())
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
