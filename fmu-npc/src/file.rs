//! Files a parameter names: read whole, bounded, and refused with the
//! parameter, the file and the rule when they are not what is expected.

use crate::generator::ParameterError;
use std::io::Read;
use std::path::Path;

/// The longest path taken: longer than any path a system accepts.
const MAX_PATH_BYTES: usize = 4096;

/// The text of the file at `path`, which parameter `parameter` names: a
/// regular file (a device, a pipe or a folder is refused before it is read)
/// of UTF-8 text of at most `limit` bytes, the most `what` may have.
pub fn read_text(
    path: &Path,
    limit: u64,
    parameter: &str,
    what: &str,
) -> Result<String, ParameterError> {
    let length = path.as_os_str().len();
    if length > MAX_PATH_BYTES {
        return Err(ParameterError::new(
            parameter,
            format!("is {length} bytes long, longer than any path ({MAX_PATH_BYTES})"),
        ));
    }
    let fail = |problem: String| {
        ParameterError::new(parameter, format!("file {}: {problem}", path.display()))
    };
    let read = || -> std::io::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        if std::fs::metadata(path)?.is_file() {
            let file = std::fs::File::open(path)?;
            if file.metadata()?.is_file() {
                file.take(limit + 1).read_to_end(&mut bytes)?;
                return Ok(bytes);
            }
        }
        Err(std::io::Error::other("not a regular file"))
    };
    let bytes = read().map_err(|e| fail(format!("cannot be read: {e}")))?;
    if bytes.len() as u64 > limit {
        return Err(fail(format!(
            "larger than {limit} bytes, the most {what} may have"
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        let line = 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        fail(format!("line {line} is not UTF-8 text"))
    })
}
