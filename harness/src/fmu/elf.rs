//! Checks that an FMU's binary is a complete ELF shared object for this
//! machine before `dlopen` maps it. `dlopen` trusts the file: a binary cut
//! short is mapped beyond its end and the first read there kills the
//! process with SIGBUS, and a binary of another class or machine gives a
//! message that does not say so plainly. The checks read the ELF header,
//! the program headers and the section headers (System V ABI, "ELF
//! Header", "Program Header", "Sections") and require every table and every
//! part of the file they describe to lie within the file.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

const MAGIC: &[u8; 4] = b"\x7fELF";
const CLASS_32: u8 = 1;
const CLASS_64: u8 = 2;
const LITTLE_ENDIAN: u8 = 1;
const BIG_ENDIAN: u8 = 2;
/// `e_type` of a shared object.
const ET_DYN: u16 = 3;
/// `e_phnum` saying that the count is elsewhere (in section 0).
const PN_XNUM: u16 = 0xffff;
const PT_LOAD: u32 = 1;
/// A section that occupies no bytes of the file (`.bss`).
const SHT_NOBITS: u32 = 8;

/// The `e_machine` of this build's target, if this module knows it.
fn native_machine() -> Option<u16> {
    if cfg!(target_arch = "x86_64") {
        Some(62)
    } else if cfg!(target_arch = "aarch64") {
        Some(183)
    } else if cfg!(target_arch = "x86") {
        Some(3)
    } else if cfg!(target_arch = "arm") {
        Some(40)
    } else if cfg!(target_arch = "riscv64") {
        Some(243)
    } else {
        None
    }
}

fn machine_name(machine: u16) -> String {
    match machine {
        3 => "x86 (32-bit)".into(),
        8 => "MIPS".into(),
        20 => "PowerPC".into(),
        21 => "PowerPC 64".into(),
        22 => "S/390".into(),
        40 => "ARM (32-bit)".into(),
        62 => "x86-64".into(),
        183 => "AArch64".into(),
        243 => "RISC-V".into(),
        258 => "LoongArch".into(),
        other => format!("machine {other}"),
    }
}

/// The sizes of one ELF class: (ELF header, program header, section header).
fn entry_sizes(class: u8) -> (u64, u64, u64) {
    if class == CLASS_64 {
        (64, 56, 64)
    } else {
        (52, 32, 40)
    }
}

/// Reads the integers of one class and byte order from a table.
struct Fields<'b> {
    bytes: &'b [u8],
    little: bool,
    wide: bool,
}

impl Fields<'_> {
    /// The unsigned integer of `len` bytes (at most 8) at `at`, in the
    /// file's byte order.
    fn unsigned(&self, at: usize, len: usize) -> u64 {
        let bytes = &self.bytes[at..at + len];
        let push = |value: u64, &byte: &u8| (value << 8) | u64::from(byte);
        if self.little {
            bytes.iter().rev().fold(0, push)
        } else {
            bytes.iter().fold(0, push)
        }
    }

    fn u16(&self, at: usize) -> u16 {
        u16::try_from(self.unsigned(at, 2)).expect("two bytes")
    }

    fn u32(&self, at: usize) -> u32 {
        u32::try_from(self.unsigned(at, 4)).expect("four bytes")
    }

    /// An address or offset: 8 bytes in ELF64, 4 in ELF32.
    fn word(&self, at: usize) -> u64 {
        self.unsigned(at, if self.wide { 8 } else { 4 })
    }
}

/// Checks the file at `path`; the error completes "binaries/.../X.so: ".
pub fn check_shared_object(path: &Path) -> Result<(), String> {
    let mut file = File::open(path).map_err(|e| format!("cannot open it: {e}"))?;
    let size = file
        .metadata()
        .map_err(|e| format!("cannot read its size: {e}"))?
        .len();
    let mut header = Vec::new();
    (&mut file)
        .take(64)
        .read_to_end(&mut header)
        .map_err(|e| format!("cannot read it: {e}"))?;
    if header.len() < 16 || &header[..4] != MAGIC {
        return Err(format!(
            "it is not an ELF file (it has {size} bytes and does not start with the ELF magic \
             number): not a binary for {}",
            super::PLATFORM
        ));
    }
    let (class, data) = (header[4], header[5]);
    let native_class = if cfg!(target_pointer_width = "64") {
        CLASS_64
    } else {
        CLASS_32
    };
    let bits = |class: u8| if class == CLASS_64 { 64 } else { 32 };
    if class != CLASS_32 && class != CLASS_64 {
        return Err(format!("it is an ELF file of unknown class {class}"));
    }
    if class != native_class {
        return Err(format!(
            "it is a {}-bit ELF file; this harness loads {}-bit binaries",
            bits(class),
            bits(native_class)
        ));
    }
    let native_data = if cfg!(target_endian = "little") {
        LITTLE_ENDIAN
    } else {
        BIG_ENDIAN
    };
    if data != native_data {
        return Err(format!(
            "its byte order ({}) is not this machine's",
            if data == BIG_ENDIAN {
                "big endian"
            } else {
                "unknown"
            }
        ));
    }
    let (header_size, ph_size, sh_size) = entry_sizes(class);
    if (header.len() as u64) < header_size {
        return Err(truncated(size, "its ELF header", header_size));
    }
    let h = Fields {
        bytes: &header,
        little: data == LITTLE_ENDIAN,
        wide: class == CLASS_64,
    };
    let (ph_at, sh_at, sizes_at) = if h.wide { (32, 40, 54) } else { (28, 32, 42) };
    let e_type = h.u16(16);
    if e_type != ET_DYN {
        let kind = match e_type {
            1 => "a relocatable object",
            2 => "an executable",
            4 => "a core dump",
            _ => "an ELF file of unknown type",
        };
        return Err(format!("it is {kind}, not a shared library"));
    }
    let machine = h.u16(18);
    if let Some(native) = native_machine()
        && machine != native
    {
        return Err(format!(
            "it is built for {}, not for this machine ({})",
            machine_name(machine),
            machine_name(native)
        ));
    }
    let (ph_offset, sh_offset) = (h.word(ph_at), h.word(sh_at));
    let ph_entry = u64::from(h.u16(sizes_at));
    let ph_count = h.u16(sizes_at + 2);
    let sh_entry = u64::from(h.u16(sizes_at + 4));
    let sh_count = u64::from(h.u16(sizes_at + 6));
    if ph_count == 0 || ph_count == PN_XNUM {
        return Err(format!(
            "its ELF header gives {ph_count} program headers, not a count a shared library has"
        ));
    }
    if ph_entry != ph_size {
        return Err(format!(
            "its program headers are {ph_entry} bytes each, not {ph_size}"
        ));
    }
    let segments = table(
        &mut file,
        size,
        "its program headers",
        ph_offset,
        ph_entry,
        u64::from(ph_count),
    )?;
    let p = Fields {
        bytes: &segments,
        ..h
    };
    let (offset_at, filesz_at) = if p.wide { (8, 32) } else { (4, 16) };
    let mut loads = 0;
    for i in 0..usize::from(ph_count) {
        let at = i * ph_size as usize;
        loads += usize::from(p.u32(at) == PT_LOAD);
        let end = p.word(at + offset_at).checked_add(p.word(at + filesz_at));
        within(size, &format!("its segment {i}"), end)?;
    }
    if loads == 0 {
        return Err("it has no loadable segment".into());
    }
    if sh_offset != 0 && sh_count != 0 {
        if sh_entry != sh_size {
            return Err(format!(
                "its section headers are {sh_entry} bytes each, not {sh_size}"
            ));
        }
        let sections = table(
            &mut file,
            size,
            "its section headers",
            sh_offset,
            sh_entry,
            sh_count,
        )?;
        let s = Fields {
            bytes: &sections,
            ..h
        };
        let (offset_at, size_at) = if s.wide { (24, 32) } else { (16, 20) };
        for i in 0..sh_count as usize {
            let at = i * sh_size as usize;
            if i == 0 || s.u32(at + 4) == SHT_NOBITS {
                continue;
            }
            let end = s.word(at + offset_at).checked_add(s.word(at + size_at));
            within(size, &format!("its section {i}"), end)?;
        }
    }
    Ok(())
}

/// Reads the table of `count` entries of `entry` bytes at `offset`, after
/// checking that it lies within the file of `size` bytes.
fn table(
    file: &mut File,
    size: u64,
    what: &str,
    offset: u64,
    entry: u64,
    count: u64,
) -> Result<Vec<u8>, String> {
    let length = entry * count;
    within(size, what, offset.checked_add(length))?;
    let mut bytes = vec![0; length as usize];
    file.seek(SeekFrom::Start(offset))
        .and_then(|_| file.read_exact(&mut bytes))
        .map_err(|e| format!("cannot read {what}: {e}"))?;
    Ok(bytes)
}

/// Checks that a part of the file ending at `end` (`None`: beyond any
/// offset) lies within its `size` bytes.
fn within(size: u64, what: &str, end: Option<u64>) -> Result<(), String> {
    match end {
        Some(end) if end <= size => Ok(()),
        Some(end) => Err(truncated(size, what, end)),
        None => Err(format!("{what} would end beyond any file offset")),
    }
}

fn truncated(size: u64, what: &str, end: u64) -> String {
    format!(
        "it is not a complete ELF file: {what} would end at byte {end}, but the file has \
         {size} bytes (cut short?)"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared library this test binary runs with: libc, complete.
    fn a_real_library() -> std::path::PathBuf {
        let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
        maps.lines()
            .filter_map(|l| l.split_whitespace().nth(5))
            .find(|p| p.contains("libc.so"))
            .expect("the test links libc")
            .into()
    }

    fn check_bytes(bytes: &[u8]) -> Result<(), String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.so");
        std::fs::write(&path, bytes).unwrap();
        check_shared_object(&path)
    }

    #[test]
    fn a_complete_library_passes_and_every_cut_of_it_fails() {
        let library = a_real_library();
        assert_eq!(check_shared_object(&library), Ok(()));
        let bytes = std::fs::read(&library).unwrap();
        for keep in [0, 3, 40, 64, 200, 4096, bytes.len() / 2, bytes.len() - 1] {
            let e = check_bytes(&bytes[..keep]).unwrap_err();
            let expected = if keep < 16 {
                "not an ELF file"
            } else {
                "not a complete ELF file"
            };
            assert!(e.contains(expected), "{keep} bytes: {e}");
        }
    }

    #[test]
    fn fields_read_in_either_byte_order_as_the_standard_library_does() {
        let bytes: Vec<u8> = (1..=8).map(|b| b * 0x11).collect();
        for little in [true, false] {
            let f = Fields {
                bytes: &bytes,
                little,
                wide: true,
            };
            let eight: [u8; 8] = bytes[..].try_into().unwrap();
            let (two, four) = (
                [bytes[1], bytes[2]],
                [bytes[2], bytes[3], bytes[4], bytes[5]],
            );
            if little {
                assert_eq!(f.u16(1), u16::from_le_bytes(two));
                assert_eq!(f.u32(2), u32::from_le_bytes(four));
                assert_eq!(f.word(0), u64::from_le_bytes(eight));
            } else {
                assert_eq!(f.u16(1), u16::from_be_bytes(two));
                assert_eq!(f.u32(2), u32::from_be_bytes(four));
                assert_eq!(f.word(0), u64::from_be_bytes(eight));
            }
        }
    }

    #[test]
    fn another_class_machine_or_type_is_named() {
        let bytes = std::fs::read(a_real_library()).unwrap();
        let with = |at: usize, value: &[u8]| {
            let mut changed = bytes.clone();
            changed[at..at + value.len()].copy_from_slice(value);
            check_bytes(&changed).unwrap_err()
        };
        assert!(with(4, &[CLASS_32]).contains("32-bit ELF file"));
        assert!(with(5, &[BIG_ENDIAN]).contains("big endian"));
        let (other, name) = if native_machine() == Some(183) {
            (62u16, "built for x86-64")
        } else {
            (183, "built for AArch64")
        };
        assert!(with(18, &other.to_le_bytes()).contains(name));
        assert!(with(16, &2u16.to_le_bytes()).contains("an executable"));
        assert!(
            check_bytes(b"MZ\x90\0 a Windows DLL")
                .unwrap_err()
                .contains("not an ELF file")
        );
    }
}
