//! Copies of an FMU with some entries changed, for the tests of bad FMUs.

use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

/// What to do with one entry when copying an archive.
pub enum Entry {
    Keep,
    Drop,
    Replace(Vec<u8>),
    Rename(String),
    /// Keep it and add another entry after it.
    Add(String, Vec<u8>),
}

/// Copies the archive `source` to `path`, letting `edit` change each entry
/// (by name and contents). Entries are stored, not deflated: compressing a
/// debug binary takes seconds.
pub fn repack(source: &Path, path: &Path, edit: impl Fn(&str, &[u8]) -> Entry) {
    let mut zip = ZipArchive::new(File::open(source).unwrap()).unwrap();
    let mut out = ZipWriter::new(File::create(path).unwrap());
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    let mut write = |name: &str, bytes: &[u8]| {
        out.start_file(name, stored).unwrap();
        out.write_all(bytes).unwrap();
    };
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).unwrap();
        let entry_name = entry.name().unwrap().into_owned();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        match edit(&entry_name, &bytes) {
            Entry::Keep => write(&entry_name, &bytes),
            Entry::Drop => {}
            Entry::Replace(new) => write(&entry_name, &new),
            Entry::Rename(new_name) => write(&new_name, &bytes),
            Entry::Add(extra, extra_bytes) => {
                write(&entry_name, &bytes);
                write(&extra, &extra_bytes);
            }
        }
    }
    out.finish().unwrap();
}
