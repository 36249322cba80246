//! Reading text inputs with bounds: a file that is far too large, has an absurdly long line
//! (`/dev/zero`, a binary file) or is not UTF-8 gets a message, not an out-of-memory kill.

use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Longest line accepted in a CSV input.
pub const MAX_LINE: usize = 1 << 16;

/// Read `path` whole, refusing files over `max_bytes`, lines over `max_line` bytes and NUL
/// bytes (binary data) as soon as they are seen; a leading UTF-8 byte-order mark is dropped.
pub fn read(path: &Path, max_bytes: u64, max_line: usize) -> Result<String> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let at = |line: usize, msg: String| Error::Parse { path: path.to_path_buf(), line, msg };
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; 1 << 16];
    let (mut line, mut line_len) = (1usize, 0usize);
    loop {
        let got = match file.read(&mut chunk) {
            Ok(0) => break,
            Ok(got) => got,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(Error::io(path, e)),
        };
        for &b in &chunk[..got] {
            match b {
                0 => return Err(at(line, "holds NUL bytes: binary data, not text".into())),
                b'\n' => (line, line_len) = (line + 1, 0),
                _ => line_len += 1,
            }
            if line_len > max_line {
                return Err(at(
                    line,
                    format!("line longer than {max_line} bytes (is this a text file of the expected kind?)"),
                ));
            }
        }
        bytes.extend_from_slice(&chunk[..got]);
        if bytes.len() as u64 > max_bytes {
            return Err(Error::Input {
                path: path.to_path_buf(),
                msg: format!("is larger than {} (the most this input may be)", indicatif::HumanBytes(max_bytes)),
            });
        }
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..valid].iter().filter(|&&b| b == b'\n').count() + 1;
        at(line, "not UTF-8 text".into())
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}
