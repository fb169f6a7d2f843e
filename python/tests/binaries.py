"""What a shared library asks of the machine that loads it, read from its
headers: the glibc symbol versions an ELF file needs (its GNU version
requirements, section SHT_GNU_verneed) and the machine a PE file is for."""

import re
import struct

SHT_GNU_VERNEED = 0x6FFFFFFE
PE_MACHINE_AMD64 = 0x8664
PE_FILE_DLL = 0x2000


def _version(name: str) -> tuple[int, ...]:
    return tuple(int(part) for part in name.removeprefix("GLIBC_").split("."))


def elf_version_needs(data: bytes) -> list[tuple[str, str]]:
    """(library, version) for every version the ELF64 little-endian file `data`
    requires, e.g. ("libc.so.6", "GLIBC_2.14")."""
    assert data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1, "a 64-bit little-endian ELF file"
    (shoff,) = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    sections = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]
    needs = []
    for _, kind, _, _, offset, _, link, count, _, _ in sections:
        if kind != SHT_GNU_VERNEED:
            continue
        strings = sections[link][4]

        def string(at: int) -> str:
            start = strings + at
            return data[start : data.index(b"\0", start)].decode()

        entry = offset
        for _ in range(count):
            _, aux_count, file_name, aux, following = struct.unpack_from("<HHIII", data, entry)
            at = entry + aux
            for _ in range(aux_count):
                _, _, _, name, aux_next = struct.unpack_from("<IHHII", data, at)
                needs.append((string(file_name), string(name)))
                at += aux_next
            entry += following
    return needs


def highest_glibc(needs: list[tuple[str, str]]) -> tuple[int, ...]:
    """The highest GLIBC_x.y version among `needs` (() when there is none)."""
    versions = [_version(v) for _, v in needs if re.fullmatch(r"GLIBC_\d+(\.\d+)+", v)]
    return max(versions, default=())


def highest_glibc_in_objdump(text: str) -> tuple[int, ...]:
    """The highest GLIBC_x.y version `objdump -T` printed."""
    return max((_version(v) for v in re.findall(r"GLIBC_\d+(?:\.\d+)+", text)), default=())


def pe_header(data: bytes) -> tuple[int, int]:
    """(machine, characteristics) of the PE file `data`."""
    assert data[:2] == b"MZ", "a PE file starts with MZ"
    (pe,) = struct.unpack_from("<I", data, 0x3C)
    assert data[pe : pe + 4] == b"PE\0\0", "the PE signature where the DOS header points"
    machine, _, _, _, _, _, characteristics = struct.unpack_from("<HHIIIHH", data, pe + 4)
    return machine, characteristics
