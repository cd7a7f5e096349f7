//! Reading input files as text, with the position of the first byte that is not UTF-8.

use std::path::Path;

/// Why a file could not be read as text.
#[derive(Debug)]
pub enum TextError {
    /// The file could not be read.
    Io(std::io::Error),
    /// The bytes are not UTF-8.
    NotUtf8 {
        /// 0-based byte offset of the first invalid byte.
        offset: usize,
        /// 1-based line of that byte.
        line: usize,
        /// 1-based column (in characters) of that byte.
        col: usize,
    },
}

impl std::fmt::Display for TextError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TextError::Io(e) => write!(f, "cannot read: {e}"),
            TextError::NotUtf8 { offset, line, col } => {
                write!(f, "{line}:{col}: not UTF-8 text (invalid byte at byte offset {offset})")
            }
        }
    }
}

/// Decodes bytes as UTF-8, or says where they stop being UTF-8.
pub fn decode(bytes: Vec<u8>) -> Result<String, TextError> {
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let valid = std::str::from_utf8(&e.as_bytes()[..offset]).unwrap_or_default();
        let line = valid.matches('\n').count() + 1;
        let col = valid.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        TextError::NotUtf8 { offset, line, col }
    })
}

/// Reads a whole file as UTF-8 text.
pub fn read(path: &Path) -> Result<String, TextError> {
    decode(std::fs::read(path).map_err(TextError::Io)?)
}

/// Reads a whole file as UTF-8 text; the error names the file: `path: cannot read: …` or
/// `path:line:col: not UTF-8 text (…)`.
pub fn read_text(path: &Path) -> Result<String, String> {
    read(path).map_err(|e| match e {
        TextError::Io(_) => format!("{}: {e}", path.display()),
        TextError::NotUtf8 { .. } => format!("{}:{e}", path.display()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_bad_byte_is_located() {
        let mut b = b"name = \"x\"\n[vehicle]\nmass_kg = 1".to_vec();
        b.insert(22, 0xff);
        match decode(b) {
            Err(TextError::NotUtf8 { offset, line, col }) => {
                assert_eq!((offset, line, col), (22, 3, 2));
            }
            other => panic!("{other:?}"),
        }
        // A multi-byte character before the bad byte counts as one column.
        let mut b = "é".as_bytes().to_vec();
        b.push(0xc3);
        assert!(matches!(decode(b), Err(TextError::NotUtf8 { offset: 2, line: 1, col: 2 })));
    }
}
