//! FMI 2.0 for Co-Simulation over the version-neutral core: its state
//! machine, its instance and its model description; its C functions are
//! [`crate::ffi::fmi2`].

pub mod description;
pub mod instance;
pub mod state_machine;

#[cfg(test)]
mod clock_tests;

pub use description::model_description;
pub use instance::{Fmu, Instance};
pub use state_machine::{Function, State, StatusKind};

use std::path::PathBuf;

/// The folder an `fmuResourceLocation` names: a `file:` URI (`file:///p`,
/// `file://localhost/p` or `file:/p`) with percent-encoded bytes decoded;
/// `None` for an empty location. The error says what is wrong with it.
pub fn resource_folder(uri: &str) -> Result<Option<PathBuf>, String> {
    if uri.is_empty() {
        return Ok(None);
    }
    let Some(rest) = uri.strip_prefix("file:") else {
        return Err("is not a file URI (file:///...)".into());
    };
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => match authority_and_path.find('/') {
            Some(0) => authority_and_path,
            Some(i) if &authority_and_path[..i] == "localhost" => &authority_and_path[i..],
            _ => return Err("names a host other than localhost".into()),
        },
        None => rest,
    };
    let mut bytes = Vec::with_capacity(path.len());
    let mut input = path.bytes();
    while let Some(b) = input.next() {
        if b != b'%' {
            bytes.push(b);
            continue;
        }
        let hex: Vec<u8> = input.by_ref().take(2).collect();
        let value = std::str::from_utf8(&hex)
            .ok()
            .filter(|h| h.len() == 2)
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match value {
            Some(v) => bytes.push(v),
            None => return Err("has a '%' not followed by two hexadecimal digits".into()),
        }
    }
    let text = String::from_utf8(bytes).map_err(|_| "decodes to bytes that are not UTF-8")?;
    // A Windows drive comes as /C:/...; the path is C:/...
    let text = match text.as_bytes() {
        [b'/', drive, b':', ..] if drive.is_ascii_alphabetic() => text[1..].to_string(),
        _ => text,
    };
    Ok(Some(PathBuf::from(text)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations_are_file_uris_with_percent_escapes() {
        let folder = |uri| resource_folder(uri).unwrap().unwrap();
        assert_eq!(folder("file:///tmp/a%20b/r"), PathBuf::from("/tmp/a b/r"));
        assert_eq!(folder("file://localhost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(folder("file:/tmp/%C3%BC"), PathBuf::from("/tmp/ü"));
        assert_eq!(
            folder("file:///C:/fmu/resources"),
            PathBuf::from("C:/fmu/resources")
        );
        assert_eq!(resource_folder(""), Ok(None));
        for (uri, why) in [
            ("http://x/", "not a file URI"),
            ("file://server/share", "host other than localhost"),
            ("file:///a%2", "two hexadecimal digits"),
            ("file:///a%zz", "two hexadecimal digits"),
            ("file:///%ff", "not UTF-8"),
        ] {
            let error = resource_folder(uri).unwrap_err();
            assert!(error.contains(why), "{uri}: {error}");
        }
    }
}
