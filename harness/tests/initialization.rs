//! The graph a tool builds to initialize a system: a node per variable of a
//! component, an edge along every connection and from every known to each
//! initial unknown that depends on it (`<InitialUnknowns>`; an unknown
//! without `dependencies` depends on every input). With the committed model
//! descriptions it has no cycle in any scenario of tests/systems, which
//! together use every model of the registry; with initial unknowns that
//! declare no dependencies, as these descriptions had, it has one.

mod common;

use harness::fmu::{Causality, Dependencies, ModelDescription};
use harness::ssp::System;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs;
use std::path::PathBuf;

fn description_path(model: &str) -> PathBuf {
    common::repo()
        .join("modelDescription")
        .join(format!("{model}.xml"))
}

/// The committed description of `model`.
fn committed(model: &str) -> ModelDescription {
    ModelDescription::read(&description_path(model)).unwrap_or_else(|e| panic!("{e}"))
}

/// The committed description without `dependencies` on its initial unknowns.
fn undeclared(model: &str) -> ModelDescription {
    let path = description_path(model);
    let text = fs::read_to_string(&path).unwrap();
    let (head, initial) = text.split_at(text.find("<InitialUnknowns>").unwrap());
    let mut stripped = String::new();
    let mut rest = initial;
    while let Some(at) = rest.find(" dependencies=\"") {
        stripped.push_str(&rest[..at]);
        let end = at + 15 + rest[at + 15..].find('"').unwrap();
        rest = &rest[end + 1..];
    }
    stripped.push_str(rest);
    ModelDescription::parse(&format!("{head}{stripped}"), &path.display().to_string())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The model a component instantiates: its FMU's file name.
fn model_of(system: &System, component: usize) -> String {
    let source = &system.components[component].source;
    source.file_stem().unwrap().to_string_lossy().into_owned()
}

type Graph = BTreeMap<String, BTreeSet<String>>;

fn initialization_graph(system: &System, description: &dyn Fn(&str) -> ModelDescription) -> Graph {
    let mut graph = Graph::new();
    let mut edge = |from: String, to: String| {
        graph.entry(from).or_default().insert(to);
    };
    for c in &system.connections {
        edge(
            format!("{}.{}", c.start_element, c.start_connector),
            format!("{}.{}", c.end_element, c.end_connector),
        );
    }
    for (ci, component) in system.components.iter().enumerate() {
        let md = description(&model_of(system, ci));
        let name =
            |index: usize| format!("{}.{}", component.name, md.variable_at(index).unwrap().name);
        let inputs: Vec<usize> = (1..=md.variables.len())
            .filter(|&i| md.variable_at(i).unwrap().causality == Causality::Input)
            .collect();
        for unknown in &md.initial_unknowns {
            let knowns = match &unknown.dependencies {
                Dependencies::Only(list) => list.clone(),
                Dependencies::All => inputs.clone(),
            };
            for known in knowns {
                edge(name(known), name(unknown.index));
            }
        }
    }
    graph
}

/// A cycle of `graph`, as the nodes along it, if it has one.
fn cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit<'g>(
        node: &'g str,
        graph: &'g Graph,
        marks: &mut HashMap<&'g str, Mark>,
        path: &mut Vec<&'g str>,
    ) -> Option<Vec<String>> {
        match marks.get(node) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let from = path.iter().position(|n| *n == node).unwrap();
                return Some(path[from..].iter().map(|n| n.to_string()).collect());
            }
            None => {}
        }
        marks.insert(node, Mark::Open);
        path.push(node);
        for next in graph.get(node).into_iter().flatten() {
            if let Some(found) = visit(next, graph, marks, path) {
                return Some(found);
            }
        }
        path.pop();
        marks.insert(node, Mark::Done);
        None
    }
    let mut marks = HashMap::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut marks, &mut Vec::new()))
}

fn scenarios() -> Vec<System> {
    let mut paths: Vec<PathBuf> = fs::read_dir(common::systems())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ssd"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| harness::ssp::load(p).unwrap_or_else(|e| panic!("{e}")))
        .collect()
}

#[test]
fn no_scenario_has_a_cycle_in_its_initialization_graph() {
    let mut models = BTreeSet::new();
    let systems = scenarios();
    assert!(systems.len() >= 7, "{} scenarios", systems.len());
    for system in &systems {
        let graph = initialization_graph(system, &committed);
        assert!(graph.len() > 50, "{}: {} nodes", system.name, graph.len());
        if let Some(found) = cycle(&graph) {
            panic!(
                "{}: initialization cycle {}",
                system.document_name,
                found.join(" -> ")
            );
        }
        models.extend((0..system.components.len()).map(|c| model_of(system, c)));
    }
    // SignalTable reads its table from its own resources, which only a
    // bundle gives it (harness bundle --input; harness/tests/cli.rs).
    let registry: BTreeSet<String> = fmu_npc::models::MODELS
        .iter()
        .map(|m| m.identifier.to_string())
        .filter(|m| m != <fmu_npc::models::SignalTable as fmi_export::Model>::IDENTIFIER)
        .collect();
    assert_eq!(
        models, registry,
        "the scenarios use every model of the registry but SignalTable"
    );
}

#[test]
fn initial_unknowns_without_dependencies_close_the_loop_of_eq_27() {
    let system = scenarios()
        .into_iter()
        .find(|s| s.document_name == "example1_random25")
        .unwrap();
    let graph = initialization_graph(&system, &undeclared);
    let found = cycle(&graph).expect("a cycle");
    // It is a cycle of the graph, through the compensator.
    for (from, to) in found.iter().zip(found.iter().cycle().skip(1)) {
        assert!(graph[from].contains(to), "{from} -> {to}");
    }
    assert!(found.len() >= 3, "{found:?}");
    assert!(found.iter().any(|n| n.starts_with("comp.")), "{found:?}");
}
