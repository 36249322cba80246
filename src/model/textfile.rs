//! Reading text inputs with bounds: a file that is far too large, has an absurdly long line
//! (`/dev/zero`, a binary file) or is not UTF-8 gets a message, not an out-of-memory kill.

use crate::{Error, Result};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Longest line accepted in a CSV input.
pub const MAX_LINE: usize = 1 << 16;

/// Read `path` whole, refusing files over `max_bytes` and lines over `max_line` bytes; a
/// leading UTF-8 byte-order mark is dropped.
pub fn read(path: &Path, max_bytes: u64, max_line: usize) -> Result<String> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = BufReader::with_capacity(1 << 16, file.take(max_bytes + 1));
    let mut bytes = Vec::new();
    let mut line = 0usize;
    loop {
        line += 1;
        let start = bytes.len();
        let got =
            (&mut reader).take(max_line as u64 + 1).read_until(b'\n', &mut bytes).map_err(|e| Error::io(path, e))?;
        if got == 0 {
            break;
        }
        if bytes.len() as u64 > max_bytes {
            return Err(Error::Input {
                path: path.to_path_buf(),
                msg: format!("is larger than {} (the most this input may be)", indicatif::HumanBytes(max_bytes)),
            });
        }
        let body = &bytes[start..];
        if body.len() > max_line && !body.ends_with(b"\n") {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                line,
                msg: format!("line longer than {max_line} bytes (is this a text file of the expected kind?)"),
            });
        }
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        Error::Parse { path: path.to_path_buf(), line, msg: "not UTF-8 text".into() }
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}
