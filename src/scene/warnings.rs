//! Input problems that do not stop a load: a missing MTL file, a texture replaced by a
//! checker, text that is not UTF-8, an OBJ without texture coordinates under a textured
//! material. Real-world files are full of them, and other loaders accept them, so lamina
//! loads too — but never silently: each one is logged, kept on the [`Scene`](super::Scene)
//! and reported in the stats JSON (`warnings`), and with `strict` each one is an error
//! instead (the CLI's `--strict`).

use std::fmt::Display;

use crate::Error;

/// The warnings of one load, or — when strict — the first one as an error.
#[derive(Clone, Debug, Default)]
pub struct Warnings {
    strict: bool,
    list: Vec<String>,
}

impl Warnings {
    /// A collector; with `strict`, [`Warnings::warn`] fails instead of collecting.
    pub fn new(strict: bool) -> Self {
        Self { strict, list: Vec::new() }
    }

    /// Records `message` about `place` (a file, or `FILE:LINE`); in strict mode returns it
    /// as an [`Error::Input`] instead.
    pub fn warn(&mut self, place: impl Display, message: impl Display) -> crate::Result<()> {
        if self.strict {
            return Err(Error::input(place.to_string(), format!("{message} (an error with --strict)")));
        }
        let line = format!("{place}: {message}");
        log::warn!("{line}");
        self.list.push(line);
        Ok(())
    }

    /// Appends warnings collected elsewhere (already checked against strictness there).
    pub fn extend(&mut self, more: impl IntoIterator<Item = String>) {
        self.list.extend(more);
    }

    /// Whether warnings are errors.
    pub fn strict(&self) -> bool {
        self.strict
    }

    /// The warnings, in the order they were found.
    pub fn into_vec(self) -> Vec<String> {
        self.list
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lenient_collects_and_strict_fails_naming_the_place() {
        let mut w = Warnings::new(false);
        w.warn("a.obj:3", "something odd").unwrap();
        assert_eq!(w.into_vec(), vec!["a.obj:3: something odd".to_string()]);
        let err = Warnings::new(true).warn("a.obj:3", "something odd").unwrap_err().to_string();
        assert!(err.starts_with("a.obj:3: something odd"), "{err}");
    }
}
