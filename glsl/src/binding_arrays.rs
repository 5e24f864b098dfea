//! Descriptor arrays in GLSL: `uniform texture2D textures[]` (or `[N]`) and
//! `uniform sampler samplers[]`. naga's GLSL front end parses them as
//! plain arrays of images and samplers, which its validator refuses; this
//! pass retypes each such global as what it is, a binding array, so that
//! a bindless shader (a heap of textures indexed by a material's number)
//! can be written in GLSL. `nonuniformEXT(i)` is accepted too: naga
//! decorates every index its uniformity analysis finds non-uniform
//! `NonUniform` itself, so the qualifier is dropped before parsing (the
//! same width of blanks in its place, so columns stay right).

/// The source with every `nonuniformEXT(` as blanks and a `(` (naga has no
/// such function; it decides `NonUniform` itself), or `None` when there is
/// none.
pub(crate) fn drop_nonuniform(source: &str) -> Option<String> {
    const CALL: &str = "nonuniformEXT(";
    source
        .contains(CALL)
        .then(|| source.replace(CALL, &format!("{}(", " ".repeat(CALL.len() - 1))))
}

/// Retypes every uniform global that is an array of images or samplers as
/// a binding array of the same size (runtime-sized for `[]`) in the handle
/// space, where naga keeps images and samplers. The array type's handle is
/// replaced in place (so no invalid type is left behind), and each load of
/// an element becomes the element access itself: an image or a sampler is
/// a handle, used without a load.
pub(crate) fn retype(module: &mut naga::Module) {
    let mut retyped = Vec::new();
    for (global, var) in module.global_variables.iter_mut() {
        if var.space != naga::AddressSpace::Uniform {
            continue;
        }
        let ty = &module.types[var.ty];
        let (naga::TypeInner::Array { base, size, .. }
        | naga::TypeInner::BindingArray { base, size }) = ty.inner
        else {
            continue;
        };
        if !matches!(
            module.types[base].inner,
            naga::TypeInner::Image { .. } | naga::TypeInner::Sampler { .. }
        ) {
            continue;
        }
        let binding_array = naga::Type {
            name: ty.name.clone(),
            inner: naga::TypeInner::BindingArray { base, size },
        };
        // An arena holds each type once: two arrays of one type share one
        // handle, retyped the first time.
        if module.types.get(&binding_array).is_none() {
            module.types.replace(var.ty, binding_array);
        }
        var.space = naga::AddressSpace::Handle;
        retyped.push(global);
    }
    if retyped.is_empty() {
        return;
    }
    for (_, f) in module.functions.iter_mut() {
        unload(&mut f.expressions, &retyped);
    }
    for e in &mut module.entry_points {
        unload(&mut e.function.expressions, &retyped);
    }
}

/// Each `Load` of an element of one of `globals` replaced by the element
/// access it loaded through.
fn unload(
    expressions: &mut naga::Arena<naga::Expression>,
    globals: &[naga::Handle<naga::GlobalVariable>],
) {
    let root = |expressions: &naga::Arena<naga::Expression>, mut e| loop {
        match expressions[e] {
            naga::Expression::Access { base, .. } | naga::Expression::AccessIndex { base, .. } => {
                e = base
            }
            naga::Expression::GlobalVariable(g) => return Some(g),
            _ => return None,
        }
    };
    let loads: Vec<_> = expressions
        .iter()
        .filter_map(|(h, e)| match *e {
            naga::Expression::Load { pointer } => Some((h, pointer)),
            _ => None,
        })
        .filter(|&(_, p)| root(expressions, p).is_some_and(|g| globals.contains(&g)))
        .collect();
    for (load, pointer) in loads {
        expressions[load] = expressions[pointer].clone();
    }
}

/// `OpCapability RuntimeDescriptorArray`.
const RUNTIME_DESCRIPTOR_ARRAY: u32 = 5302;
/// `OpCapability SampledImageArrayNonUniformIndexing` (images and samplers).
const SAMPLED_IMAGE_ARRAY_NON_UNIFORM_INDEXING: u32 = 5307;
/// `OpCapability ShaderNonUniform`, which naga declares when it decorates
/// an access `NonUniform`.
const SHADER_NON_UNIFORM: u32 = 5301;
/// `OpCapability`'s opcode.
const OP_CAPABILITY: u32 = 17;

/// Declares the capabilities naga's SPIR-V writer leaves out for binding
/// arrays of images and samplers, which Vulkan requires:
/// `RuntimeDescriptorArray` for a runtime-sized one, and
/// `SampledImageArrayNonUniformIndexing` where an access into one is
/// `NonUniform`. Words without such arrays are left as they are.
pub(crate) fn declare_capabilities(module: &naga::Module, words: &mut Vec<u32>) {
    let mut runtime = false;
    let mut any = false;
    for (_, var) in module.global_variables.iter() {
        if let naga::TypeInner::BindingArray { base, size } = module.types[var.ty].inner {
            if matches!(
                module.types[base].inner,
                naga::TypeInner::Image { .. } | naga::TypeInner::Sampler { .. }
            ) {
                any = true;
                runtime |= size == naga::ArraySize::Dynamic;
            }
        }
    }
    if !any || words.len() < 5 {
        return;
    }
    let declared: Vec<u32> = instructions(words)
        .filter(|&(op, at)| op == OP_CAPABILITY && words.len() > at + 1)
        .map(|(_, at)| words[at + 1])
        .collect();
    let mut missing = Vec::new();
    if runtime && !declared.contains(&RUNTIME_DESCRIPTOR_ARRAY) {
        missing.push(RUNTIME_DESCRIPTOR_ARRAY);
    }
    if declared.contains(&SHADER_NON_UNIFORM)
        && !declared.contains(&SAMPLED_IMAGE_ARRAY_NON_UNIFORM_INDEXING)
    {
        missing.push(SAMPLED_IMAGE_ARRAY_NON_UNIFORM_INDEXING);
    }
    // Capabilities come first, right after the five header words.
    let at = 5;
    for (k, cap) in missing.into_iter().enumerate() {
        words.splice(at + 2 * k..at + 2 * k, [(2 << 16) | OP_CAPABILITY, cap]);
    }
}

/// Each instruction's opcode and word position, after the header.
fn instructions(words: &[u32]) -> impl Iterator<Item = (u32, usize)> + '_ {
    let mut at = 5;
    std::iter::from_fn(move || {
        let first = *words.get(at)?;
        let (count, op) = ((first >> 16) as usize, first & 0xffff);
        if count == 0 {
            return None;
        }
        let here = at;
        at += count;
        Some((op, here))
    })
}

#[cfg(test)]
mod tests {
    use crate::{compile_glsl, ShaderStage};

    const HEAP: &str = "#version 450
#extension GL_EXT_nonuniform_qualifier : require
layout(set = 1, binding = 0) uniform texture2D textures[];
layout(set = 1, binding = 1) uniform sampler samplers[4];
layout(location = 0) flat in uint idx;
layout(location = 1) in vec2 uv;
layout(location = 0) out vec4 o;
void main() {
    o = texture(sampler2D(textures[nonuniformEXT(idx)], samplers[idx & 3u]), uv);
}";

    fn capabilities(words: &[u32]) -> Vec<u32> {
        super::instructions(words)
            .filter(|&(op, _)| op == super::OP_CAPABILITY)
            .map(|(_, at)| words[at + 1])
            .collect()
    }

    #[test]
    fn descriptor_arrays_compile_with_the_capabilities_vulkan_needs() {
        let words = compile_glsl(HEAP, ShaderStage::Fragment, "heap.frag").unwrap();
        let caps = capabilities(&words);
        for cap in [
            super::RUNTIME_DESCRIPTOR_ARRAY,
            super::SAMPLED_IMAGE_ARRAY_NON_UNIFORM_INDEXING,
            super::SHADER_NON_UNIFORM,
        ] {
            assert!(caps.contains(&cap), "capability {cap} missing: {caps:?}");
        }
        // OpTypeRuntimeArray (29) for `textures[]`, OpTypeArray (28) for
        // `samplers[4]`.
        let ops: Vec<u32> = super::instructions(&words).map(|(op, _)| op).collect();
        assert!(ops.contains(&29) && ops.contains(&28));
        // A fixed-size array alone needs no RuntimeDescriptorArray.
        let fixed = HEAP.replace("textures[]", "textures[8]");
        let caps = capabilities(&compile_glsl(&fixed, ShaderStage::Fragment, "f.frag").unwrap());
        assert!(!caps.contains(&super::RUNTIME_DESCRIPTOR_ARRAY), "{caps:?}");
        // Shaders without descriptor arrays are untouched.
        let plain =
            "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }";
        let caps = capabilities(&compile_glsl(plain, ShaderStage::Fragment, "p.frag").unwrap());
        assert!(!caps.contains(&super::SHADER_NON_UNIFORM), "{caps:?}");
    }

    #[test]
    fn an_error_after_nonuniform_keeps_its_column() {
        let bad = "#version 450\nlayout(location = 0) flat in uint i;\nvoid main() { uint j = nonuniformEXT(i) + oops; }";
        let err = compile_glsl(bad, ShaderStage::Fragment, "bad.frag").unwrap_err();
        let at = bad.lines().nth(2).unwrap().find("oops").unwrap() as u32 + 1;
        assert_eq!((err.line, err.column), (Some(3), Some(at)), "{err}");
    }
}
