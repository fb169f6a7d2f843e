//! Archives: zip bombs of overlapping entries, sizes over the limits and
//! sizes that lie, names that alias each other, truncated and foreign
//! binaries, and the unpacked folders when a signal ends a run.

use crate::common::archive::{Entry, repack};
use crate::{Scratch, fmu, system};
use harness::fmu::{Fmu, ImportError};
use std::fs;
use std::io::Write;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

fn u16_at(bytes: &[u8], at: usize) -> usize {
    usize::from(u16::from_le_bytes([bytes[at], bytes[at + 1]]))
}

fn u32_at(bytes: &[u8], at: usize) -> usize {
    u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize
}

fn put_u32(bytes: &mut [u8], at: usize, value: u32) {
    bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
}

/// A ZIP file's bytes and where its central directory is (APPNOTE 4.3.12,
/// 4.3.16): the offset of the end record and of each central record.
struct RawZip {
    bytes: Vec<u8>,
    end: usize,
    records: Vec<usize>,
}

impl RawZip {
    fn read(path: &Path) -> Self {
        let bytes = fs::read(path).unwrap();
        let end = (0..bytes.len() - 21)
            .rev()
            .find(|&i| bytes[i..i + 4] == *b"PK\x05\x06")
            .expect("an end of central directory record");
        let mut records = Vec::new();
        let mut at = u32_at(&bytes, end + 16);
        for _ in 0..u16_at(&bytes, end + 10) {
            assert_eq!(bytes[at..at + 4], *b"PK\x01\x02");
            records.push(at);
            at += 46 + u16_at(&bytes, at + 28) + u16_at(&bytes, at + 30) + u16_at(&bytes, at + 32);
        }
        RawZip {
            bytes,
            end,
            records,
        }
    }

    fn name(&self, record: usize) -> &str {
        let length = u16_at(&self.bytes, record + 28);
        std::str::from_utf8(&self.bytes[record + 46..record + 46 + length]).unwrap()
    }

    fn record(&self, name: &str) -> usize {
        *self
            .records
            .iter()
            .find(|&&r| self.name(r) == name)
            .unwrap_or_else(|| panic!("no entry {name}"))
    }

    fn local_header(&self, record: usize) -> usize {
        u32_at(&self.bytes, record + 42)
    }

    /// Declares `size` as the unpacked size of `name`, in its central
    /// record and its local header alike.
    fn declare_size(&mut self, name: &str, size: u32) {
        let record = self.record(name);
        let local = self.local_header(record);
        put_u32(&mut self.bytes, record + 24, size);
        put_u32(&mut self.bytes, local + 22, size);
    }

    /// Renames `from` to `to` (of the same length) in both headers.
    fn rename(&mut self, from: &str, to: &str) {
        assert_eq!(from.len(), to.len());
        let record = self.record(from);
        let local = self.local_header(record);
        self.bytes[record + 46..record + 46 + to.len()].copy_from_slice(to.as_bytes());
        self.bytes[local + 30..local + 30 + to.len()].copy_from_slice(to.as_bytes());
    }

    /// Adds `count` central records that point at the data of `name`.
    fn add_records_sharing(&mut self, name: &str, count: usize) {
        let record = self.record(name);
        let mut added = Vec::new();
        for i in 0..count {
            let alias = format!("{name}.{i}");
            let mut header = self.bytes[record..record + 46].to_vec();
            header[28..30].copy_from_slice(&(alias.len() as u16).to_le_bytes());
            header[30..34].fill(0);
            added.extend_from_slice(&header);
            added.extend_from_slice(alias.as_bytes());
        }
        let entries = u16_at(&self.bytes, self.end + 10) + count;
        let directory_size = u32_at(&self.bytes, self.end + 12) + added.len();
        self.bytes.splice(self.end..self.end, added.iter().copied());
        self.end += added.len();
        let end = self.end;
        for at in [end + 8, end + 10] {
            self.bytes[at..at + 2].copy_from_slice(&(entries as u16).to_le_bytes());
        }
        put_u32(&mut self.bytes, end + 12, directory_size as u32);
    }

    fn write(&self, path: &Path) {
        fs::write(path, &self.bytes).unwrap();
    }
}

/// ArxPlant.fmu with an extra entry `resources/zeros` of `size` zero bytes,
/// deflated (a 64 MiB run of zeros deflates to 64 KiB).
fn plant_with_zeros(dir: &Scratch, name: &str, size: usize) -> PathBuf {
    let stored = dir.path("stored.fmu");
    repack(&fmu("ArxPlant"), &stored, |_, _| Entry::Keep);
    let path = dir.path(name);
    let mut zip = ZipWriter::new(fs::File::create(&path).unwrap());
    let mut source = ZipArchive::new(fs::File::open(&stored).unwrap()).unwrap();
    for i in 0..source.len() {
        zip.raw_copy_file(source.by_index_raw(i).unwrap()).unwrap();
    }
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    zip.start_file("resources/zeros", deflated).unwrap();
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..size >> 20 {
        zip.write_all(&chunk).unwrap();
    }
    zip.finish().unwrap();
    fs::remove_file(&stored).unwrap();
    path
}

/// A system of one plant from `fmu`, run to time `stop`.
fn plant_system(dir: &Scratch, fmu: &Path) -> PathBuf {
    system(
        dir,
        "plant.ssd",
        &[("plant", fmu, "")],
        "",
        "startTime=\"0\" stopTime=\"5\"",
    )
}

#[test]
fn a_bomb_of_entries_sharing_one_deflated_run_is_refused_before_unpacking() {
    // 1,000 central records name one 64 MiB run of zeros: 64 GiB declared
    // by an FMU of a few hundred KB.
    let dir = Scratch::new();
    let fmu = plant_with_zeros(&dir, "bomb.fmu", 64 << 20);
    let mut zip = RawZip::read(&fmu);
    zip.add_records_sharing("resources/zeros", 1000);
    zip.write(&fmu);
    assert!(
        fs::metadata(&fmu).unwrap().len() < 32 << 20,
        "the debug binary and 64 KiB"
    );
    let ssd = plant_system(&dir, &fmu);
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["bomb.fmu: its entries are inconsistent"],
        30.0,
        200.0,
    );
}

/// CRC-32 of `bytes` (ISO 3309, the polynomial ZIP uses), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A local header and the stored `data` of entry `name` (APPNOTE 4.3.7).
fn stored_entry(name: &str, data: &[u8]) -> Vec<u8> {
    let mut bytes = b"PK\x03\x04\x14\0\0\0\0\0\0\0\0\0".to_vec();
    bytes.extend_from_slice(&crc32(data).to_le_bytes());
    bytes.extend_from_slice(&(data.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&(data.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&(name.len() as u16).to_le_bytes());
    bytes.extend_from_slice(&[0, 0]);
    bytes.extend_from_slice(name.as_bytes());
    bytes.extend_from_slice(data);
    bytes
}

/// The central record of the entry whose local header, `local`, is at
/// `offset` (APPNOTE 4.3.12).
fn central_record(local: &[u8], offset: usize) -> Vec<u8> {
    let name_length = u16_at(local, 26);
    let mut record = b"PK\x01\x02\x14\0".to_vec();
    record.extend_from_slice(&local[4..30]);
    record.extend_from_slice(&[0; 10]);
    record.extend_from_slice(&(offset as u32).to_le_bytes());
    record.extend_from_slice(&local[30..30 + name_length]);
    record
}

#[test]
fn entries_whose_data_overlap_are_refused() {
    // Entry b lies inside the stored data of entry a: unpacking both
    // writes b's bytes twice, the trick of the overlapping zip bombs.
    let b = stored_entry("resources/b", b"inner data");
    let a = stored_entry("resources/a", &b);
    let b_offset = a.len() - b.len();
    let mut zip = a.clone();
    let directory = [central_record(&a, 0), central_record(&b, b_offset)].concat();
    let directory_start = zip.len();
    zip.extend_from_slice(&directory);
    zip.extend_from_slice(b"PK\x05\x06\0\0\0\0\x02\0\x02\0");
    zip.extend_from_slice(&(directory.len() as u32).to_le_bytes());
    zip.extend_from_slice(&(directory_start as u32).to_le_bytes());
    zip.extend_from_slice(&[0, 0]);
    let dir = Scratch::new();
    let path = dir.write("overlap.fmu", &zip);
    let listed = ZipArchive::new(fs::File::open(&path).unwrap()).unwrap();
    assert_eq!(listed.len(), 2, "a well-formed archive of two entries");
    let e = Fmu::open(&path).unwrap_err().to_string();
    assert!(
        e.contains("overlap.fmu: its entries are inconsistent"),
        "{e}"
    );
    assert!(e.contains("overlapping entries"), "{e}");
}

#[test]
fn sizes_beyond_the_limits_are_refused_before_anything_is_written() {
    let dir = Scratch::new();
    let fmu = plant_with_zeros(&dir, "zeros.fmu", 64 << 20);
    let ssd = plant_system(&dir, &fmu);
    let ssd = ssd.to_str().unwrap();
    dir.harness(&["run", ssd, "--max-unpacked-entry", "32M"])
        .refused(
            &[
                "entry 'resources/zeros': it unpacks to 67108864 bytes, more than the limit of \
             33554432 bytes per entry (--max-unpacked-entry)",
            ],
            30.0,
            200.0,
        );
    dir.harness(&["run", ssd, "--max-unpacked", "64M"]).refused(
        &["bytes, more than the limit of 67108864 bytes of unpacked archives (--max-unpacked)"],
        30.0,
        200.0,
    );
    // The default limits: an entry of 3.9 GB, as a 4 MB FMU can hold, is
    // refused from its declared size alone.
    let mut zip = RawZip::read(&fmu);
    zip.declare_size("resources/zeros", 3_900_000_000);
    zip.write(&fmu);
    dir.harness(&["run", ssd]).refused(
        &["it unpacks to 3900000000 bytes, more than the limit of 2147483648 bytes per entry"],
        30.0,
        200.0,
    );
    // Within the limits the same FMU runs.
    let fine = plant_with_zeros(&dir, "fine.fmu", 4 << 20);
    let fine_ssd = plant_system(&dir, &fine);
    dir.harness(&["run", fine_ssd.to_str().unwrap()])
        .ran(60.0, 300.0);
}

#[test]
fn an_entry_larger_than_it_declares_is_stopped_at_its_declared_size() {
    let dir = Scratch::new();
    let fmu = plant_with_zeros(&dir, "liar.fmu", 256 << 20);
    let mut zip = RawZip::read(&fmu);
    zip.declare_size("resources/zeros", 1000);
    zip.write(&fmu);
    let ssd = plant_system(&dir, &fmu);
    let outcome = dir.harness(&["run", ssd.to_str().unwrap()]);
    outcome.refused(&["entry 'resources/zeros'", "declared"], 30.0, 200.0);
}

/// Entries to add to an archive: name and contents.
type Entries<'a> = &'a [(&'a str, &'a [u8])];

/// ArxPlant.fmu with `extra` entries appended.
fn plant_with_entries(dir: &Scratch, name: &str, extra: Entries) -> PathBuf {
    let path = dir.path(name);
    repack(&fmu("ArxPlant"), &path, |_, _| Entry::Keep);
    let file = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(&path)
        .unwrap();
    let mut zip = ZipWriter::new_append(file).unwrap();
    for (entry, bytes) in extra {
        zip.start_file(*entry, SimpleFileOptions::default())
            .unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
    path
}

#[test]
fn deep_entry_names_are_checked_in_time_linear_in_their_length() {
    // 200 names of 60,000 bytes and 30,000 folders each: the check of every
    // ancestor of every name took seconds per name.
    let dir = Scratch::new();
    let deep = "a/".repeat(30_000);
    let names: Vec<String> = (0..200).map(|i| format!("resources/{deep}x{i}")).collect();
    let extra: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b"x"[..])).collect();
    let path = plant_with_entries(&dir, "deep.fmu", &extra);
    // A name that deep cannot be made on any file system: unpacking stops
    // at the first, once every name is checked.
    let ssd = plant_system(&dir, &path);
    dir.harness(&["run", ssd.to_str().unwrap()])
        .refused(&["File name too long"], 20.0, 300.0);
    // One of them under a file is found however deep.
    let mut beneath = extra.clone();
    let file = format!("resources/{}", "a/".repeat(29_999) + "a");
    beneath.push((file.as_str(), b"x"));
    let path = plant_with_entries(&dir, "under.fmu", &beneath);
    let e = Fmu::open(&path).unwrap_err().to_string();
    assert!(
        e.contains("which another entry makes a file"),
        "{}",
        &e[e.len() - 200..]
    );
}

#[test]
fn names_that_alias_each_other_are_refused() {
    let dir = Scratch::new();
    let other = br#"<fmiModelDescription fmiVersion="2.0" modelName="Other"/>"#;
    let cases: [(Entries, &str); 4] = [
        (
            &[("./modelDescription.xml", other)],
            "entry './modelDescription.xml': it names the same file as entry \
             'modelDescription.xml'",
        ),
        (
            &[("resources/a.txt", b"a"), ("Resources/A.txt", b"b")],
            "entry 'Resources/A.txt': it names the same file as entry 'resources/a.txt'",
        ),
        (
            &[("resources/a.txt", b"a"), ("resources\\a.txt", b"b")],
            "entry 'resources\\a.txt': it names the same file",
        ),
        (
            &[("resources/a.txt", b"a"), ("resources/a.txt/b", b"b")],
            "entry 'resources/a.txt/b': it lies inside 'resources/a.txt', which another entry \
             makes a file",
        ),
    ];
    for (i, (extra, says)) in cases.iter().enumerate() {
        let path = plant_with_entries(&dir, &format!("alias{i}.fmu"), extra);
        let e = Fmu::open(&path).unwrap_err();
        assert!(matches!(e, ImportError::UnsafeEntry { .. }), "{e}");
        assert!(e.to_string().contains(says), "{e}");
    }
    // Two entries of one name (the writer refuses them, so one is renamed
    // in the bytes): Python's zipfile reads the last one; this reader
    // refuses the archive.
    let path = plant_with_entries(&dir, "twice.fmu", &[("modelDescriptioX.xml", other)]);
    let mut zip = RawZip::read(&path);
    zip.rename("modelDescriptioX.xml", "modelDescription.xml");
    zip.write(&path);
    let e = Fmu::open(&path).unwrap_err();
    assert!(
        e.to_string().contains("two entries have the same name"),
        "{e}"
    );
}

#[test]
fn a_truncated_binary_is_refused_before_dlopen_maps_it() {
    let dir = Scratch::new();
    let path = dir.path("cut.fmu");
    repack(&fmu("ArxPlant"), &path, |entry, bytes| {
        if entry.starts_with("binaries/linux64/") {
            Entry::Replace(bytes[..bytes.len() / 2].to_vec())
        } else {
            Entry::Keep
        }
    });
    let ssd = plant_system(&dir, &path);
    // dlopen would die of SIGBUS: the run ends with a message instead.
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &["binaries/linux64/ArxPlant.so: it is not a complete ELF file"],
        30.0,
        200.0,
    );
}

#[test]
fn the_reason_dlopen_gives_reaches_the_message() {
    let dir = Scratch::new();
    let source = dir.write(
        "missing.c",
        "extern int harness_test_missing(void);\nint fmi2GetVersion(void) { return harness_test_missing(); }\n",
    );
    let library = dir.path("missing.so");
    let built = Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&library)
        .arg(&source)
        .status()
        .expect("a C compiler (cc), as the harness's build script needs");
    assert!(built.success());
    let bytes = fs::read(&library).unwrap();
    let path = dir.path("undefined.fmu");
    repack(&fmu("ArxPlant"), &path, |entry, _| {
        if entry.starts_with("binaries/linux64/") {
            Entry::Replace(bytes.clone())
        } else {
            Entry::Keep
        }
    });
    let e = Fmu::open(&path).unwrap_err().to_string();
    assert!(e.contains("undefined symbol: harness_test_missing"), "{e}");
    assert!(
        e.contains("preload_global"),
        "the hint for such binaries: {e}"
    );
}

/// Runs the random-delay scenario for a long time, sends `signal` once its
/// FMUs are unpacked, and checks that the process ends by that signal with
/// its unpacked folders and its unfinished result file removed.
fn interrupted_by(signal: i32) {
    let dir = Scratch::new();
    let results = dir.path("results");
    fs::create_dir(&results).unwrap();
    // No core file (SIGQUIT, SIGABRT, ... dump one): nothing outside the folder.
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -c 0 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_harness"))
        .args(["run"])
        .arg(crate::common::systems().join("example1_random25.ssd"))
        .args(["--stop-time", "1e6", "--out"])
        .arg(results.join("run.csv"))
        .current_dir(dir.path(""))
        .env("TMPDIR", dir.tmp())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while fs::read_dir(dir.tmp()).unwrap().count() < 4 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no FMU unpacked"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(200));
    let sent = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(signal), "{status:?}");
    let left: Vec<_> = fs::read_dir(dir.tmp()).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let written: Vec<_> = fs::read_dir(&results).unwrap().collect();
    assert!(
        written.is_empty(),
        "left in the results folder: {written:?}"
    );
}

/// Every signal whose default action ends the process and that can be
/// caught without returning into a fault: HUP INT QUIT ABRT USR1 USR2 ALRM
/// TERM STKFLT XCPU XFSZ VTALRM PROF IO PWR, and the real-time signals.
#[test]
fn every_ending_signal_removes_the_unpacked_folders_and_unfinished_results() {
    let signals = harness::cleanup::ending();
    for expected in [
        1, 2, 3, 6, 10, 12, 14, 15, 16, 24, 25, 26, 27, 29, 30, 34, 64,
    ] {
        assert!(signals.contains(&expected), "{expected} in {signals:?}");
    }
    // SIGPIPE stays ignored: a closed pipe is an error of the write.
    assert!(!signals.contains(&13));
    for signal in [
        1, 2, 3, 6, 10, 12, 14, 15, 16, 24, 25, 26, 27, 29, 30, 34, 50, 64,
    ] {
        interrupted_by(signal);
    }
}
