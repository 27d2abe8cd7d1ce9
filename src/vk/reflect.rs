//! What a SPIR-V module reads from descriptor sets, and the locations of its inputs and
//! outputs, read from its decorations: enough to check a shader against the pipeline layout
//! it is given, and a fragment shader against the stage before it, before the driver sees
//! them. A shader edited through `LAMINA_GLSL_DIR` whose binding numbers no longer match
//! `bindings.glsl` would otherwise be a validation error and, on lavapipe, a crash; one that
//! reads an input location nothing writes, a validation error and undefined values.

use super::descriptor::BindingKind;

/// One descriptor a module's entry point uses: its set, binding and kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Used {
    pub set: u32,
    pub binding: u32,
    pub kind: BindingKind,
}

const OP_ENTRY_POINT: u32 = 15;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_STRUCT: u32 = 30;
const OP_CONSTANT: u32 = 43;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const DECORATION_BUFFER_BLOCK: u32 = 3;
const DECORATION_LOCATION: u32 = 30;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_INPUT: u32 = 1;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_OUTPUT: u32 = 3;
const STORAGE_STORAGE_BUFFER: u32 = 12;

/// The instructions of `spirv` after its header: each opcode and its operand words, or
/// `None` where an instruction's word count is zero or runs past the end.
fn instructions(spirv: &[u32]) -> Option<Vec<(u32, &[u32])>> {
    let mut out = Vec::new();
    let mut at = 5;
    while at < spirv.len() {
        let (count, op) = ((spirv[at] >> 16) as usize, spirv[at] & 0xffff);
        if count == 0 {
            return None;
        }
        out.push((op, spirv.get(at + 1..at + count)?));
        at += count;
    }
    Some(out)
}

/// The interface ids an `OpEntryPoint`'s operands list: after the execution model, the
/// function id and the nul-terminated name.
fn entry_interface(operands: &[u32]) -> Option<&[u32]> {
    let name = operands.get(2..)?;
    let name_words = name.iter().position(|w| w.to_le_bytes().contains(&0))? + 1;
    name.get(name_words..)
}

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
    for (op, words) in instructions(spirv)? {
        match op {
            OP_ENTRY_POINT if version >= 0x0001_0400 => {
                interface.get_or_insert_with(HashSet::new).extend(entry_interface(words)?);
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

/// The locations a module's entry point reads and writes: each input and output variable
/// with a `Location` decoration, as the range of locations its type takes (built-ins have
/// none, and are not listed).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Interface {
    pub inputs: Vec<std::ops::Range<u32>>,
    pub outputs: Vec<std::ops::Range<u32>>,
}

/// A type, as far as the locations it takes go.
enum Ty {
    /// A scalar of this many bits.
    Scalar(u32),
    Vector(u32, u32),
    Matrix(u32, u32),
    /// Element type and the id of the constant holding the length.
    Array(u32, u32),
    Struct(Vec<u32>),
}

/// The interface of `spirv`'s entry points ([`Interface`]), or `None` where the module is
/// not well-formed enough to tell.
pub(crate) fn interface(spirv: &[u32]) -> Option<Interface> {
    use std::collections::{HashMap, HashSet};
    let mut listed: HashSet<u32> = HashSet::new();
    let (mut types, mut constants, mut location) = (HashMap::new(), HashMap::new(), HashMap::new());
    let mut pointee: HashMap<u32, u32> = HashMap::new();
    let mut variables: Vec<(u32, u32, u32)> = Vec::new(); // (id, pointer type, storage class)
    for (op, words) in instructions(spirv)? {
        match (op, words) {
            (OP_ENTRY_POINT, _) => listed.extend(entry_interface(words)?),
            (OP_TYPE_INT | OP_TYPE_FLOAT, [id, bits, ..]) => {
                types.insert(*id, Ty::Scalar(*bits));
            }
            (OP_TYPE_VECTOR, [id, component, n]) => {
                types.insert(*id, Ty::Vector(*component, *n));
            }
            (OP_TYPE_MATRIX, [id, column, n]) => {
                types.insert(*id, Ty::Matrix(*column, *n));
            }
            (OP_TYPE_ARRAY, [id, element, length]) => {
                types.insert(*id, Ty::Array(*element, *length));
            }
            (OP_TYPE_STRUCT, [id, members @ ..]) => {
                types.insert(*id, Ty::Struct(members.to_vec()));
            }
            (OP_CONSTANT, [_, id, value, ..]) => {
                constants.insert(*id, *value);
            }
            (OP_TYPE_POINTER, [id, _, target]) => {
                pointee.insert(*id, *target);
            }
            (OP_VARIABLE, [pointer, id, storage, ..]) => variables.push((*id, *pointer, *storage)),
            (OP_DECORATE, [id, DECORATION_LOCATION, value]) => {
                location.insert(*id, *value);
            }
            _ => {}
        }
    }
    // Locations a type takes: one a scalar, vector or matrix column (two a 64-bit vector of
    // three or four), an array's elements and a struct's members one after another.
    fn span(types: &HashMap<u32, Ty>, constants: &HashMap<u32, u32>, ty: u32, depth: u32) -> Option<u32> {
        if depth > 16 {
            return None;
        }
        Some(match types.get(&ty)? {
            Ty::Scalar(_) => 1,
            Ty::Vector(component, n) => match types.get(component)? {
                Ty::Scalar(64) if *n > 2 => 2,
                _ => 1,
            },
            Ty::Matrix(column, n) => n.checked_mul(span(types, constants, *column, depth + 1)?)?,
            Ty::Array(element, length) => {
                constants.get(length)?.checked_mul(span(types, constants, *element, depth + 1)?)?
            }
            Ty::Struct(members) => {
                members.iter().try_fold(0u32, |sum, m| sum.checked_add(span(types, constants, *m, depth + 1)?))?
            }
        })
    }
    let mut out = Interface::default();
    for (id, pointer, storage) in variables {
        let (Some(&first), true) = (location.get(&id), listed.contains(&id)) else { continue };
        let taken = span(&types, &constants, *pointee.get(&pointer)?, 0)?;
        let range = first..first.checked_add(taken)?;
        match storage {
            STORAGE_INPUT => out.inputs.push(range),
            STORAGE_OUTPUT => out.outputs.push(range),
            _ => {}
        }
    }
    Some(out)
}

/// The first location `fragment` reads that `before` (the last stage before rasterisation)
/// does not write.
pub(crate) fn unwritten_input(before: &Interface, fragment: &Interface) -> Option<u32> {
    fragment.inputs.iter().flat_map(|r| r.clone()).find(|l| !before.outputs.iter().any(|o| o.contains(l)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compile(kind: shaderc::ShaderKind, source: &str) -> Vec<u32> {
        let compiler = shaderc::Compiler::new().unwrap();
        compiler.compile_into_spirv(source, kind, "test.glsl", "main", None).unwrap().as_binary().to_vec()
    }

    #[test]
    fn locations_are_read_with_the_span_of_their_types() {
        let vs = compile(
            shaderc::ShaderKind::Vertex,
            "#version 450
            layout(location = 0) in vec3 position;
            layout(location = 0) out vec2 uv;
            layout(location = 1) out mat3 frame;
            layout(location = 4) flat out vec4 lights[3];
            void main() { uv = position.xy; frame = mat3(1.0); lights[2] = vec4(1.0); gl_Position = vec4(position, 1.0); }",
        );
        let vs = interface(&vs).unwrap();
        assert_eq!(vs.inputs, vec![0..1]);
        let mut outputs = vs.outputs.clone();
        outputs.sort_by_key(|r| r.start);
        assert_eq!(outputs, vec![0..1, 1..4, 4..7]);
        let fs = |declared: &str, read: &str| {
            let source = format!(
                "#version 450
                {declared}
                layout(location = 0) out vec4 color;
                void main() {{ color = {read}; }}"
            );
            interface(&compile(shaderc::ShaderKind::Fragment, &source)).unwrap()
        };
        let matching = fs("layout(location = 0) in vec2 uv; layout(location = 6) flat in vec4 l;", "vec4(uv, l.xy)");
        assert_eq!(matching.outputs, vec![0..1]);
        assert_eq!(unwritten_input(&vs, &matching), None);
        let moved = fs("layout(location = 7) in vec2 uv;", "vec4(uv, 0.0, 1.0)");
        assert_eq!(unwritten_input(&vs, &moved), Some(7));
        let overlong = fs("layout(location = 4) flat in vec4 l[4];", "l[3]");
        assert_eq!(unwritten_input(&vs, &overlong), Some(7));
    }
}
