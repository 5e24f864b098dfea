//! SPIR-V that spirv-val refuses is refused by reflection too, with a typed
//! error naming the module and the rule, before any reflector or driver
//! sees it: ids at or above the header's bound or defined twice, types used
//! before they are declared (a struct containing itself), types nested too
//! deep, vectors and matrices of sizes SPIR-V has no type for, zero
//! strides, interface variables sharing a location, overlapping block
//! members and a workgroup size of 0. Each module is written here as
//! assembly (spirv-as) and checked against spirv-val as well, so a rule
//! cannot drift from the validator's.

use std::path::PathBuf;
use std::process::Command;

use lanterna::reflect::{reflect, MAX_STRUCT_DEPTH, MAX_TYPE_DEPTH};
use lanterna::{ComputePipeline, Error, InterfaceError, ReflectError, ShaderModule, Validation};
use lanterna_tests::try_with_context;

/// A vertex shader with two inputs, a position output and a uniform block
/// holding a vec4 and an array of two vec4s.
const BASE: &str = r#"
               OpCapability Shader
               OpMemoryModel Logical GLSL450
               OpEntryPoint Vertex %main "main" %pos %col %out
               OpName %pos "inPosition"
               OpName %col "inColor"
               OpName %Block "Block"
               OpMemberName %Block 0 "tint"
               OpMemberName %Block 1 "rows"
               OpDecorate %pos Location 0
               OpDecorate %col Location 1
               OpDecorate %out BuiltIn Position
               OpDecorate %Block Block
               OpMemberDecorate %Block 0 Offset 0
               OpMemberDecorate %Block 1 Offset 16
               OpDecorate %ubo DescriptorSet 0
               OpDecorate %ubo Binding 0
               OpDecorate %arr ArrayStride 16
       %void = OpTypeVoid
         %fn = OpTypeFunction %void
      %float = OpTypeFloat 32
       %vec4 = OpTypeVector %float 4
       %uint = OpTypeInt 32 0
     %uint_2 = OpConstant %uint 2
        %arr = OpTypeArray %vec4 %uint_2
      %Block = OpTypeStruct %vec4 %arr
      %p_ubo = OpTypePointer Uniform %Block
        %ubo = OpVariable %p_ubo Uniform
       %p_in = OpTypePointer Input %vec4
        %pos = OpVariable %p_in Input
        %col = OpVariable %p_in Input
      %p_out = OpTypePointer Output %vec4
        %out = OpVariable %p_out Output
       %main = OpFunction %void None %fn
      %entry = OpLabel
          %v = OpLoad %vec4 %pos
               OpStore %out %v
               OpReturn
               OpFunctionEnd
"#;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lanterna-spirv-rules-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The module `text` assembles to (spirv-as, Vulkan 1.0 target).
fn assemble(name: &str, text: &str) -> Vec<u32> {
    let dir = scratch(name);
    let (src, out) = (dir.join("m.spvasm"), dir.join("m.spv"));
    std::fs::write(&src, text).unwrap();
    let status = Command::new("spirv-as")
        .args(["--target-env", "vulkan1.0"])
        .arg(&src)
        .arg("-o")
        .arg(&out)
        .status()
        .expect("spirv-as (from spirv-tools, installed by ci/setup)");
    assert!(status.success(), "{name}: spirv-as failed");
    let bytes = std::fs::read(&out).unwrap();
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// Whether spirv-val accepts `words`.
fn spirv_val_accepts(name: &str, words: &[u32]) -> bool {
    let path = scratch(name).join("check.spv");
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&path, bytes).unwrap();
    Command::new("spirv-val")
        .args(["--target-env", "vulkan1.0"])
        .arg(&path)
        .output()
        .unwrap()
        .status
        .success()
}

/// `BASE` with `from` replaced by `to` (which must occur).
fn base_with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from}");
    BASE.replace(from, to)
}

/// Both spirv-val and reflection refuse `words`; the reflection error.
fn refused(name: &str, words: &[u32]) -> ReflectError {
    assert!(
        !spirv_val_accepts(name, words),
        "{name}: spirv-val accepts it"
    );
    match reflect(words, name) {
        Err(Error::Reflect(e)) => {
            let e = *e;
            assert_eq!(e.module(), name);
            let line = e.to_string();
            assert!(!line.contains('\n'), "{line}");
            e
        }
        other => panic!("{name}: expected a reflection error, got {other:?}"),
    }
}

fn invalid_reason(e: ReflectError) -> (String, String) {
    match e {
        ReflectError::Invalid {
            instruction,
            reason,
            ..
        } => (instruction, reason),
        other => panic!("expected ReflectError::Invalid, got {other:?}"),
    }
}

fn interface_reason(e: ReflectError) -> String {
    match e {
        ReflectError::Interface {
            entry_point,
            reason,
            ..
        } => {
            assert_eq!(entry_point, "main");
            reason
        }
        other => panic!("expected ReflectError::Interface, got {other:?}"),
    }
}

/// Word offsets of the instructions with `opcode`.
fn find(words: &[u32], opcode: u32) -> Vec<usize> {
    let mut out = Vec::new();
    let mut i = 5;
    while i < words.len() {
        if words[i] & 0xffff == opcode {
            out.push(i);
        }
        i += (words[i] >> 16).max(1) as usize;
    }
    out
}

#[test]
fn the_base_module_passes_both() {
    let w = assemble("base", BASE);
    assert!(spirv_val_accepts("base", &w));
    let r = reflect(&w, "base").unwrap();
    assert_eq!(r[0].inputs.len(), 2);
    assert_eq!(r[0].descriptors[0].members.len(), 2);
}

#[test]
fn ids_at_or_above_the_bound() {
    let mut w = assemble("bound", BASE);
    // The assembler sets the bound one past the largest id; lower it.
    w[3] -= 3;
    let (_, reason) = invalid_reason(refused("bound", &w));
    assert!(reason.contains("outside the header's id bound"), "{reason}");
}

#[test]
fn an_id_defined_twice() {
    let mut w = assemble("twice", BASE);
    // %uint_2 = OpConstant %uint 2 takes the id of %float.
    let float = find(&w, 22)[0];
    let constant = find(&w, 43)[0];
    w[constant + 2] = w[float + 1];
    let (instruction, reason) = invalid_reason(refused("twice", &w));
    assert_eq!(instruction, "OpConstant");
    assert!(reason.contains("already defined"), "{reason}");
}

#[test]
fn a_struct_that_contains_itself() {
    let w = assemble(
        "self",
        &base_with(
            "%Block = OpTypeStruct %vec4 %arr",
            "%Block = OpTypeStruct %vec4 %Block",
        ),
    );
    let (instruction, reason) = invalid_reason(refused("self", &w));
    assert_eq!(instruction, "OpTypeStruct");
    assert!(reason.contains("contains itself"), "{reason}");
    // Through another type: an array of the struct inside the struct.
    let w = assemble(
        "cycle",
        &base_with(
            "%arr = OpTypeArray %vec4 %uint_2",
            "%arr = OpTypeArray %Block %uint_2",
        ),
    );
    let (_, reason) = invalid_reason(refused("cycle", &w));
    assert!(reason.contains("before it is declared"), "{reason}");
}

#[test]
fn types_nested_too_deep() {
    // A chain of structs, each holding the previous one.
    let nest = |depth: u32| {
        let mut types = String::from("%s0 = OpTypeStruct %vec4\n");
        for i in 1..depth {
            types.push_str(&format!("%s{i} = OpTypeStruct %s{}\n", i - 1));
        }
        let top = depth - 1;
        base_with(
            "%Block = OpTypeStruct %vec4 %arr",
            &format!("{types}%Block = OpTypeStruct %vec4 %s{top}"),
        )
        .replace(
            "OpMemberDecorate %Block 1 Offset 16",
            &(0..depth)
                .map(|i| format!("OpMemberDecorate %s{i} 0 Offset 0\n"))
                .collect::<String>(),
        )
        .replace(
            "OpDecorate %Block Block",
            "OpDecorate %Block Block\nOpMemberDecorate %Block 1 Offset 16",
        )
    };
    // Well inside the limit: accepted, as spirv-val accepts it.
    let w = assemble("shallow", &nest(8));
    assert!(spirv_val_accepts("shallow", &w));
    reflect(&w, "shallow").unwrap();
    // Structs nest as deep as SPIR-V allows (255), and no deeper: spirv-val
    // refuses 256, and so does reflection, saying so.
    let w = assemble("structs-255", &nest(MAX_STRUCT_DEPTH - 1));
    reflect(&w, "structs-255").unwrap();
    let w = assemble("structs-256", &nest(MAX_STRUCT_DEPTH + 1));
    match reflect(&w, "structs-256") {
        Err(Error::Reflect(e)) => {
            let (_, reason) = invalid_reason(*e);
            assert!(reason.contains("SPIR-V allows at most 255"), "{reason}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    // Arrays nest deeper (spirv-val has no limit for them): 61 and 2,500
    // deep reflect, past MAX_TYPE_DEPTH is a resource limit that says so
    // and does not claim spirv-val refuses the module.
    let arrays = |depth: u32| {
        let mut types = String::from("%a0 = OpTypeArray %vec4 %uint_2\n");
        for i in 1..depth {
            types.push_str(&format!("%a{i} = OpTypeArray %a{} %uint_2\n", i - 1));
        }
        let top = depth - 1;
        base_with(
            "%Block = OpTypeStruct %vec4 %arr",
            &format!("{types}%Block = OpTypeStruct %vec4 %a{top}"),
        )
    };
    for depth in [61, 2500] {
        let name = format!("arrays-{depth}");
        let w = assemble(&name, &arrays(depth));
        let started = std::time::Instant::now();
        reflect(&w, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
        eprintln!("{name}: reflected in {:?}", started.elapsed());
    }
    let w = assemble("arrays-deep", &arrays(MAX_TYPE_DEPTH + 1));
    match reflect(&w, "arrays-deep") {
        Err(Error::Reflect(e)) => {
            let text = e.to_string();
            assert!(
                matches!(*e, lanterna::ReflectError::TooDeep { .. })
                    && text.contains("resource limit")
                    && !text.contains("spirv-val refuses"),
                "{text}"
            );
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn vectors_and_matrices_of_no_size_spirv_has() {
    let w = assemble(
        "vec5",
        &base_with(
            "%vec4 = OpTypeVector %float 4",
            "%vec4 = OpTypeVector %float 5",
        ),
    );
    let (instruction, reason) = invalid_reason(refused("vec5", &w));
    assert_eq!(instruction, "OpTypeVector");
    assert!(reason.contains("5 components"), "{reason}");
    let w = assemble(
        "mat1",
        &base_with(
            "%uint = OpTypeInt 32 0",
            "%uint = OpTypeInt 32 0\n%mat = OpTypeMatrix %vec4 1",
        )
        .replace(
            "OpCapability Shader",
            "OpCapability Shader\nOpCapability Matrix",
        ),
    );
    let (instruction, reason) = invalid_reason(refused("mat1", &w));
    assert_eq!(instruction, "OpTypeMatrix");
    assert!(reason.contains("1 columns"), "{reason}");
}

#[test]
fn a_zero_array_stride() {
    let w = assemble("stride", &base_with("ArrayStride 16", "ArrayStride 0"));
    let (instruction, reason) = invalid_reason(refused("stride", &w));
    assert_eq!(instruction, "OpDecorate");
    assert!(reason.contains("ArrayStride 0"), "{reason}");
}

#[test]
fn two_inputs_at_one_location() {
    let w = assemble(
        "location",
        &base_with("OpDecorate %col Location 1", "OpDecorate %col Location 0"),
    );
    let reason = interface_reason(refused("location", &w));
    assert!(
        reason.contains("'inPosition' (location 0) and 'inColor' (location 0) share location 0"),
        "{reason}"
    );
    // Different components of one location are fine (spirv-val agrees).
    let split = BASE
        .replace(
            "%p_in = OpTypePointer Input %vec4",
            "%p_in = OpTypePointer Input %vec4\n%p_in_f = OpTypePointer Input %float",
        )
        .replace(
            "%col = OpVariable %p_in Input",
            "%col = OpVariable %p_in_f Input",
        )
        .replace(
            "%pos = OpVariable %p_in Input",
            "%pos = OpVariable %p_in_f Input",
        )
        .replace(
            "%v = OpLoad %vec4 %pos\n               OpStore %out %v",
            "%v = OpLoad %float %pos",
        )
        .replace(
            "OpDecorate %col Location 1",
            "OpDecorate %col Location 0\nOpDecorate %col Component 1",
        );
    let w = assemble("components", &split);
    assert!(spirv_val_accepts("components", &w));
    reflect(&w, "components").unwrap();
}

#[test]
fn overlapping_block_members() {
    let w = assemble(
        "overlap",
        &base_with(
            "OpMemberDecorate %Block 1 Offset 16",
            "OpMemberDecorate %Block 1 Offset 0",
        ),
    );
    let reason = interface_reason(refused("overlap", &w));
    assert!(
        reason.contains("member 'tint' (bytes 0..16) overlaps member 'rows' (from byte 0)"),
        "{reason}"
    );
}

/// spirv-val accepts any `LocalSize`; the device's limits decide, and the
/// compute pipeline checks them (after specialization) before the driver
/// sees the size: 0, 2^32 − 1, and too many invocations in all.
#[test]
fn workgroup_sizes_past_the_device_limits() {
    let compute = |x: u32, y: u32| {
        format!(
            r#"
               OpCapability Shader
               OpMemoryModel Logical GLSL450
               OpEntryPoint GLCompute %main "main"
               OpExecutionMode %main LocalSize {x} {y} 1
       %void = OpTypeVoid
         %fn = OpTypeFunction %void
       %main = OpFunction %void None %fn
      %entry = OpLabel
               OpReturn
               OpFunctionEnd
"#
        )
    };
    try_with_context(Validation::Sync, |ctx| {
        let limits = ctx.device_info().limits;
        let max = limits.max_compute_work_group_size;
        let fine = assemble("wg-fine", &compute(8, 8));
        let shader = ShaderModule::new(ctx, "wg-fine", &fine)?;
        assert_eq!(
            ComputePipeline::new(ctx, "fine", &shader)?.workgroup_size(),
            [8, 8, 1]
        );
        // Each side within the limits, their product past them.
        let square = (limits.max_compute_work_group_invocations as f64).sqrt() as u32 + 1;
        assert!(square <= max[0] && square <= max[1]);
        for (name, x, y) in [
            ("wg-zero", 0, 1),
            ("wg-huge", u32::MAX, 1),
            ("wg-past-x", max[0] + 1, 1),
            ("wg-invocations", square, square),
        ] {
            let w = assemble(name, &compute(x, y));
            assert!(spirv_val_accepts(name, &w), "{name}");
            let shader = ShaderModule::new(ctx, name, &w)?;
            match ComputePipeline::new(ctx, name, &shader) {
                Err(Error::Interface(e)) => match *e {
                    InterfaceError::WorkgroupSize { size, .. } => assert_eq!(size, [x, y, 1]),
                    other => panic!("{name}: {other:?}"),
                },
                Err(other) => panic!("{name}: {other}"),
                Ok(_) => panic!("{name}: a pipeline of workgroup {x}x{y}"),
            }
        }
        Ok(())
    })
    .unwrap();
}

/// `OpSpecConstantOp` may compute only the opcodes SPIR-V lists for it;
/// another one (here OpConstant, from a cargo fuzz find) made the id
/// check's parser panic.
#[test]
fn a_spec_constant_op_of_an_opcode_spirv_does_not_allow() {
    let text = base_with(
        "%uint_2 = OpConstant %uint 2",
        "%uint_2 = OpConstant %uint 2\n%sum = OpSpecConstantOp %uint IAdd %uint_2 %uint_2",
    );
    let mut w = assemble("specop", &text);
    assert!(spirv_val_accepts("specop", &w));
    reflect(&w, "specop").unwrap();
    let at = find(&w, 52)[0];
    w[at + 3] = 43; // OpConstant
    match refused("specop-bad", &w) {
        ReflectError::Malformed { reason, .. } => {
            assert!(reason.contains("does not allow"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

/// Two spec-invalid modules reflection accepted (issue 34), refused as
/// spirv-val refuses them: a constant composite that holds itself, and a
/// block member at Offset 0xFFFFFFFF.
#[test]
fn a_constant_holding_itself_and_a_member_past_4_gib() {
    let w = assemble(
        "self-constant",
        &base_with(
            "%uint_2 = OpConstant %uint 2",
            "%uint_2 = OpConstant %uint 2\n%self = OpConstantComposite %vec4 %self %self %self %self",
        ),
    );
    let (instruction, reason) = invalid_reason(refused("self-constant", &w));
    assert_eq!(instruction, "OpConstantComposite");
    assert!(reason.contains("before it is defined"), "{reason}");
    let w = assemble(
        "far-offset",
        &BASE.replace(
            "OpMemberDecorate %Block 1 Offset 16",
            "OpMemberDecorate %Block 1 Offset 4294967295",
        ),
    );
    let e = refused("far-offset", &w).to_string();
    assert!(e.contains("no member fits below 4 GiB"), "{e}");
}

/// A compute module with a location output (valid SPIR-V) and, from SPIR-V
/// 1.4, the same output listed three times in its interface (spirv-val
/// refuses that): the repeats are refused by reflection, the output by the
/// compute pipeline (issue 34).
#[test]
fn a_repeated_interface_and_a_compute_shader_with_outputs() {
    let compute = |interface: &str| {
        format!(
            "OpCapability Shader\nOpMemoryModel Logical GLSL450\n\
             OpEntryPoint GLCompute %main \"main\" {interface}\n\
             OpExecutionMode %main LocalSize 1 1 1\nOpDecorate %out Location 0\n\
             %void = OpTypeVoid\n%fn = OpTypeFunction %void\n%float = OpTypeFloat 32\n\
             %vec4 = OpTypeVector %float 4\n%p_out = OpTypePointer Output %vec4\n\
             %out = OpVariable %p_out Output\n%main = OpFunction %void None %fn\n\
             %entry = OpLabel\nOpReturn\nOpFunctionEnd\n"
        )
    };
    let assemble_as = |name: &str, text: &str, env: &str| {
        let dir = scratch(name);
        let (src, out) = (dir.join("m.spvasm"), dir.join("m.spv"));
        std::fs::write(&src, text).unwrap();
        assert!(Command::new("spirv-as")
            .args(["--target-env", env])
            .arg(&src)
            .arg("-o")
            .arg(&out)
            .status()
            .unwrap()
            .success());
        let bytes = std::fs::read(&out).unwrap();
        bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect::<Vec<u32>>()
    };
    let repeated = assemble_as("repeated-1.4", &compute("%out %out %out"), "spv1.4");
    match reflect(&repeated, "repeated-1.4") {
        Err(Error::Reflect(e)) => {
            let (instruction, reason) = invalid_reason(*e);
            assert_eq!(instruction, "OpEntryPoint");
            assert!(
                reason.contains("lists %") && reason.contains("twice"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Before 1.4 the interface lists inputs and outputs only, and a repeat
    // is allowed: reflected.
    let words = assemble_as("repeated-1.0", &compute("%out %out"), "spv1.0");
    reflect(&words, "repeated-1.0").unwrap();
    try_with_context(Validation::Sync, |ctx| {
        let module = ShaderModule::new(ctx, "outputs.comp", &words)?;
        match ComputePipeline::new(ctx, "outputs", &module) {
            Err(Error::Interface(e)) => {
                let text = e.to_string();
                assert!(
                    text.contains("compute shader 'outputs.comp' declares the output Location[0]"),
                    "{text}"
                );
            }
            other => panic!("{:?}", other.map(|_| ())),
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}
