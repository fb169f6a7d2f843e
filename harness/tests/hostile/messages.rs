//! Messages that say what is wrong: the FMI state machine followed when a
//! run is cleaned up, encodings named, aliases of different causality
//! refused, long paths and huge numbers shortened so that the reason shows.

use crate::{Scratch, fmu, plant_with_description, system};
use std::fs;

fn scenario() -> String {
    crate::common::systems()
        .join("example1_random25.ssd")
        .to_string_lossy()
        .into_owned()
}

/// `text` in UTF-16LE, after the byte order mark `bom`.
fn utf16le(bom: &[u8], text: &str) -> Vec<u8> {
    let mut bytes = bom.to_vec();
    bytes.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
    bytes
}

#[test]
fn a_failed_binding_ends_without_a_call_initialization_mode_forbids() {
    let dir = Scratch::new();
    let plant = fmu("ArxPlant");
    // A String value for the Integer `delay`: refused in Initialization Mode.
    let ssd = system(
        &dir,
        "binding.ssd",
        &[(
            "plant",
            &plant,
            &crate::bindings(&[("delay".into(), "<ssv:String value=\"x\"/>".into())]),
        )],
        "",
        "stopTime=\"3\"",
    );
    let o = dir.harness(&["run", ssd.to_str().unwrap()]);
    o.refused(
        &["parameter 'delay' of component 'plant': a String value for a variable of type Integer"],
        60.0,
        300.0,
    );
    // fmi2Terminate was called in Initialization Mode, and the FMU's
    // refusal printed before the real error.
    assert!(!o.stderr.contains("fmi2Terminate"), "{}", o.stderr);
    assert_eq!(o.stderr.lines().count(), 1, "{}", o.stderr);
}

#[test]
fn files_in_utf_16_are_named_as_such() {
    let dir = Scratch::new();
    let cases: [(&str, &[u8], &str); 2] = [
        (
            "bom.fmu",
            b"\xff\xfe",
            "UTF-16LE (byte order mark FF FE): it must be UTF-8",
        ),
        // A UTF-8 byte order mark before UTF-16 text (the element names
        // came out garbled: `<\0?\0x\0...`).
        (
            "mixed.fmu",
            b"\xef\xbb\xbf",
            "UTF-16LE or UTF-32LE (a NUL after '<')",
        ),
    ];
    for (name, bom, says) in cases {
        let bytes = {
            let text =
                fs::read_to_string(crate::common::repo().join("modelDescription/ArxPlant.xml"))
                    .unwrap();
            utf16le(bom, &text)
        };
        let path = dir.path(name);
        crate::common::archive::repack(&fmu("ArxPlant"), &path, |entry, _| {
            if entry == "modelDescription.xml" {
                crate::common::archive::Entry::Replace(bytes.clone())
            } else {
                crate::common::archive::Entry::Keep
            }
        });
        let ssd = system(
            &dir,
            "utf16.ssd",
            &[("plant", &path, "")],
            "",
            "stopTime=\"3\"",
        );
        dir.harness(&["run", ssd.to_str().unwrap()]).refused(
            &["modelDescription.xml:1: <fmiModelDescription>", says],
            60.0,
            300.0,
        );
    }
    let ssd = fs::read_to_string(dir.path("utf16.ssd")).unwrap();
    let wide = dir.write(
        "wide.ssd",
        utf16le(b"\xfe\xff", "")
            .into_iter()
            .chain(ssd.encode_utf16().flat_map(u16::to_be_bytes))
            .collect::<Vec<u8>>(),
    );
    dir.harness(&["run", wide.to_str().unwrap()]).refused(
        &[
            "wide.ssd:1",
            "UTF-16BE (byte order mark FE FF): it must be UTF-8",
        ],
        60.0,
        300.0,
    );
}

#[test]
fn an_output_that_shares_an_input_s_value_reference_is_refused() {
    let dir = Scratch::new();
    let plant = plant_with_description(&dir, "alias.fmu", |text| {
        text.replace(
            "name=\"y\" valueReference=\"32\"",
            "name=\"y\" valueReference=\"31\"",
        )
    });
    let ssd = system(
        &dir,
        "alias.ssd",
        &[("plant", &plant, "")],
        "",
        "stopTime=\"3\"",
    );
    dir.harness(&["run", ssd.to_str().unwrap()]).refused(
        &[
            "attribute 'valueReference'",
            "31 (output) is also the value reference of 'u' (input) on line 110",
        ],
        60.0,
        300.0,
    );
}

#[test]
fn a_long_path_and_a_huge_number_leave_the_reason_readable() {
    let dir = Scratch::new();
    let system = scenario();
    let deep = format!("{}/r.csv", "d".repeat(10_000));
    let o = dir.harness(&["run", &system, "--out", &deep]);
    o.refused(
        &["r.csv: cannot be examined: File name too long"],
        60.0,
        300.0,
    );
    assert!(o.stderr_bytes < 1_000, "{}", o.stderr);
    assert!(o.stderr.contains("bytes]…"), "{}", o.stderr);
    let o = dir.harness(&[
        "sweep",
        &system,
        "--error",
        "plant.y",
        "--vary",
        "fwd.dropProbability=1e300",
    ]);
    o.refused(
        &["fwd.dropProbability = 1e300 is outside its range"],
        60.0,
        300.0,
    );
    assert!(!o.stderr.contains("000000000"), "{}", o.stderr);
}
