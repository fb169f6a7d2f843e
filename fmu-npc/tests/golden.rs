//! The committed documents generated from the variable tables must not
//! drift: modelDescription/*.xml and the README's variable tables.
//! `UPDATE_GOLDEN=1 cargo test -p fmu-npc --test golden` regenerates them.

use fmi_export::Documents;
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

fn documents() -> impl Iterator<Item = Documents> {
    MODELS.iter().map(|m| (m.documents)())
}

/// One committed model description per registry entry, and no other.
#[test]
fn model_descriptions_match_the_variable_tables() {
    let folder = repo().join("modelDescription");
    let mut committed: Vec<String> = fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    committed.sort();
    let mut expected: Vec<String> = MODELS
        .iter()
        .map(|m| format!("{}.xml", m.identifier))
        .collect();
    expected.sort();
    if !updating() {
        assert_eq!(
            committed, expected,
            "modelDescription/ holds one file per model"
        );
    }
    for doc in documents() {
        let path = repo()
            .join("modelDescription")
            .join(format!("{}.xml", doc.identifier));
        check(&path, &doc.model_description);
        assert!(doc.model_description.contains(&doc.guid));
    }
}

/// Replaces the text between `<!-- BEGIN variables X -->` and
/// `<!-- END variables X -->` with the generated table.
fn with_tables(readme: &str) -> String {
    let mut text = readme.to_string();
    for doc in documents() {
        let begin = format!("<!-- BEGIN variables {} -->\n", doc.identifier);
        let end = format!("<!-- END variables {} -->", doc.identifier);
        let start = text
            .find(&begin)
            .unwrap_or_else(|| panic!("README.md lacks the marker {begin}"))
            + begin.len();
        let stop = start
            + text[start..]
                .find(&end)
                .unwrap_or_else(|| panic!("README.md lacks the marker {end}"));
        text.replace_range(start..stop, &doc.markdown);
    }
    text
}

#[test]
fn readme_variable_tables_match_the_variable_tables() {
    let path = repo().join("README.md");
    let readme = fs::read_to_string(&path).unwrap();
    check(&path, &with_tables(&readme));
}
