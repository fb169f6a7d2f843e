//! Bad FMUs and failing calls: every error names what failed, and the
//! FMU's own messages come back with the status.

use crate::archive::{self, Entry};
use crate::common::{Param, fmus, initialized, ok, open, set_params, vr};
use harness::fmu::{Failure, Fmi2Error, Fmu, ImportError};
use std::path::{Path, PathBuf};

/// Copies ArxPlant.fmu into `dir/name`, letting `edit` change each entry
/// (by name and contents); returns the new file's path.
fn repack(dir: &Path, name: &str, edit: impl Fn(&str, &[u8]) -> Entry) -> PathBuf {
    let path = dir.join(name);
    archive::repack(&fmus().join("ArxPlant.fmu"), &path, edit);
    path
}

/// ArxPlant.fmu with `from` replaced by `to` in its model description.
fn with_description(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    repack(dir, name, |entry, bytes| {
        if entry != "modelDescription.xml" {
            return Entry::Keep;
        }
        let text = std::str::from_utf8(bytes).unwrap();
        assert!(text.contains(from), "{from}");
        Entry::Replace(text.replacen(from, to, 1).into_bytes())
    })
}

fn open_err(path: &Path) -> ImportError {
    Fmu::open(path).expect_err("the FMU must be refused")
}

#[test]
fn bad_archives_are_refused_with_the_entry_and_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let traversal = repack(dir.path(), "traversal.fmu", |entry, _| {
        if entry == "modelDescription.xml" {
            Entry::Add("resources/../../evil.txt".into(), b"x".to_vec())
        } else {
            Entry::Keep
        }
    });
    let e = open_err(&traversal);
    assert!(
        matches!(&e, ImportError::UnsafeEntry { entry, .. } if entry == "resources/../../evil.txt"),
        "{e}"
    );
    assert!(e.to_string().contains("leaves the archive's folder"), "{e}");
    assert!(!dir.path().parent().unwrap().join("evil.txt").exists());

    let no_description = repack(dir.path(), "nodescription.fmu", |entry, _| {
        if entry == "modelDescription.xml" {
            Entry::Drop
        } else {
            Entry::Keep
        }
    });
    let e = open_err(&no_description);
    assert!(
        matches!(e, ImportError::MissingModelDescription { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("no modelDescription.xml"), "{e}");

    let not_zip = dir.path().join("plain.fmu");
    std::fs::write(&not_zip, "not a zip").unwrap();
    let e = open_err(&not_zip);
    assert!(e.to_string().contains("not a ZIP archive"), "{e}");
}

#[test]
fn a_bad_model_description_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = with_description(dir.path(), "nocs.fmu", "<CoSimulation", "<ModelExchange");
    let ImportError::Description(e) = open_err(&path) else {
        panic!("a description error");
    };
    assert_eq!(e.file, format!("{}:modelDescription.xml", path.display()));
    assert_eq!(e.line, 2);
    assert!(e.message.contains("no <CoSimulation> element"), "{e}");
}

#[test]
fn missing_binaries_and_functions_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let windows_only = repack(dir.path(), "win.fmu", |entry, _| {
        match entry.strip_prefix("binaries/linux64/") {
            Some(file) => Entry::Rename(format!("binaries/win64/{}", file.replace(".so", ".dll"))),
            None => Entry::Keep,
        }
    });
    let e = open_err(&windows_only);
    assert!(
        matches!(&e, ImportError::MissingBinary { platforms, .. } if platforms == &["win64"]),
        "{e}"
    );
    assert!(
        e.to_string().contains("binaries/linux64/ArxPlant.so"),
        "{e}"
    );

    // A shared library that is no FMU: every FMI function is missing.
    let libc = [
        "/lib/x86_64-linux-gnu/libc.so.6",
        "/usr/lib/x86_64-linux-gnu/libc.so.6",
        "/lib64/libc.so.6",
    ]
    .into_iter()
    .map(PathBuf::from)
    .find(|p| p.is_file())
    .expect("the C library of this linux64 machine");
    let libc_bytes = std::fs::read(&libc).unwrap();
    let not_fmi = repack(dir.path(), "libc.fmu", |entry, _| {
        if entry.starts_with("binaries/linux64/") {
            Entry::Replace(libc_bytes.clone())
        } else {
            Entry::Keep
        }
    });
    let e = open_err(&not_fmi);
    let ImportError::MissingFunctions { names, .. } = &e else {
        panic!("missing functions, not {e}");
    };
    assert_eq!(names.len(), 34, "{e}");
    for name in [
        "fmi2Instantiate",
        "fmi2DoStep",
        "fmi2GetStringStatus",
        "fmi2GetDirectionalDerivative",
    ] {
        assert!(names.contains(&name), "{name} in {e}");
    }
}

#[test]
fn a_parameter_out_of_range_fails_initialization_with_the_fmus_message() {
    let fmu = open("NpcGenerator");
    let mut generator = ok(fmu.instantiate("gen", false));
    ok(generator.setup_experiment(0.0, None));
    ok(generator.enter_initialization_mode());
    ok(generator.set_integer(&[vr(fmu.description(), "N")], &[40]));
    let e = generator.exit_initialization_mode().unwrap_err();
    assert_eq!(e.instance, "gen");
    assert_eq!(e.function, "fmi2ExitInitializationMode");
    assert_eq!(e.failure, Failure::Status(Fmi2Error::Error));
    assert_eq!(e.status(), Fmi2Error::Error);
    let text = e.to_string();
    assert!(
        text.starts_with("instance 'gen': fmi2ExitInitializationMode returned fmi2Error: "),
        "{text}"
    );
    assert!(
        text.contains("parameter N = 40 is outside its range [0, 32]"),
        "{text}"
    );
    // The messages of the call are in the error and stay in the log.
    assert!(!e.messages.is_empty());
    assert!(generator.take_log().iter().any(|r| e.messages.contains(r)));
}

#[test]
fn failing_calls_carry_the_function_and_the_fmus_messages() {
    let fmu = open("ArxPlant");
    let mut plant = initialized(&fmu, "plant", &[("B[0]", Param::Real(1.0))]);
    let u = vr(fmu.description(), "u");

    let e = plant.set_real(&[u], &[f64::NAN]).unwrap_err();
    assert_eq!((e.function, e.status()), ("fmi2SetReal", Fmi2Error::Error));
    assert!(
        e.to_string().contains("'u'") || e.to_string().contains(" u "),
        "{e}"
    );

    let e = plant.do_step(0.0, 0.3).unwrap_err();
    assert_eq!(e.function, "fmi2DoStep");
    assert!(
        e.to_string()
            .starts_with("instance 'plant': fmi2DoStep returned fmi2Error: "),
        "{e}"
    );

    assert!(!e.messages.is_empty(), "{e}");

    let e = plant.set_real(&[u, u], &[1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "instance 'plant': fmi2SetReal not called: 2 value references but 1 values"
    );
    let e = plant.set_string(&[u], &["a\0b"]).unwrap_err();
    assert!(matches!(e.failure, Failure::Refused(_)), "{e}");
}

#[test]
fn percent_signs_in_the_fmus_messages_arrive_unchanged() {
    // The FMU escapes '%' as "%%" for the printf-style logger; the C shim
    // formats it back.
    let fmu = open("NetworkDelay");
    let mut channel = ok(fmu.instantiate("net", false));
    ok(channel.setup_experiment(0.0, None));
    ok(channel.enter_initialization_mode());
    let trace = "/nonexistent/100%/d%s.txt";
    ok(set_params(&mut channel, &[("trace", Param::Text(trace))]));
    let e = channel.exit_initialization_mode().unwrap_err();
    assert!(e.to_string().contains(trace), "{e}");
}

#[test]
fn the_guid_is_checked_by_the_fmu_and_its_refusal_reported() {
    let dir = tempfile::tempdir().unwrap();
    let guid = open("ArxPlant").description().guid.clone();
    let path = with_description(
        dir.path(),
        "guid.fmu",
        &guid,
        "{00000000-0000-0000-0000-000000000000}",
    );
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{e}"));
    let e = fmu.instantiate("stranger", false).unwrap_err();
    assert_eq!(e.failure, Failure::NoInstance);
    let text = e.to_string();
    assert!(
        text.starts_with("instance 'stranger': fmi2Instantiate returned NULL: "),
        "{text}"
    );
    assert!(
        text.contains("is not one of this binary's models"),
        "{text}"
    );
}

#[test]
fn capability_flags_rule_out_calls() {
    let dir = tempfile::tempdir().unwrap();
    let no_state = with_description(
        dir.path(),
        "nostate.fmu",
        r#"canGetAndSetFMUstate="true" canSerializeFMUstate="true""#,
        r#"canGetAndSetFMUstate="false" canSerializeFMUstate="false""#,
    );
    let fmu = Fmu::open(&no_state).unwrap_or_else(|e| panic!("{e}"));
    let mut plant = initialized(&fmu, "plant", &[]);
    let e = plant.get_state().unwrap_err();
    assert_eq!(
        e.to_string(),
        "instance 'plant': fmi2GetFMUstate not called: the model description declares \
         canGetAndSetFMUstate=\"false\""
    );
    let e = plant.deserialize_state(&[1, 2, 3]).unwrap_err();
    assert!(
        e.to_string().contains("canSerializeFMUstate=\"false\""),
        "{e}"
    );

    let once = with_description(
        dir.path(),
        "once.fmu",
        r#"canBeInstantiatedOnlyOncePerProcess="false""#,
        r#"canBeInstantiatedOnlyOncePerProcess="true""#,
    );
    let fmu = Fmu::open(&once).unwrap_or_else(|e| panic!("{e}"));
    let first = ok(fmu.instantiate("first", false));
    let e = fmu.instantiate("second", false).unwrap_err();
    assert!(
        e.to_string()
            .contains("canBeInstantiatedOnlyOncePerProcess"),
        "{e}"
    );
    drop(first);
    ok(fmu.instantiate("again", false));
}
