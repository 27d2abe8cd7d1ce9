//! A parallel reader for the OBJ files that big meshes come in, giving exactly what tobj gives.
//!
//! tobj reads a line at a time on one thread, splits every line into `&str` words and keeps
//! each face as a 104-byte enum until its model ends: on a million-triangle scan that is most
//! of the load (1.1 s of 1.4 s; this reader takes 0.31 s on two cores) and a large share of
//! the peak memory. This reader takes the
//! file in blocks, splits each block at line ends into one piece per core, and tokenises the
//! pieces in parallel into flat arrays (a face corner is three `u32`s); the cheap sequential
//! part that is left (the `mtllib` and `usemtl` bookkeeping and the per-model vertex
//! de-duplication) follows tobj's rules step for step, so the models are identical, float
//! for float and index for index, to what `tobj::load_obj_buf` returns with
//! `triangulate` and `single_index` (tests compare them).
//!
//! It covers what such files hold: `v` with three numbers, `vt`, `vn`, faces of three or
//! more corners with positive indices that point backwards, `o`, `g`, `usemtl`, `mtllib`,
//! comments and every statement tobj ignores. Anything else (text that is not ASCII, vertex
//! colours or `w`, negative or forward indices, `l` statements, points, a bare `usemtl`, a
//! number that does not parse or is not finite) makes it step aside before it has called the
//! material loader, and the caller reads the file through tobj, whose line-by-line path words
//! the errors and smooths over the exporters' habits ([`super::text`]).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::io::Read;
use std::path::Path;

use rayon::prelude::*;

/// Bytes read per block: each is cut at its last line end and split among the cores.
const BLOCK: usize = 8 << 20;

/// A corner's attribute that the face does not give (`v//vn`, `v/vt`, `v`).
const MISSING: u32 = u32::MAX;

/// Why the fast reader stepped aside: the file needs tobj's own path.
#[derive(Debug)]
pub(super) struct Unsupported;

/// What a statement between faces does to tobj's model bookkeeping, at corner `at`.
#[derive(Debug)]
enum Event {
    /// `o` or `g`: the name as tobj takes it.
    Group(String),
    /// `usemtl` with its name.
    UseMaterial(String),
    /// `mtllib` with its file name.
    MaterialLibrary(String),
}

/// The file's statements in flat arrays: every attribute in file order, every face corner
/// (fan-triangulated as tobj does, zero-based, [`MISSING`] where absent) and the events with
/// the corner they come before.
#[derive(Default)]
struct Statements {
    positions: Vec<f32>,
    texcoords: Vec<f32>,
    normals: Vec<f32>,
    corners: Vec<[u32; 3]>,
    events: Vec<(usize, Event)>,
}

/// One piece's statements, and how far its faces reach ahead of what the piece itself has
/// defined by then (an index must point at something defined before its face, possibly in an
/// earlier piece: checked when the pieces are joined).
#[derive(Default)]
struct Piece {
    st: Statements,
    /// Per attribute (v, vt, vn): the largest `index + 1 - defined so far in this piece`.
    reach: [i64; 3],
}

/// What the fast reader gives: tobj's models, and the names `usemtl` gives that no library
/// defines.
pub(super) type Loaded = (Vec<tobj::Model>, Vec<String>);

/// Reads `path` as tobj would with `triangulate` and `single_index` (points and lines
/// ignored), calling `load_mtl` for each `mtllib` in order, as tobj does; or says
/// [`Unsupported`] before calling it at all. With the models come the names `usemtl` gives
/// that no library loaded before it defines, in order, each once (tobj draws their faces
/// with no material).
pub(super) fn load(
    path: &Path,
    mut load_mtl: impl FnMut(&Path) -> tobj::MTLLoadResult,
) -> Result<Option<Loaded>, std::io::Error> {
    let Ok(st) = read(path)? else { return Ok(None) };
    Ok(Some(models(st, &mut load_mtl)))
}

/// The statements of the whole file, or [`Unsupported`].
fn read(path: &Path) -> Result<Result<Statements, Unsupported>, std::io::Error> {
    let mut file = std::fs::File::open(path)?;
    let pieces = rayon::current_num_threads().max(1);
    let mut st = Statements::default();
    let mut buf: Vec<u8> = Vec::with_capacity(BLOCK + (1 << 16));
    let mut first = true;
    loop {
        let n = (&mut file).take(BLOCK as u64).read_to_end(&mut buf)?;
        let end_of_file = n == 0;
        if first {
            first = false;
            if buf.starts_with(&[0xEF, 0xBB, 0xBF]) {
                buf.drain(..3);
            }
        }
        // Complete lines only, unless the file has ended.
        let cut = if end_of_file { buf.len() } else { buf.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) };
        if cut > 0 {
            let text = std::str::from_utf8(&buf[..cut]).ok().filter(|t| t.is_ascii());
            let Some(text) = text else { return Ok(Err(Unsupported)) };
            let parsed: Vec<Result<Piece, Unsupported>> =
                split_lines(text, pieces).into_par_iter().map(parse).collect();
            for piece in parsed {
                let Ok(piece) = piece else { return Ok(Err(Unsupported)) };
                if append(&mut st, piece).is_err() {
                    return Ok(Err(Unsupported));
                }
            }
            buf.drain(..cut);
        }
        if end_of_file {
            return Ok(Ok(st));
        }
    }
}

/// `text` cut into up to `n` pieces of whole lines, in order.
fn split_lines(text: &str, n: usize) -> Vec<&str> {
    let mut out = Vec::with_capacity(n);
    let mut rest = text;
    for k in (1..n).rev() {
        let target = rest.len() / (k + 1);
        let Some(i) = rest.as_bytes()[target..].iter().position(|&b| b == b'\n') else { break };
        let (a, b) = rest.split_at(target + i + 1);
        out.push(a);
        rest = b;
    }
    out.push(rest);
    out
}

/// Adds a piece's statements after those before it: indices are already absolute (they are
/// positive), so only the events' corner numbers move, and the piece's reach is checked
/// against what the earlier pieces defined.
fn append(st: &mut Statements, mut piece: Piece) -> Result<(), Unsupported> {
    let defined = [st.positions.len() / 3, st.texcoords.len() / 2, st.normals.len() / 3];
    if piece.reach.iter().zip(defined).any(|(&r, d)| r > d as i64) {
        return Err(Unsupported);
    }
    let base = st.corners.len();
    st.positions.append(&mut piece.st.positions);
    st.texcoords.append(&mut piece.st.texcoords);
    st.normals.append(&mut piece.st.normals);
    st.corners.append(&mut piece.st.corners);
    st.events.extend(piece.st.events.into_iter().map(|(at, e)| (at + base, e)));
    Ok(())
}

/// The characters tobj's `split_whitespace` splits at, in ASCII text.
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\x0B' | b'\x0C' | b'\r')
}

/// The words of an ASCII line, as `str::split_whitespace` gives them (a scan of bytes: the
/// text is ASCII, so every byte is a character boundary).
fn words(line: &str) -> impl Iterator<Item = &str> {
    let bytes = line.as_bytes();
    let mut at = 0;
    std::iter::from_fn(move || {
        while at < bytes.len() && is_space(bytes[at]) {
            at += 1;
        }
        let start = at;
        while at < bytes.len() && !is_space(bytes[at]) {
            at += 1;
        }
        (at > start).then(|| &line[start..at])
    })
}

/// Tokenises one piece of whole lines.
fn parse(text: &str) -> Result<Piece, Unsupported> {
    let mut p = Piece { reach: [i64::MIN; 3], ..Default::default() };
    let mut face: Vec<[u32; 3]> = Vec::with_capacity(8);
    // `str::lines` ends lines where tobj's `BufRead::lines` does (at `\n`, dropping one `\r`).
    for line in text.lines() {
        let mut w = words(line);
        let Some(keyword) = w.next() else { continue };
        match keyword {
            "v" => {
                floats(&mut w, 3, &mut p.st.positions)?;
                if w.next().is_some() {
                    return Err(Unsupported); // a `w` or vertex colours: tobj's path
                }
            }
            "vt" => floats(&mut w, 2, &mut p.st.texcoords)?,
            "vn" => floats(&mut w, 3, &mut p.st.normals)?,
            "f" => {
                face.clear();
                let defined = [p.st.positions.len() / 3, p.st.texcoords.len() / 2, p.st.normals.len() / 3];
                for corner in w {
                    let c = corner_indices(corner)?;
                    for k in 0..3 {
                        if c[k] != MISSING {
                            p.reach[k] = p.reach[k].max(i64::from(c[k]) + 1 - defined[k] as i64);
                        }
                    }
                    face.push(c);
                }
                if face.len() < 3 {
                    return Err(Unsupported); // a point or a line, which tobj drops: its path
                }
                for i in 2..face.len() {
                    p.st.corners.extend_from_slice(&[face[0], face[i - 1], face[i]]);
                }
            }
            "l" => return Err(Unsupported),
            // tobj takes the name as the line after its first character, trimmed.
            "o" | "g" => {
                let name = line[1..].trim();
                let name = if name.is_empty() { "unnamed_object" } else { name };
                p.st.events.push((p.st.corners.len(), Event::Group(name.to_owned())));
            }
            "usemtl" | "mtllib" => {
                let name = line.split_once(' ').unwrap_or_default().1.trim().to_owned();
                let event = match keyword {
                    // A bare `usemtl` (no word after it, whatever tobj would take as the
                    // name of an indented one): `ObjStream` names it, tobj's path is needed.
                    "usemtl" if name.is_empty() || w.next().is_none() => return Err(Unsupported),
                    "usemtl" => Event::UseMaterial(name),
                    _ => Event::MaterialLibrary(name),
                };
                p.st.events.push((p.st.corners.len(), event));
            }
            // Comments, `s`, `vp`, `p`, free-form geometry: tobj ignores them too.
            _ => {}
        }
    }
    Ok(p)
}

/// Appends the next `n` words as finite floats, parsed as tobj parses them.
fn floats<'a>(w: &mut impl Iterator<Item = &'a str>, n: usize, out: &mut Vec<f32>) -> Result<(), Unsupported> {
    for _ in 0..n {
        let x: f32 = w.next().and_then(|s| s.parse().ok()).ok_or(Unsupported)?;
        if !x.is_finite() {
            return Err(Unsupported);
        }
        out.push(x);
    }
    Ok(())
}

/// `v`, `v/vt`, `v//vn` or `v/vt/vn` with positive one-based indices, zero-based.
fn corner_indices(s: &str) -> Result<[u32; 3], Unsupported> {
    let mut out = [MISSING; 3];
    let mut k = 0;
    // Positive only: digits (no sign), at most u32::MAX - 1 once made zero-based.
    let mut value: Option<u64> = None;
    let mut end = |k: usize, value: &mut Option<u64>| -> Result<(), Unsupported> {
        if let Some(v) = value.take() {
            if v == 0 || v >= u64::from(u32::MAX) {
                return Err(Unsupported);
            }
            out[k] = v as u32 - 1;
        }
        Ok(())
    };
    for b in s.bytes() {
        match b {
            b'0'..=b'9' => {
                let v = value.unwrap_or(0) * 10 + u64::from(b - b'0');
                value = Some(v.min(u64::from(u32::MAX)));
            }
            b'/' if k < 2 => {
                end(k, &mut value)?;
                k += 1;
            }
            _ => return Err(Unsupported),
        }
    }
    end(k, &mut value)?;
    if out[0] == MISSING {
        return Err(Unsupported);
    }
    Ok(out)
}

/// tobj's model bookkeeping over the statements: `o`/`g` ends the model being read when it
/// has faces, so does a `usemtl` that changes the material; the last model always ends (with
/// or without faces); each `mtllib` is loaded where it stands and its names offset by the
/// materials before it.
fn models(st: Statements, load_mtl: &mut impl FnMut(&Path) -> tobj::MTLLoadResult) -> (Vec<tobj::Model>, Vec<String>) {
    let mut out = Vec::new();
    let mut unknown: Vec<String> = Vec::new();
    let mut names: HashMap<String, usize> = HashMap::new();
    let mut material_count = 0usize;
    let (mut name, mut material): (String, Option<usize>) = ("unnamed_object".into(), None);
    let mut start = 0usize;
    let finish = |out: &mut Vec<tobj::Model>, name: &str, material, range: std::ops::Range<usize>| {
        out.push(tobj::Model::new(export(&st, &st.corners[range], material), name.to_owned()));
    };
    for (at, event) in &st.events {
        match event {
            Event::Group(n) => {
                if *at > start {
                    finish(&mut out, &name, material, start..*at);
                    start = *at;
                }
                name.clone_from(n);
            }
            Event::UseMaterial(n) => {
                let new = names.get(n).copied();
                if new.is_none() && !unknown.contains(n) {
                    unknown.push(n.clone());
                }
                if new != material && *at > start {
                    finish(&mut out, &name, material, start..*at);
                    start = *at;
                }
                material = new;
            }
            Event::MaterialLibrary(file) => {
                if let Ok((materials, map)) = load_mtl(Path::new(file)) {
                    for (k, i) in map {
                        names.insert(k, i + material_count);
                    }
                    material_count += materials.len();
                }
            }
        }
    }
    finish(&mut out, &name, material, start..st.corners.len());
    (out, unknown)
}

/// One model's mesh: each distinct (v, vt, vn) corner becomes a vertex, numbered in the
/// order it first appears, as tobj's `export_faces` does.
///
/// A big model (a corner for every few positions of the file) finds a corner's vertex in a
/// table by position: most positions carry one (vt, vn) pair, so the table answers without
/// hashing, and only a position's further pairs (uv seams, creases) go to the hash map.
fn export(st: &Statements, corners: &[[u32; 3]], material_id: Option<usize>) -> tobj::Mesh {
    const NONE: u32 = u32::MAX;
    let positions = st.positions.len() / 3;
    let mut by_position: Vec<[u32; 3]> =
        if corners.len() >= positions / 4 { vec![[MISSING, MISSING, NONE]; positions] } else { Vec::new() };
    let mut index_of: HashMap<[u32; 3], u32, BuildHasherDefault<CornerHasher>> = HashMap::default();
    let mut mesh = tobj::Mesh { material_id, ..Default::default() };
    mesh.indices.reserve(corners.len());
    let mut count = 0u32;
    for c in corners {
        let [v, vt, vn] = *c;
        let found = match by_position.get_mut(v as usize) {
            Some(e) if e[2] == NONE => {
                *e = [vt, vn, count];
                None
            }
            Some(e) if e[0] == vt && e[1] == vn => Some(e[2]),
            _ => match index_of.entry(*c) {
                std::collections::hash_map::Entry::Occupied(e) => Some(*e.get()),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(count);
                    None
                }
            },
        };
        let i = found.unwrap_or_else(|| {
            let [v, vt, vn] = c.map(|i| i as usize);
            mesh.positions.extend_from_slice(&st.positions[3 * v..3 * v + 3]);
            if vt != MISSING as usize {
                mesh.texcoords.extend_from_slice(&st.texcoords[2 * vt..2 * vt + 2]);
            }
            if vn != MISSING as usize {
                mesh.normals.extend_from_slice(&st.normals[3 * vn..3 * vn + 3]);
            }
            count += 1;
            count - 1
        });
        mesh.indices.push(i);
    }
    mesh
}

/// A multiplicative hash for corner keys (the std SipHash costs more than the rest of the
/// de-duplication); the keys are file data, not an adversary's, and a bad file only slows.
#[derive(Default)]
struct CornerHasher(u64);

impl Hasher for CornerHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // A `[u32; 3]` key arrives here as its 12 bytes: taken eight at a time.
        for c in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..c.len()].copy_from_slice(c);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What lamina's other path gives for `text`: the text through `ObjStream`, then tobj
    /// with lamina's options and the loader [`library`].
    fn tobj_models(text: &str) -> Vec<tobj::Model> {
        let mut stream = super::super::text::ObjStream::new(std::io::Cursor::new(text.as_bytes()));
        tobj::load_obj_buf(&mut stream, &super::super::tobj_options(), library).unwrap().0
    }

    /// A material loader whose every library holds `LIB-a`, `LIB-b` and the material a bare
    /// `usemtl` names.
    fn library(p: &Path) -> tobj::MTLLoadResult {
        let name = p.to_string_lossy().into_owned();
        let m = |n: &str| tobj::Material { name: n.to_owned(), ..Default::default() };
        let unnamed = super::super::text::UNNAMED_MATERIAL;
        Ok((
            vec![m(&format!("{name}-a")), m(&format!("{name}-b")), m(unnamed)],
            [(format!("{name}-a"), 0), (format!("{name}-b"), 1), (unnamed.to_owned(), 2)].into(),
        ))
    }

    /// A directory of its own for each test.
    fn temp_dir(test: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("lamina-fast-obj-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn fast_models(text: &str, dir: &Path) -> Option<Vec<tobj::Model>> {
        let path = dir.join("t.obj");
        std::fs::write(&path, text).unwrap();
        load(&path, library).unwrap().map(|(models, _)| models)
    }

    fn assert_same(a: &[tobj::Model], b: &[tobj::Model], what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: model count");
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.name, y.name, "{what}");
            let (m, n) = (&x.mesh, &y.mesh);
            assert_eq!(m.material_id, n.material_id, "{what}: `{}` material", x.name);
            assert_eq!(m.indices, n.indices, "{what}: `{}` indices", x.name);
            let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&m.positions), bits(&n.positions), "{what}: `{}` positions", x.name);
            assert_eq!(bits(&m.texcoords), bits(&n.texcoords), "{what}: `{}` texcoords", x.name);
            assert_eq!(bits(&m.normals), bits(&n.normals), "{what}: `{}` normals", x.name);
            assert!(m.vertex_color.is_empty() && m.face_arities.is_empty(), "{what}");
        }
    }

    /// Files of the kinds the fast reader takes: the same models as tobj, float for float.
    #[test]
    fn the_fast_reader_gives_what_tobj_gives() {
        let dir = temp_dir("the_fast_reader_give");
        let files = [
            // A quad and a pentagon (fans), shared corners, every corner form.
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n\
             f 1/1/1 2/2/1 3/3/1 4/1/1\nf 1//1 2//1 3//1 4//1 5//1\nf 1/1 2/2 3/3\nf 1 2 3\n",
            // Groups, objects, materials switching and not switching, libraries, an unknown
            // material, comments, smoothing groups, CRLF, tabs, exponents, a group with no
            // faces, a name with spaces, `vt` with a w, the last model without faces.
            "# head\r\nmtllib lib1.mtl\r\nv 1e-3 -2.5E2 +3\r\nv\t4 5 6\nv 7 8 9\nv 1 1 1\nvt 0.25 0.75 0\n\
             o first thing\ng\nusemtl lib1.mtl-a\ns 1\nf 1 2 3\nusemtl lib1.mtl-a\nf 2 3 4\n\
             usemtl lib1.mtl-b\nf 1/1 2/1 4/1\nmtllib more.mtl\nusemtl more.mtl-b\nf 3 4 1\n\
             usemtl nowhere\nf 4 1 2\ng empty\ng   spaced  name  \nf 1 3 4\no tail\n",
            // Faces before any `o`, a file with no faces, one with no final newline.
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1",
            "v 0 0 0\n# nothing else\n",
            "",
        ];
        for (k, text) in files.iter().enumerate() {
            let fast = fast_models(text, dir.as_path()).unwrap_or_else(|| panic!("file {k} stepped aside"));
            assert_same(&fast, &tobj_models(text), &format!("file {k}"));
        }
    }

    /// A file bigger than a block, split among the cores at line ends: the same models.
    #[test]
    fn blocks_and_pieces_join_to_what_tobj_reads() {
        let dir = temp_dir("blocks_and_pieces_jo");
        let mut text = String::from("mtllib m.mtl\n");
        let n = 300_000;
        for i in 0..n {
            let t = i as f32 * 1e-3;
            text.push_str(&format!(
                "v {t} {} {}\nvt {} {}\nvn 0 0 1\n",
                t.sin(),
                t.cos(),
                t.fract(),
                (t * 3.0).fract()
            ));
            if i >= 2 {
                text.push_str(&format!("f {}/{}/{} {}/{}/{} {i}/{i}/{i}\n", i - 1, i - 1, 1, i + 1, i + 1, i + 1));
            }
            if i % 50_000 == 7 {
                text.push_str(&format!("usemtl m.mtl-{}\no part {i}\n", if i % 100_000 == 7 { "a" } else { "b" }));
            }
        }
        assert!(text.len() > BLOCK, "the test must cross a block: {} bytes", text.len());
        let fast = fast_models(&text, dir.as_path()).expect("a plain file");
        assert_same(&fast, &tobj_models(&text), "big file");
    }

    /// One statement of a generated file: what it writes, given how many positions, uvs and
    /// normals the file has defined so far.
    fn statement(kind: u8, pick: &[u32], counts: &mut [u32; 3]) -> String {
        let number = |k: usize| format!("{}", f64::from(pick[k % pick.len()]) / 7.0 - 3.0);
        let index = |k: usize, n: u32| 1 + pick[k % pick.len()] % n.max(1);
        match kind {
            0 | 1 => {
                counts[0] += 1;
                format!("v {} {} {}", number(0), number(1), number(2))
            }
            2 => {
                counts[1] += 1;
                format!("vt {} {}", number(3), number(4))
            }
            3 => {
                counts[2] += 1;
                format!("vn {} {} {}", number(5), number(6), number(7))
            }
            4..=7 if counts[0] > 0 => {
                let corners = 3 + pick[0] as usize % 4;
                let form = pick[1] % 4;
                let corner = |c: usize| {
                    let v = index(c + 2, counts[0]);
                    let t = index(c + 3, counts[1]);
                    let n = index(c + 4, counts[2]);
                    match form {
                        1 if counts[1] > 0 => format!("{v}/{t}"),
                        2 if counts[2] > 0 => format!("{v}//{n}"),
                        3 if counts[1] > 0 && counts[2] > 0 => format!("{v}/{t}/{n}"),
                        _ => format!("{v}"),
                    }
                };
                format!("f {}", (0..corners).map(corner).collect::<Vec<_>>().join(" "))
            }
            8 => format!("o thing {}", pick[0] % 3),
            9 => format!("g {}", ["", "a", "b c"][pick[0] as usize % 3]),
            10 => format!("usemtl lib.mtl-{}", ["a", "b", "zz"][pick[0] as usize % 3]),
            11 => "mtllib lib.mtl".into(),
            12 => "# a comment".into(),
            13 => "s off".into(),
            14 => "usemtl".into(),
            _ => String::new(),
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Generated files of every statement it reads, in any order and number: the fast
        /// reader gives exactly tobj's models (or steps aside, which it must not for these).
        #[test]
        fn generated_files_read_as_tobj_reads_them(
            statements in proptest::collection::vec(
                (0u8..16, proptest::collection::vec(0u32..1000, 8), 0usize..4),
                0..60,
            ),
            crlf in proptest::bool::ANY,
        ) {
            let dir = temp_dir("generated");
            let mut counts = [0u32; 3];
            let end = if crlf { "\r\n" } else { "\n" };
            // Some lines indented (tobj takes an indented name with its keyword).
            let indent = ["", "", " ", "\t"];
            let text: String =
                statements.iter().map(|(k, p, i)| indent[*i].to_owned() + &statement(*k, p, &mut counts) + end).collect();
            // It reads every generated statement but a bare `usemtl` (which `ObjStream` names).
            match fast_models(&text, &dir) {
                Some(fast) => assert_same(&fast, &tobj_models(&text), &text),
                None => assert!(statements.iter().any(|s| s.0 == 14), "stepped aside: {text:?}"),
            }
        }
    }

    /// What it leaves to tobj's path: the file reads there, and the material loader was not
    /// called here.
    #[test]
    fn it_steps_aside_for_what_it_does_not_read() {
        let dir = temp_dir("it_steps_aside_for_w");
        let cases = [
            "mtllib a.mtl\nv 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", // vertex colour
            "mtllib a.mtl\nv 0 0 0 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",     // w
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n",    // relative indices
            "mtllib a.mtl\nf 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n",       // forward references
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nl 1 2\n",                  // a line
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nf 1 2\n",                  // a two-corner face
            "mtllib a.mtl\nv 0 0 0\nusemtl\n",                          // a bare usemtl
            "mtllib a.mtl\nv 0 0 0\n usemtl\n",                         // an indented bare usemtl
            "mtllib a.mtl\nv nan 0 0\n",                                // not finite
            "mtllib a.mtl\nv 0 0 x\n",                                  // not a number
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", // vt never defined
            "mtllib a.mtl\no Caf\u{e9}\n",                              // not ASCII
            "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n",       // index 0
        ];
        for text in cases {
            let path = dir.as_path().join("t.obj");
            std::fs::write(&path, text).unwrap();
            let mut called = false;
            let got = load(&path, |p| {
                called = true;
                library(p)
            })
            .unwrap();
            assert!(got.is_none() && !called, "{text:?}");
        }
        let latin1 = dir.as_path().join("l.obj");
        std::fs::write(&latin1, b"o Caf\xE9\nv 0 0 0\n").unwrap();
        assert!(load(&latin1, library).unwrap().is_none());
    }
}
