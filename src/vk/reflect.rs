//! What a SPIR-V module reads from descriptor sets, read from its decorations: enough to
//! check a shader against the pipeline layout it is given before the driver sees it. A
//! shader edited through `LAMINA_GLSL_DIR` whose binding numbers no longer match
//! `bindings.glsl` would otherwise be a validation error and, on lavapipe, a crash.

use super::descriptor::BindingKind;

/// One descriptor a module's entry point uses: its set, binding and kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Used {
    pub set: u32,
    pub binding: u32,
    pub kind: BindingKind,
}

const OP_ENTRY_POINT: u32 = 15;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const DECORATION_BUFFER_BLOCK: u32 = 3;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_STORAGE_BUFFER: u32 = 12;

/// The descriptors `spirv`'s entry points use (SPIR-V 1.4 and later list every global they
/// use; before it, every descriptor the module declares), or `None` where the module is not
/// well-formed enough to tell.
pub(crate) fn descriptors(spirv: &[u32]) -> Option<Vec<Used>> {
    use std::collections::{HashMap, HashSet};
    let version = *spirv.get(1)?;
    let mut interface: Option<HashSet<u32>> = None;
    let (mut set, mut binding, mut buffer_block) = (HashMap::new(), HashMap::new(), HashSet::new());
    let mut pointee: HashMap<u32, u32> = HashMap::new(); // pointer type → the type it points at
    let mut variables: Vec<(u32, u32, u32)> = Vec::new(); // (id, pointer type, storage class)
    let mut at = 5;
    while at < spirv.len() {
        let (count, op) = ((spirv[at] >> 16) as usize, spirv[at] & 0xffff);
        if count == 0 {
            return None;
        }
        let words = spirv.get(at + 1..at + count)?;
        match op {
            OP_ENTRY_POINT if words.len() >= 2 && version >= 0x0001_0400 => {
                // Execution model, id, a nul-terminated name in words, then the interface.
                let name_words = words[2..].iter().position(|w| w.to_le_bytes().contains(&0))? + 1;
                interface.get_or_insert_with(HashSet::new).extend(&words[2 + name_words..]);
            }
            OP_TYPE_POINTER if words.len() >= 3 => {
                pointee.insert(words[0], words[2]);
            }
            OP_VARIABLE if words.len() >= 3 => variables.push((words[1], words[0], words[2])),
            OP_DECORATE if words.len() >= 2 => match (words[1], words.get(2)) {
                (DECORATION_DESCRIPTOR_SET, Some(&v)) => {
                    set.insert(words[0], v);
                }
                (DECORATION_BINDING, Some(&v)) => {
                    binding.insert(words[0], v);
                }
                (DECORATION_BUFFER_BLOCK, _) => {
                    buffer_block.insert(words[0]);
                }
                _ => {}
            },
            _ => {}
        }
        at += count;
    }
    let mut out = Vec::new();
    for (id, pointer, storage) in variables {
        let (Some(&s), Some(&b)) = (set.get(&id), binding.get(&id)) else { continue };
        if interface.as_ref().is_some_and(|used| !used.contains(&id)) {
            continue;
        }
        let kind = match storage {
            STORAGE_UNIFORM_CONSTANT => BindingKind::Texture,
            // A `Uniform` block decorated BufferBlock is the older spelling of a storage buffer.
            STORAGE_UNIFORM if pointee.get(&pointer).is_some_and(|t| buffer_block.contains(t)) => BindingKind::Storage,
            STORAGE_UNIFORM => BindingKind::Uniform,
            STORAGE_STORAGE_BUFFER => BindingKind::Storage,
            _ => continue,
        };
        out.push(Used { set: s, binding: b, kind });
    }
    Some(out)
}
