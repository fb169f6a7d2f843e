//! The committed documents generated from the variable tables must not
//! drift: modelDescription/*.xml (the same-sample FMUs) and
//! modelDescription/decoupled/*.xml, the same for FMI 3.0 under
//! modelDescription/fmi3/, and the README's variable tables.
//! `UPDATE_GOLDEN=1 cargo test -p fmu-npc --test golden` regenerates them.

use fmi_export::{Documents, Timing, Variant};
use fmu_npc::models::MODELS;
use std::fs;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn updating() -> bool {
    std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1")
}

fn check(path: &Path, expected: &str) {
    if updating() {
        fs::write(path, expected).unwrap();
        return;
    }
    let actual = fs::read_to_string(path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run with UPDATE_GOLDEN=1 to create it",
            path.display()
        )
    });
    if actual != expected {
        let line = actual
            .lines()
            .zip(expected.lines())
            .position(|(a, e)| a != e)
            .map_or(
                actual.lines().count().min(expected.lines().count()) + 1,
                |i| i + 1,
            );
        panic!(
            "{} differs from what the variable table generates (first at line {line}); \
             regenerate with UPDATE_GOLDEN=1 cargo test -p fmu-npc --test golden",
            path.display()
        );
    }
}

fn documents(timing: Timing) -> impl Iterator<Item = Documents> {
    MODELS
        .iter()
        .map(move |m| (m.documents)(&Variant::any_step(timing, &(m.table)())).unwrap())
}

/// A version's model description in the documents, and its identifier.
type Description = fn(&Documents) -> (&str, &str);

/// The FMI versions, each with its committed folder and its description.
const VERSIONS: [(&str, Description); 2] = [
    ("", |d| (&d.model_description, &d.guid)),
    ("fmi3", |d| (&d.fmi3_model_description, &d.fmi3_token)),
];

/// The folder of the committed model descriptions of `timing`, under `root`.
fn folder(root: &str, timing: Timing) -> PathBuf {
    let root = repo().join("modelDescription").join(root);
    match timing {
        Timing::SameSample => root,
        Timing::Decoupled => root.join("decoupled"),
    }
}

/// One committed model description per registry entry and timing, and no
/// other file.
#[test]
fn model_descriptions_match_the_variable_tables() {
    for ((root, description), timing) in VERSIONS
        .into_iter()
        .flat_map(|v| Timing::ALL.map(|t| (v, t)))
    {
        let folder = folder(root, timing);
        if updating() {
            fs::create_dir_all(&folder).unwrap();
        }
        let mut committed: Vec<String> = fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.file_type().unwrap().is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        committed.sort();
        let mut expected: Vec<String> = MODELS
            .iter()
            .map(|m| format!("{}.xml", m.identifier))
            .collect();
        expected.sort();
        if !updating() {
            assert_eq!(
                committed,
                expected,
                "{} holds one file per model",
                folder.display()
            );
        }
        for doc in documents(timing) {
            let path = folder.join(format!("{}.xml", doc.identifier));
            let (text, token) = description(&doc);
            check(&path, text);
            assert!(text.contains(token));
        }
    }
    let mut subfolders: Vec<String> = fs::read_dir(repo().join("modelDescription"))
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    subfolders.sort();
    assert_eq!(
        subfolders,
        ["decoupled", "fmi3"],
        "modelDescription/ holds these folders"
    );
}

/// Replaces the text between `<!-- BEGIN variables -->` and
/// `<!-- END variables -->` with the table of every model of the registry,
/// in its order, so a new model's table appears without an edit.
fn with_tables(readme: &str) -> String {
    let (begin, end) = ("<!-- BEGIN variables -->\n", "<!-- END variables -->");
    let start = readme
        .find(begin)
        .unwrap_or_else(|| panic!("README.md lacks the marker {begin}"))
        + begin.len();
    let stop = start
        + readme[start..]
            .find(end)
            .unwrap_or_else(|| panic!("README.md lacks the marker {end}"));
    let tables: Vec<String> = documents(Timing::SameSample)
        .map(|doc| doc.markdown)
        .collect();
    format!(
        "{}{}{}",
        &readme[..start],
        tables.join("\n"),
        &readme[stop..]
    )
}

#[test]
fn readme_variable_tables_match_the_variable_tables() {
    let path = repo().join("README.md");
    let readme = fs::read_to_string(&path).unwrap();
    check(&path, &with_tables(&readme));
}

/// Each FMU's documentation/index.html says what a tool user needs: the
/// step rule and its tolerance, that a set Ts does not change the default
/// experiment's step, what each timing asks of a master, what the -1 of
/// the stamps means, and the version.
#[test]
fn each_fmus_documentation_states_the_step_rule_the_timing_and_the_stamps() {
    for timing in Timing::ALL {
        for m in MODELS {
            let doc = (m.documents)(&Variant::any_step(timing, &(m.table)())).unwrap();
            let sampled = (m.table)().sample_period().is_some();
            let mut expected = vec![
                format!("Version {} of fmu-npc", env!("CARGO_PKG_VERSION")),
                "A stamp input starts at -1, which means that no packet has been received yet"
                    .to_string(),
            ];
            if sampled {
                expected.extend([
                    "must be Ts/k".to_string(),
                    "or k·Ts (k samples per step)".to_string(),
                    "to 1e-9 relative".to_string(),
                    "a Ts set to another value does not change it".to_string(),
                ]);
            } else {
                expected.push("takes any communication step h &gt; 0".to_string());
            }
            expected.push(match timing {
                Timing::SameSample => "Timing: same-sample. An output at a communication point \
                                       follows the inputs set at that point"
                    .to_string(),
                Timing::Decoupled => "Timing: decoupled. No output depends on an input of the \
                                      same communication point"
                    .to_string(),
            });
            for text in expected {
                assert!(
                    doc.html.contains(&text),
                    "{} ({timing}): '{text}' missing",
                    m.identifier
                );
            }
        }
    }
}
