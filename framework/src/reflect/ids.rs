//! The id check, after the structural scan and before any reflector or
//! driver sees a module: every id an instruction uses is defined somewhere
//! in the module, once, below the header's id bound; every function ends;
//! each entry point names a function; and types follow the rules of
//! [`type_check`](super::type_check). A module cut at an instruction boundary passes the structural
//! scan, but fails here (spirv-val: "forward referenced IDs have not been
//! defined").
//!
//! The operands that are ids come from the SPIR-V grammar, through rspirv's
//! binary parser (rspirv 0.13, SPIR-V headers 1.4.341).

use std::collections::HashMap;

use rspirv::binary::{Consumer, ParseAction};
use rspirv::dr::{Instruction, ModuleHeader, Operand};
use rspirv::spirv::Op;

use super::type_check::TypeRules;

/// Why a module failed the id check.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum IdError {
    /// An instruction uses an id nothing defines.
    Undefined {
        /// The id.
        id: u32,
        /// The instruction using it (`OpFunctionCall`, ...).
        instruction: String,
        /// Where that instruction starts.
        word: usize,
    },
    /// A function without its `OpFunctionEnd`.
    Unended {
        /// The function's id.
        function: u32,
    },
    /// An entry point whose function id is defined by something other than
    /// `OpFunction`.
    EntryPointNotFunction {
        /// The entry point's name.
        entry_point: String,
        /// The id it names.
        id: u32,
    },
    /// An instruction breaks a rule of the id or type check (an id at or
    /// above the bound, an id defined twice, a type rule).
    Invalid {
        /// The instruction (`OpTypeStruct`, ...).
        instruction: String,
        /// Where it starts.
        word: usize,
        /// The rule broken, in words.
        reason: String,
    },
    /// Types nested past [`MAX_TYPE_DEPTH`](super::MAX_TYPE_DEPTH).
    TooDeep {
        /// The instruction (`OpTypeArray`, ...).
        instruction: String,
        /// Where it starts.
        word: usize,
        /// The depth reached.
        depth: u32,
    },
    /// The grammar-driven parse failed (operands the instruction cannot
    /// have).
    Parse {
        /// The parser's message.
        reason: String,
    },
}

struct Collect {
    /// Word offset of each instruction, in order (from the scan's walk).
    starts: Vec<usize>,
    index: usize,
    defined: HashMap<u32, Op>,
    /// (id, instruction, word) of the first use of each id, in order.
    used: Vec<(u32, Op, usize)>,
    entry_points: Vec<(String, u32)>,
    open_function: Option<u32>,
    error: Option<IdError>,
    /// The header's id bound.
    bound: u32,
    /// The module's SPIR-V version (major, minor).
    version: (u8, u8),
    types: TypeRules,
}

impl Collect {
    fn fail(&mut self, op: Op, word: usize, reason: String) -> ParseAction {
        self.error = Some(IdError::Invalid {
            instruction: format!("Op{op:?}"),
            word,
            reason,
        });
        ParseAction::Stop
    }
}

impl Consumer for Collect {
    fn initialize(&mut self) -> ParseAction {
        ParseAction::Continue
    }
    fn finalize(&mut self) -> ParseAction {
        ParseAction::Continue
    }
    fn consume_header(&mut self, header: ModuleHeader) -> ParseAction {
        self.version = header.version();
        ParseAction::Continue
    }
    fn consume_instruction(&mut self, inst: Instruction) -> ParseAction {
        let word = self.starts.get(self.index).copied().unwrap_or(0);
        self.index += 1;
        let op = inst.class.opcode;
        if let Some(ty) = inst.result_type {
            self.used.push((ty, op, word));
        }
        for operand in &inst.operands {
            if let Operand::IdRef(id) | Operand::IdScope(id) | Operand::IdMemorySemantics(id) =
                operand
            {
                self.used.push((*id, op, word));
            }
        }
        match self.types.check(&inst, &self.defined) {
            Ok(()) => {}
            Err(super::type_check::TypeError::Rule(reason)) => return self.fail(op, word, reason),
            Err(super::type_check::TypeError::TooDeep { depth }) => {
                self.error = Some(IdError::TooDeep {
                    instruction: format!("Op{op:?}"),
                    word,
                    depth,
                });
                return ParseAction::Stop;
            }
        }
        if let Some(id) = inst.result_id {
            if id == 0 || id >= self.bound {
                let reason = format!(
                    "it defines %{id}, outside the header's id bound (ids are 1 to {})",
                    self.bound.saturating_sub(1)
                );
                return self.fail(op, word, reason);
            }
            if let Some(first) = self.defined.insert(id, op) {
                let reason = format!("it defines %{id}, which Op{first:?} already defined");
                return self.fail(op, word, reason);
            }
        }
        match op {
            Op::EntryPoint => {
                if let (Some(Operand::IdRef(f)), Some(Operand::LiteralString(name))) =
                    (inst.operands.get(1), inst.operands.get(2))
                {
                    self.entry_points.push((name.clone(), *f));
                }
                // From SPIR-V 1.4 the interface lists every global the
                // entry point uses, each once (spirv-val: "Non-unique
                // OpEntryPoint interface"); a list of 5,000 repeats was
                // accepted.
                if self.version >= (1, 4) {
                    let mut seen = std::collections::HashSet::new();
                    for operand in inst.operands.iter().skip(3) {
                        if let Operand::IdRef(id) = operand {
                            if !seen.insert(*id) {
                                let reason = format!(
                                    "its interface lists %{id} twice (SPIR-V 1.4 and later: \
                                     each global once)"
                                );
                                return self.fail(op, word, reason);
                            }
                        }
                    }
                }
            }
            Op::Function => {
                if let Some(open) = self.open_function {
                    // A function inside a function: the first never ended.
                    self.error = Some(IdError::Unended { function: open });
                    return ParseAction::Stop;
                }
                self.open_function = inst.result_id;
            }
            Op::FunctionEnd => self.open_function = None,
            _ => {}
        }
        ParseAction::Continue
    }
}

/// Where each instruction starts; the module has passed the structural
/// scan, so every length is in range.
fn instruction_starts(words: &[u32]) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut i = 5;
    while i < words.len() {
        starts.push(i);
        i += ((words[i] >> 16) as usize).max(1);
    }
    starts
}

/// Checks the module's ids (see the module docs). The module has passed
/// the structural scan.
pub(crate) fn check(words: &[u32]) -> Result<(), IdError> {
    let mut c = Collect {
        starts: instruction_starts(words),
        index: 0,
        defined: HashMap::new(),
        used: Vec::new(),
        entry_points: Vec::new(),
        open_function: None,
        error: None,
        bound: words.get(3).copied().unwrap_or(0),
        version: (1, 0),
        types: TypeRules::default(),
    };
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        rspirv::binary::parse_words(words, &mut c).map_err(|e| e.to_string())
    }));
    match parsed {
        Ok(Ok(())) => {}
        Ok(Err(reason)) if c.error.is_none() => return Err(IdError::Parse { reason }),
        Ok(Err(_)) => {}
        Err(_) => {
            return Err(IdError::Parse {
                reason: "the SPIR-V parser could not make sense of it".to_string(),
            })
        }
    }
    if let Some(e) = c.error {
        return Err(e);
    }
    if let Some(&(id, op, word)) = c.used.iter().find(|(id, ..)| !c.defined.contains_key(id)) {
        return Err(IdError::Undefined {
            id,
            instruction: format!("Op{op:?}"),
            word,
        });
    }
    if let Some(function) = c.open_function {
        return Err(IdError::Unended { function });
    }
    for (entry_point, id) in c.entry_points {
        if c.defined.get(&id) != Some(&Op::Function) {
            return Err(IdError::EntryPointNotFunction { entry_point, id });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `void main() {}` as a vertex shader, by hand: capability, memory
    /// model, entry point, void and function types, the function.
    fn module() -> Vec<u32> {
        let mut w = vec![0x0723_0203, 0x0001_0300, 0, 10, 0];
        w.extend([(2 << 16) | 17, 1]); // OpCapability Shader
        w.extend([(3 << 16) | 14, 0, 1]); // OpMemoryModel Logical GLSL450
        w.extend([(5 << 16) | 15, 0, 4, 0x6e69_616d, 0]); // OpEntryPoint Vertex %4 "main"
        w.extend([(2 << 16) | 19, 2]); // %2 = OpTypeVoid
        w.extend([(3 << 16) | 33, 3, 2]); // %3 = OpTypeFunction %2
        w.extend([(5 << 16) | 54, 2, 4, 0, 3]); // %4 = OpFunction %2 None %3
        w.extend([(2 << 16) | 248, 5]); // %5 = OpLabel
        w.extend([1 << 16 | 253]); // OpReturn
        w.extend([1 << 16 | 56]); // OpFunctionEnd
        w
    }

    #[test]
    fn a_whole_module_passes() {
        assert_eq!(check(&module()), Ok(()));
    }

    #[test]
    fn every_cut_at_an_instruction_boundary_fails() {
        let w = module();
        let starts = instruction_starts(&w);
        // Cuts after the entry point (before it, the scan refuses: no
        // entry point).
        for &cut in &starts[3..] {
            assert!(check(&w[..cut]).is_err(), "cut at word {cut}");
        }
        // Before the type: the entry point's function is undefined.
        assert!(matches!(
            check(&w[..starts[3]]),
            Err(IdError::Undefined { id: 4, .. })
        ));
        // Before OpFunctionEnd: the function never ends.
        assert_eq!(
            check(&w[..*starts.last().unwrap()]),
            Err(IdError::Unended { function: 4 })
        );
    }

    #[test]
    fn an_entry_point_must_name_a_function() {
        let mut w = module();
        // OpEntryPoint names %3, the function type.
        w[12] = 3;
        assert!(matches!(
            check(&w),
            Err(IdError::EntryPointNotFunction { id: 3, .. })
        ));
    }
}
