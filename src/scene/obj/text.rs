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

/// OBJ text read a line at a time, decoded and normalised on the way — per line, exactly as
/// [`decode`] and [`normalize_obj`] treat a whole file — so a big file is never held whole:
/// tobj parses it while it is read. What the two would warn about is counted and said by
/// [`ObjStream::finish`]. (A UTF-16 file is decoded whole first and streamed from memory.)
pub(crate) struct ObjStream<R> {
    inner: R,
    raw: Vec<u8>,
    /// The line being delivered (decoded, rewritten, with its newline) and how far into it.
    line: Vec<u8>,
    pos: usize,
    /// How many lines have been taken from `inner`: the 1-based number of the last one.
    lines: usize,
    first_latin1: Option<usize>,
    coloured: usize,
    plain: usize,
    first_coloured: usize,
}

impl<R: std::io::BufRead> ObjStream<R> {
    pub(crate) fn new(inner: R) -> Self {
        Self {
            inner,
            raw: Vec::new(),
            line: Vec::new(),
            pos: 0,
            lines: 0,
            first_latin1: None,
            coloured: 0,
            plain: 0,
            first_coloured: 0,
        }
    }

    /// The 1-based number of the line most recently read.
    pub(crate) fn line(&self) -> usize {
        self.lines
    }

    /// Reads and prepares the next line; false at the end of the text.
    fn next_line(&mut self) -> std::io::Result<bool> {
        self.raw.clear();
        if self.inner.read_until(b'\n', &mut self.raw)? == 0 {
            return Ok(false);
        }
        self.lines += 1;
        if self.lines == 1 && self.raw.starts_with(&[0xEF, 0xBB, 0xBF]) {
            self.raw.drain(..3);
        }
        self.pos = 0;
        self.line.clear();
        // Only `v` and `usemtl` lines can need a rewrite: every other line (faces, normals,
        // uvs: most of a big file) is passed on as it came, UTF-8 checked.
        let start = self.raw.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(self.raw.len());
        let word = &self.raw[start..];
        let vertex = word.first() == Some(&b'v') && word.get(1).is_some_and(u8::is_ascii_whitespace);
        if vertex || word.starts_with(b"usemtl") || std::str::from_utf8(&self.raw).is_err() {
            self.rewrite();
        }
        if self.line.is_empty() {
            std::mem::swap(&mut self.line, &mut self.raw);
        }
        Ok(true)
    }

    /// Puts the current raw line into `line` if it differs from what it should be delivered
    /// as: Latin-1 decoded, a coloured vertex without its colour, a bare `usemtl` named.
    fn rewrite(&mut self) {
        let text = match std::str::from_utf8(&self.raw) {
            Ok(t) => std::borrow::Cow::Borrowed(t),
            Err(_) => {
                self.first_latin1.get_or_insert(self.lines);
                std::borrow::Cow::Owned(self.raw.iter().map(|&b| b as char).collect::<String>())
            }
        };
        let mut words = text.split_ascii_whitespace();
        match words.next() {
            Some("v") if words.clone().count() == 6 => {
                self.coloured += 1;
                if self.first_coloured == 0 {
                    self.first_coloured = self.lines;
                }
                let xyz: Vec<&str> = words.take(3).collect();
                self.line.extend_from_slice(format!("v {}\n", xyz.join(" ")).as_bytes());
            }
            Some("v") => self.plain += 1,
            Some("usemtl") if words.next().is_none() => {
                self.line.extend_from_slice(format!("usemtl {UNNAMED_MATERIAL}\n").as_bytes());
            }
            _ => {}
        }
        if self.line.is_empty() && matches!(text, std::borrow::Cow::Owned(_)) {
            self.line.extend_from_slice(text.as_bytes());
        }
    }

    /// Says what the text needed: lines read as Latin-1, vertex colours on only some vertices.
    pub(crate) fn finish(self, path: &Path, warnings: &mut Warnings) -> crate::Result<()> {
        if let Some(line) = self.first_latin1 {
            warnings
                .warn(format!("{}:{line}", path.display()), "not UTF-8 text; lines like this one read as Latin-1")?;
        }
        if self.coloured > 0 && self.plain > 0 {
            warnings.warn(
                format!("{}:{}", path.display(), self.first_coloured),
                format!(
                    "vertex colours on {} of {} vertices; ignored (lamina does not render them)",
                    self.coloured,
                    self.coloured + self.plain
                ),
            )?;
        }
        Ok(())
    }
}

impl<R: std::io::BufRead> std::io::Read for ObjStream<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let available = std::io::BufRead::fill_buf(self)?;
        let n = buf.len().min(available.len());
        buf[..n].copy_from_slice(&available[..n]);
        std::io::BufRead::consume(self, n);
        Ok(n)
    }
}

impl<R: std::io::BufRead> std::io::BufRead for ObjStream<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        while self.pos == self.line.len() {
            if !self.next_line()? {
                return Ok(&[]);
            }
        }
        Ok(&self.line[self.pos..])
    }

    fn consume(&mut self, amt: usize) {
        self.pos = (self.pos + amt).min(self.line.len());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lenient() -> Warnings {
        Warnings::new(false)
    }

    /// The stream delivers what decoding and normalising the whole file gives, and warns alike.
    #[test]
    fn the_stream_reads_as_the_whole_file_does() {
        let files: [&[u8]; 4] = [
            b"\xEF\xBB\xBFv 0 0 0 1 0 0\r\nv 1 0 0\nusemtl\n# Caf\xE9\nf 1 2 1",
            b"v 0 0 0\nvt 0 0\nf 1/1 1/1 1/1\n",
            b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\n\n\nusemtl   \nf 1 2 1\n",
            b"",
        ];
        for bytes in files {
            let (mut a, mut b) = (lenient(), lenient());
            let whole =
                normalize_obj(Path::new("a.obj"), decode(Path::new("a.obj"), bytes.to_vec(), &mut a).unwrap(), &mut a);
            let mut stream = ObjStream::new(std::io::Cursor::new(bytes));
            let mut streamed = String::new();
            std::io::Read::read_to_string(&mut stream, &mut streamed).unwrap();
            assert_eq!(stream.line(), bytes.split_inclusive(|&c| c == b'\n').count());
            stream.finish(Path::new("a.obj"), &mut b).unwrap();
            // Line for line the same text (normalize_obj ends every line it rewrites).
            let lines = |t: &str| t.lines().map(str::to_owned).collect::<Vec<_>>();
            assert_eq!(lines(&streamed), lines(&whole.unwrap()), "{bytes:?}");
            let (mut wa, mut wb) = (a.into_vec(), b.into_vec());
            wa.sort();
            wb.sort();
            assert_eq!(wa, wb, "{bytes:?}");
        }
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
