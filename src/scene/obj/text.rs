//! Reading OBJ and MTL text the way real files are written, not the way the format wishes.
//!
//! Neither format names an encoding. Exporters write UTF-8 (sometimes with a byte-order
//! mark), UTF-16 on some Windows tools, and Latin-1 material names from older European
//! software. [`decode`] turns all of them into text, line for line so line numbers in later
//! errors stay right, and says (a warning) when it had to guess. [`normalize_obj`] then
//! smooths over two exporter habits tobj rejects: vertex colours on only some `v` lines, and
//! a bare `usemtl` naming a material whose `newmtl` had no name.

use std::path::Path;

use crate::scene::warnings::Warnings;

/// The name lamina gives an MTL material written without one (`newmtl` alone), and so the
/// material a bare `usemtl` refers to.
pub(crate) const UNNAMED_MATERIAL: &str = "unnamed";

/// `bytes` as text: UTF-8 (a UTF-8 byte-order mark is dropped), UTF-16 with a byte-order
/// mark, or — line by line, for lines that are not UTF-8 — Latin-1, which maps every byte to
/// the character of the same number and so loses nothing. UTF-8 input, the common case, is
/// taken over without a copy.
pub(crate) fn decode(path: &Path, mut bytes: Vec<u8>, warnings: &mut Warnings) -> crate::Result<String> {
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        bytes.drain(..3);
    }
    let utf16 = match bytes.as_slice() {
        [0xFF, 0xFE, ..] => Some(u16::from_le_bytes as fn([u8; 2]) -> u16),
        [0xFE, 0xFF, ..] => Some(u16::from_be_bytes as fn([u8; 2]) -> u16),
        _ => None,
    };
    if let Some(word) = utf16 {
        warnings.warn(path.display(), "UTF-16 text (byte-order mark); decoded as UTF-16")?;
        let units = bytes[2..].chunks_exact(2).map(|c| word([c[0], c[1]]));
        return Ok(char::decode_utf16(units).map(|c| c.unwrap_or(char::REPLACEMENT_CHARACTER)).collect());
    }
    match String::from_utf8(bytes) {
        Ok(text) => Ok(text),
        Err(e) => decode_latin1_lines(path, e.as_bytes(), warnings),
    }
}

fn decode_latin1_lines(path: &Path, bytes: &[u8], warnings: &mut Warnings) -> crate::Result<String> {
    let mut out = String::with_capacity(bytes.len() + bytes.len() / 8);
    let mut first_bad = None;
    for (i, line) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        match std::str::from_utf8(line) {
            Ok(l) => out.push_str(l),
            Err(_) => {
                first_bad.get_or_insert(i + 1);
                out.extend(line.iter().map(|&b| b as char));
            }
        }
    }
    if let Some(line) = first_bad {
        warnings.warn(format!("{}:{line}", path.display()), "not UTF-8 text; lines like this one read as Latin-1")?;
    }
    Ok(out)
}

/// Whether `line` is a vertex with a colour (`v x y z r g b`) or a bare `usemtl`, the two
/// things [`normalize_obj`] rewrites.
fn needs_rewrite(line: &str) -> bool {
    let mut words = line.split_ascii_whitespace();
    match words.next() {
        Some("v") => words.count() == 6,
        Some("usemtl") => words.next().is_none(),
        _ => false,
    }
}

/// The OBJ text with what tobj cannot take rewritten, one output line per input line:
/// vertex colours are dropped (lamina does not render them, and tobj refuses a file where
/// only some vertices have them), and a bare `usemtl` names [`UNNAMED_MATERIAL`]. Text that
/// needs neither is returned as it is (the common case: no copy).
pub(crate) fn normalize_obj(path: &Path, text: String, warnings: &mut Warnings) -> crate::Result<String> {
    let quick = |l: &str| l.starts_with('v') || l.starts_with('u');
    if !text.lines().any(|l| quick(l.trim_start()) && needs_rewrite(l)) {
        return Ok(text);
    }
    let mut out = String::with_capacity(text.len());
    let (mut coloured, mut plain, mut first_coloured) = (0usize, 0usize, 0usize);
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("v") => {
                let values: Vec<&str> = words.collect();
                if values.len() == 6 {
                    coloured += 1;
                    if first_coloured == 0 {
                        first_coloured = i + 1;
                    }
                    out.push_str("v ");
                    out.push_str(&values[..3].join(" "));
                } else {
                    plain += 1;
                    out.push_str(line);
                }
            }
            Some("usemtl") if words.next().is_none() => {
                out.push_str("usemtl ");
                out.push_str(UNNAMED_MATERIAL);
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    if coloured > 0 && plain > 0 {
        warnings.warn(
            format!("{}:{first_coloured}", path.display()),
            format!(
                "vertex colours on {coloured} of {} vertices; ignored (lamina does not render them)",
                coloured + plain
            ),
        )?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lenient() -> Warnings {
        Warnings::new(false)
    }

    #[test]
    fn utf8_with_bom_loses_only_the_mark() {
        let mut w = lenient();
        assert_eq!(decode(Path::new("a"), b"\xEF\xBB\xBFv 1 2 3\n".to_vec(), &mut w).unwrap(), "v 1 2 3\n");
        assert!(w.into_vec().is_empty());
    }

    #[test]
    fn utf16_both_byte_orders_decode_with_a_warning() {
        let text = "newmtl Caf\u{e9}\nKd 1 0 0\n";
        let le: Vec<u8> = [0xFF, 0xFE].into_iter().chain(text.encode_utf16().flat_map(u16::to_le_bytes)).collect();
        let be: Vec<u8> = [0xFE, 0xFF].into_iter().chain(text.encode_utf16().flat_map(u16::to_be_bytes)).collect();
        for bytes in [le, be] {
            let mut w = lenient();
            assert_eq!(decode(Path::new("m.mtl"), bytes, &mut w).unwrap(), text);
            assert_eq!(w.into_vec().len(), 1);
        }
    }

    #[test]
    fn latin1_lines_keep_their_characters_and_name_the_line() {
        let mut w = lenient();
        let text = decode(Path::new("m.mtl"), b"# ok\nnewmtl Caf\xE9\n".to_vec(), &mut w).unwrap();
        assert_eq!(text, "# ok\nnewmtl Caf\u{e9}\n");
        assert_eq!(w.into_vec(), vec!["m.mtl:2: not UTF-8 text; lines like this one read as Latin-1".to_string()]);
    }

    #[test]
    fn partial_vertex_colours_are_dropped_with_a_warning_and_bare_usemtl_is_named() {
        let mut w = lenient();
        let obj = "v 0 0 0 1 0 0\nv 1 0 0\nusemtl\nf 1 2 1\n";
        let out = normalize_obj(Path::new("a.obj"), obj.to_string(), &mut w).unwrap();
        assert_eq!(out, "v 0 0 0\nv 1 0 0\nusemtl unnamed\nf 1 2 1\n");
        assert_eq!(w.into_vec().len(), 1);
        assert!(
            normalize_obj(Path::new("a.obj"), obj.to_string(), &mut Warnings::new(true)).is_err(),
            "strict refuses"
        );
        let plain = "v 0 0 0\nf 1 1 1\n".to_string();
        assert_eq!(normalize_obj(Path::new("a.obj"), plain.clone(), &mut lenient()).unwrap(), plain);
    }
}
