//! The order in which a fixed-step master moves values between FMUs at each
//! communication point.
//!
//! Nodes are variables: reading an output ("get") and writing an input
//! ("set"). A connection makes a get precede the set it feeds; an output's
//! declared dependencies (`<ModelStructure><Outputs>`) make the sets of the
//! inputs it depends on precede its get. A topological order of that graph
//! visits one FMU at several points of a step when its outputs depend on
//! different inputs, which is what a loop with same-sample paths needs.
//! Consecutive nodes of one FMU, direction and type are merged into one call.
//!
//! The work is linear in the ports, connections and declared dependencies
//! (up to the logarithm of the ordered sets): an output that declares no
//! dependencies waits for one point per component, "every input set",
//! rather than for each input, and the choice among the ready nodes is an
//! indexed lookup.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::fmt;

/// The value types that can flow along connections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
}

/// What the scheduler needs to know of one variable of one component.
#[derive(Clone, Debug, PartialEq)]
pub struct Port {
    pub name: String,
    pub value_reference: u32,
    pub kind: Kind,
    pub role: Role,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    Input,
    /// An output and the inputs (indices into the component's ports) its value
    /// depends on at the same communication point; `None` when the model
    /// description does not say, which means every input.
    Output {
        depends_on: Option<Vec<usize>>,
    },
    /// Parameters and everything else: readable, not connectable as a target.
    Other,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ComponentPorts {
    pub name: String,
    pub ports: Vec<Port>,
}

/// A variable of a component: `(component index, port index)`.
pub type PortRef = (usize, usize);

/// Where an input's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// An output of a component.
    Port(PortRef),
    /// An external signal (e.g. a column of an input file), by index.
    External(usize),
}

/// How outputs are evaluated within a communication point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// In dependency order: same-sample paths see this sample's values.
    DependencyOrder,
    /// Every output first, then every input: each FMU sees the values of the
    /// previous communication point (a one-step delay on feedthrough paths).
    Jacobi,
}

/// One FMI call of the schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct Op {
    pub component: usize,
    pub direction: Direction,
    pub kind: Kind,
    pub value_references: Vec<u32>,
    /// Slots of the signal store, one per value reference.
    pub slots: Vec<usize>,
}

impl Op {
    /// The slots as one range when they follow each other, as they do for
    /// an array read whole or set from one: the values then move without
    /// a gather or scatter.
    pub fn slot_range(&self) -> Option<std::ops::Range<usize>> {
        let first = *self.slots.first()?;
        let consecutive = self.slots.iter().zip(first..).all(|(&s, n)| s == n);
        consecutive.then(|| first..first + self.slots.len())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Direction {
    Get,
    Set,
}

/// The calls to make at each communication point, and the signal store's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    pub ops: Vec<Op>,
    /// The kind of each slot of the signal store.
    pub slot_kinds: Vec<Kind>,
    /// The slot holding each read variable.
    pub slot_of_port: HashMap<PortRef, usize>,
    /// The slot holding each external signal.
    pub slot_of_external: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ScheduleError {
    /// A cycle of same-sample dependencies, as `component.variable` names.
    AlgebraicLoop(Vec<String>),
    /// Two connected variables have different types.
    KindMismatch {
        from: String,
        to: String,
        from_kind: Kind,
        to_kind: Kind,
    },
    /// A connection ends at something that is not an input.
    NotAnInput(String),
    /// A connection starts at something that is not an output.
    NotAnOutput(String),
}

impl fmt::Display for ScheduleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScheduleError::AlgebraicLoop(cycle) => write!(
                f,
                "algebraic loop: every variable on the cycle {} depends on the previous one \
                 at the same communication point (break it with a delay, or use --jacobi)",
                cycle.join(" -> ")
            ),
            ScheduleError::KindMismatch {
                from,
                to,
                from_kind,
                to_kind,
            } => write!(
                f,
                "connection {from} -> {to} joins a {from_kind:?} to a {to_kind:?}"
            ),
            ScheduleError::NotAnInput(v) => {
                write!(f, "connection ends at {v}, which is not an input")
            }
            ScheduleError::NotAnOutput(v) => {
                write!(f, "connection starts at {v}, which is not an output")
            }
        }
    }
}

impl std::error::Error for ScheduleError {}

fn full_name(components: &[ComponentPorts], (c, p): PortRef) -> String {
    format!("{}.{}", components[c].name, components[c].ports[p].name)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Node {
    direction: Direction,
    port: PortRef,
}

/// A vertex of the dependency graph: a call, or the point at which every
/// input of a component that is set has been set, which the outputs
/// without declared dependencies wait for (one vertex and n + m edges
/// instead of n × m edges for n such inputs and m such outputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Vertex {
    Call(Node),
    InputsSet(usize),
}

/// Builds the schedule.
///
/// `inputs` lists every input that is set at each communication point and
/// where its value comes from; `recorded` lists further variables to read
/// every step (outputs, or any other readable variable).
pub fn build(
    components: &[ComponentPorts],
    inputs: &[(PortRef, Source)],
    recorded: &[PortRef],
    mode: Mode,
) -> Result<Schedule, ScheduleError> {
    let port = |r: PortRef| &components[r.0].ports[r.1];

    // The nodes and the edges between them.
    let mut nodes: BTreeSet<Node> = BTreeSet::new();
    let mut edges: Vec<(Vertex, Vertex)> = Vec::new();
    for &(target, source) in inputs {
        if port(target).role != Role::Input {
            return Err(ScheduleError::NotAnInput(full_name(components, target)));
        }
        let set = Node {
            direction: Direction::Set,
            port: target,
        };
        nodes.insert(set);
        if let Source::Port(from) = source {
            if !matches!(port(from).role, Role::Output { .. }) {
                return Err(ScheduleError::NotAnOutput(full_name(components, from)));
            }
            if port(from).kind != port(target).kind {
                return Err(ScheduleError::KindMismatch {
                    from: full_name(components, from),
                    to: full_name(components, target),
                    from_kind: port(from).kind,
                    to_kind: port(target).kind,
                });
            }
            let get = Node {
                direction: Direction::Get,
                port: from,
            };
            nodes.insert(get);
            edges.push((Vertex::Call(get), Vertex::Call(set)));
        }
    }
    for &r in recorded {
        nodes.insert(Node {
            direction: Direction::Get,
            port: r,
        });
    }
    let is_set: HashSet<PortRef> = inputs.iter().map(|(t, _)| *t).collect();
    let set = |port: PortRef| {
        Vertex::Call(Node {
            direction: Direction::Set,
            port,
        })
    };
    // The inputs of each component that are set, in port order, found once.
    let mut set_inputs: Vec<Vec<usize>> = vec![Vec::new(); components.len()];
    for &(c, p) in &is_set {
        set_inputs[c].push(p);
    }
    let mut waited_for = vec![false; components.len()];
    for &node in &nodes {
        if node.direction != Direction::Get {
            continue;
        }
        let (c, p) = node.port;
        let get = Vertex::Call(node);
        match &port(node.port).role {
            Role::Output {
                depends_on: Some(d),
            } => edges.extend(
                d.iter()
                    .filter(|&&i| is_set.contains(&(c, i)))
                    .map(|&i| (set((c, i)), get)),
            ),
            Role::Output { depends_on: None } if !set_inputs[c].is_empty() => {
                if !waited_for[c] {
                    waited_for[c] = true;
                    set_inputs[c].sort_unstable();
                    edges.extend(
                        set_inputs[c]
                            .iter()
                            .map(|&i| (set((c, i)), Vertex::InputsSet(c))),
                    );
                }
                edges.push((Vertex::InputsSet(c), get));
            }
            // Reading an input back shows the value set this step.
            Role::Input if is_set.contains(&(c, p)) => edges.push((set((c, p)), get)),
            _ => {}
        }
    }
    let order = match mode {
        Mode::DependencyOrder => topological_order(components, &nodes, &edges)?,
        Mode::Jacobi => jacobi_order(components, &nodes),
    };

    // Signal slots: one per read variable and one per external signal.
    let mut slot_kinds = Vec::new();
    let mut slot_of_port = HashMap::new();
    for node in &order {
        if node.direction == Direction::Get {
            slot_of_port.entry(node.port).or_insert_with(|| {
                slot_kinds.push(port(node.port).kind);
                slot_kinds.len() - 1
            });
        }
    }
    let externals = inputs
        .iter()
        .filter_map(|(_, s)| match s {
            Source::External(e) => Some(*e),
            Source::Port(_) => None,
        })
        .max()
        .map_or(0, |m| m + 1);
    let mut slot_of_external = vec![usize::MAX; externals];
    for &(target, source) in inputs {
        if let Source::External(e) = source
            && slot_of_external[e] == usize::MAX
        {
            slot_kinds.push(port(target).kind);
            slot_of_external[e] = slot_kinds.len() - 1;
        }
    }
    let source_of: HashMap<PortRef, Source> = inputs.iter().copied().collect();

    let mut ops: Vec<Op> = Vec::new();
    for node in order {
        let slot = match node.direction {
            Direction::Get => slot_of_port[&node.port],
            Direction::Set => match source_of[&node.port] {
                Source::Port(from) => slot_of_port[&from],
                Source::External(e) => slot_of_external[e],
            },
        };
        let kind = port(node.port).kind;
        let vr = port(node.port).value_reference;
        match ops.last_mut() {
            Some(op)
                if op.component == node.port.0
                    && op.direction == node.direction
                    && op.kind == kind =>
            {
                op.value_references.push(vr);
                op.slots.push(slot);
            }
            _ => ops.push(Op {
                component: node.port.0,
                direction: node.direction,
                kind,
                value_references: vec![vr],
                slots: vec![slot],
            }),
        }
    }
    Ok(Schedule {
        ops,
        slot_kinds,
        slot_of_port,
        slot_of_external,
    })
}

/// Every output read first, then every input set, then inputs read back.
fn jacobi_order(components: &[ComponentPorts], nodes: &BTreeSet<Node>) -> Vec<Node> {
    let phase = |n: &Node| match (n.direction, &components[n.port.0].ports[n.port.1].role) {
        (Direction::Get, Role::Input) => 2,
        (Direction::Get, _) => 0,
        (Direction::Set, _) => 1,
    };
    let mut order: Vec<Node> = nodes.iter().copied().collect();
    // A stable sort keeps each phase in component order, so calls merge.
    order.sort_by_key(phase);
    order
}

/// The calls ready to be placed, indexed for the choice that
/// [`topological_order`] makes.
#[derive(Default)]
struct Ready {
    /// In node order, for the smallest.
    all: BTreeSet<Node>,
    /// By component, direction, type and port: a call to merge with the last.
    by_call: BTreeSet<(usize, Direction, Kind, usize)>,
    /// By component, then in node order: a call of the last one's component.
    by_component: BTreeSet<(usize, Direction, usize)>,
}

impl Ready {
    fn insert(&mut self, n: Node, kind: Kind) {
        let (c, p) = n.port;
        self.all.insert(n);
        self.by_call.insert((c, n.direction, kind, p));
        self.by_component.insert((c, n.direction, p));
    }

    fn remove(&mut self, n: Node, kind: Kind) {
        let (c, p) = n.port;
        self.all.remove(&n);
        self.by_call.remove(&(c, n.direction, kind, p));
        self.by_component.remove(&(c, n.direction, p));
    }

    /// A ready call of the same component, direction and type as `last`,
    /// else one of the same component, else the smallest; the first in node
    /// order in each case.
    fn choose(&self, last: Option<(Node, Kind)>) -> Option<Node> {
        let node = |c, direction, p| Node {
            direction,
            port: (c, p),
        };
        if let Some((last, kind)) = last {
            let (c, d) = (last.port.0, last.direction);
            if let Some(&(c, d, _, p)) = self
                .by_call
                .range((c, d, kind, 0)..=(c, d, kind, usize::MAX))
                .next()
            {
                return Some(node(c, d, p));
            }
            let component = (c, Direction::Get, 0)..=(c, Direction::Set, usize::MAX);
            if let Some(&(c, d, p)) = self.by_component.range(component).next() {
                return Some(node(c, d, p));
            }
        }
        self.all.first().copied()
    }
}

/// Kahn's algorithm. Among the ready nodes it prefers one of the same
/// component, direction and type as the node just placed, then one of the
/// same component, so that calls can be merged; otherwise the smallest.
/// An "every input set" vertex is passed as soon as it is reached.
fn topological_order(
    components: &[ComponentPorts],
    nodes: &BTreeSet<Node>,
    edges: &[(Vertex, Vertex)],
) -> Result<Vec<Node>, ScheduleError> {
    let mut indegree: HashMap<Vertex, usize> =
        nodes.iter().map(|n| (Vertex::Call(*n), 0)).collect();
    let mut successors: HashMap<Vertex, Vec<Vertex>> = HashMap::new();
    for &(a, b) in edges {
        indegree.entry(a).or_insert(0);
        *indegree.entry(b).or_insert(0) += 1;
        successors.entry(a).or_default().push(b);
    }
    let kind = |n: &Node| components[n.port.0].ports[n.port.1].kind;
    let mut ready = Ready::default();
    for n in nodes {
        if indegree[&Vertex::Call(*n)] == 0 {
            ready.insert(*n, kind(n));
        }
    }
    let mut order: Vec<Node> = Vec::with_capacity(nodes.len());
    while let Some(next) = ready.choose(order.last().map(|n| (*n, kind(n)))) {
        ready.remove(next, kind(&next));
        order.push(next);
        let mut passed = vec![Vertex::Call(next)];
        while let Some(v) = passed.pop() {
            for s in successors.get(&v).into_iter().flatten() {
                let d = indegree.get_mut(s).expect("successors are vertices");
                *d -= 1;
                if *d == 0 {
                    match *s {
                        Vertex::Call(n) => ready.insert(n, kind(&n)),
                        Vertex::InputsSet(_) => passed.push(*s),
                    }
                }
            }
        }
    }
    if order.len() == nodes.len() {
        return Ok(order);
    }
    Err(ScheduleError::AlgebraicLoop(find_cycle(
        components, &indegree, edges,
    )))
}

/// A cycle among the vertices Kahn's algorithm could not place (those left
/// with predecessors), as names ending where it starts. Each of them has a
/// predecessor among them, so walking back from one must come round.
fn find_cycle(
    components: &[ComponentPorts],
    indegree: &HashMap<Vertex, usize>,
    edges: &[(Vertex, Vertex)],
) -> Vec<String> {
    let left = |v: &Vertex| indegree[v] > 0;
    let mut predecessor: BTreeMap<Vertex, Vertex> = BTreeMap::new();
    for (a, b) in edges.iter().filter(|(a, b)| left(a) && left(b)) {
        predecessor.entry(*b).or_insert(*a);
    }
    let (&start, _) = predecessor
        .first_key_value()
        .expect("a vertex that could not be placed has a predecessor that could not be");
    let mut path = Vec::new();
    let mut seen: HashMap<Vertex, usize> = HashMap::new();
    let mut v = start;
    while let std::collections::hash_map::Entry::Vacant(slot) = seen.entry(v) {
        slot.insert(path.len());
        path.push(v);
        v = predecessor[&v];
    }
    // `path[seen[v]..]` is the cycle walked backwards.
    let mut cycle: Vec<String> = path[seen[&v]..]
        .iter()
        .rev()
        .filter_map(|v| match v {
            Vertex::Call(n) => Some(full_name(components, n.port)),
            Vertex::InputsSet(_) => None,
        })
        .collect();
    cycle.push(cycle[0].clone());
    cycle.dedup();
    cycle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_that_follow_each_other_form_a_range() {
        let op = |slots: Vec<usize>| Op {
            component: 0,
            direction: Direction::Get,
            kind: Kind::Real,
            value_references: (0..slots.len() as u32).collect(),
            slots,
        };
        assert_eq!(op(vec![4, 5, 6]).slot_range(), Some(4..7));
        assert_eq!(op(vec![9]).slot_range(), Some(9..10));
        assert_eq!(op(vec![4, 6, 7]).slot_range(), None);
        assert_eq!(op(vec![5, 4]).slot_range(), None);
        assert_eq!(op(vec![]).slot_range(), None);
    }

    fn port(name: &str, vr: u32, kind: Kind, role: Role) -> Port {
        Port {
            name: name.into(),
            value_reference: vr,
            kind,
            role,
        }
    }

    /// The paper's loop: plant, compensator, two channels, generator, with
    /// the dependencies the FMUs declare.
    fn npc_loop() -> (Vec<ComponentPorts>, Vec<(PortRef, Source)>) {
        use Kind::*;
        use Role::*;
        let out = |deps: &[usize]| Output {
            depends_on: Some(deps.to_vec()),
        };
        let plant = ComponentPorts {
            name: "plant".into(),
            ports: vec![port("u", 10, Real, Input), port("y", 11, Real, out(&[]))],
        };
        // comp: ctrl.stamp(0) ctrl.u(1) y(2) | u(3) <- 0,1 | meas.stamp(4) meas.y(5) <- 2
        let comp = ComponentPorts {
            name: "comp".into(),
            ports: vec![
                port("ctrl.stamp", 20, Integer, Input),
                port("ctrl.u", 21, Real, Input),
                port("y", 22, Real, Input),
                port("u", 23, Real, out(&[0, 1])),
                port("meas.stamp", 24, Integer, out(&[2])),
                port("meas.y", 25, Real, out(&[2])),
            ],
        };
        let channel = |name: &str| ComponentPorts {
            name: name.into(),
            ports: vec![
                port("in.stamp", 30, Integer, Input),
                port("in.x", 31, Real, Input),
                port("out.stamp", 32, Integer, out(&[0, 1])),
                port("out.x", 33, Real, out(&[0, 1])),
            ],
        };
        let generator = ComponentPorts {
            name: "gen".into(),
            ports: vec![
                port("meas.stamp", 40, Integer, Input),
                port("meas.y", 41, Real, Input),
                port("r", 42, Real, Input),
                port("ctrl.stamp", 43, Integer, out(&[0, 1, 2])),
                port("ctrl.u", 44, Real, out(&[0, 1, 2])),
            ],
        };
        let components = vec![plant, comp, channel("bwd"), generator, channel("fwd")];
        let (plant, comp, bwd, gen_, fwd) = (0, 1, 2, 3, 4);
        let inputs = vec![
            ((comp, 2), Source::Port((plant, 1))),
            ((bwd, 0), Source::Port((comp, 4))),
            ((bwd, 1), Source::Port((comp, 5))),
            ((gen_, 0), Source::Port((bwd, 2))),
            ((gen_, 1), Source::Port((bwd, 3))),
            ((gen_, 2), Source::External(0)),
            ((fwd, 0), Source::Port((gen_, 3))),
            ((fwd, 1), Source::Port((gen_, 4))),
            ((comp, 0), Source::Port((fwd, 2))),
            ((comp, 1), Source::Port((fwd, 3))),
            ((plant, 0), Source::Port((comp, 3))),
        ];
        (components, inputs)
    }

    fn describe(components: &[ComponentPorts], s: &Schedule) -> Vec<String> {
        s.ops
            .iter()
            .map(|op| {
                let c = &components[op.component];
                let names: Vec<&str> = op
                    .value_references
                    .iter()
                    .map(|vr| {
                        c.ports
                            .iter()
                            .find(|p| p.value_reference == *vr)
                            .map(|p| p.name.as_str())
                            .unwrap()
                    })
                    .collect();
                format!("{:?} {}.{}", op.direction, c.name, names.join("+"))
            })
            .collect()
    }

    /// Checks that every op only reads slots written earlier in the step.
    fn assert_reads_follow_writes(inputs: &[(PortRef, Source)], s: &Schedule) {
        let mut written: BTreeSet<usize> = s.slot_of_external.iter().copied().collect();
        for op in &s.ops {
            match op.direction {
                Direction::Get => written.extend(op.slots.iter().copied()),
                Direction::Set => {
                    for slot in &op.slots {
                        assert!(
                            written.contains(slot),
                            "{:?} reads slot {slot} before it is written",
                            op
                        );
                    }
                }
            }
        }
        assert_eq!(
            s.ops
                .iter()
                .filter(|o| o.direction == Direction::Set)
                .map(|o| o.slots.len())
                .sum::<usize>(),
            inputs.len()
        );
    }

    #[test]
    fn the_npc_loop_visits_the_compensator_twice_in_dependency_order() {
        let (components, inputs) = npc_loop();
        let s = build(&components, &inputs, &[], Mode::DependencyOrder).unwrap();
        assert_reads_follow_writes(&inputs, &s);
        let text = describe(&components, &s);
        let position = |needle: &str| {
            text.iter()
                .position(|t| t == needle)
                .unwrap_or_else(|| panic!("{needle} in {text:?}"))
        };
        // The measurement path goes first, then the controls, then u.
        assert!(position("Get plant.y") < position("Set comp.y"));
        assert!(position("Set comp.y") < position("Get comp.meas.y"));
        assert!(position("Get comp.meas.y") < position("Set bwd.in.x"));
        assert!(position("Get gen.ctrl.u") < position("Set fwd.in.x"));
        assert!(position("Set comp.ctrl.u") < position("Get comp.u"));
        assert!(position("Get comp.u") < position("Set plant.u"));
        // Gets of a component's outputs with the same dependencies and type are one call.
        assert!(
            text.iter().filter(|t| t.starts_with("Get gen.")).count() == 2,
            "{text:?}"
        );
    }

    #[test]
    fn jacobi_reads_every_output_before_setting_any_input() {
        let (components, inputs) = npc_loop();
        let s = build(&components, &inputs, &[], Mode::Jacobi).unwrap();
        let first_set = s
            .ops
            .iter()
            .position(|o| o.direction == Direction::Set)
            .unwrap();
        assert!(
            s.ops[first_set..]
                .iter()
                .all(|o| o.direction == Direction::Set)
        );
        assert_reads_follow_writes(&inputs, &s);
    }

    #[test]
    fn an_algebraic_loop_is_named_variable_by_variable() {
        use Kind::Real;
        let feedthrough = |name: &str| ComponentPorts {
            name: name.into(),
            ports: vec![
                port("u", 0, Real, Role::Input),
                port(
                    "y",
                    1,
                    Real,
                    Role::Output {
                        depends_on: Some(vec![0]),
                    },
                ),
            ],
        };
        let components = vec![feedthrough("a"), feedthrough("b")];
        let inputs = vec![
            ((1, 0), Source::Port((0, 1))),
            ((0, 0), Source::Port((1, 1))),
        ];
        let err = build(&components, &inputs, &[], Mode::DependencyOrder).unwrap_err();
        let ScheduleError::AlgebraicLoop(cycle) = &err else {
            panic!("{err}")
        };
        assert_eq!(cycle.first(), cycle.last());
        for v in ["a.u", "a.y", "b.u", "b.y"] {
            assert!(cycle.iter().any(|c| c == v), "{v} on {cycle:?}");
        }
        assert!(err.to_string().contains("algebraic loop"));
        // Jacobi stepping has no same-sample paths, so no loop.
        assert!(build(&components, &inputs, &[], Mode::Jacobi).is_ok());
    }

    #[test]
    fn undeclared_dependencies_mean_every_input() {
        use Kind::Real;
        let components = vec![
            ComponentPorts {
                name: "src".into(),
                ports: vec![port(
                    "y",
                    0,
                    Real,
                    Role::Output {
                        depends_on: Some(vec![]),
                    },
                )],
            },
            ComponentPorts {
                name: "opaque".into(),
                ports: vec![
                    port("u", 0, Real, Role::Input),
                    port("y", 1, Real, Role::Output { depends_on: None }),
                ],
            },
        ];
        let inputs = vec![((1, 0), Source::Port((0, 0)))];
        let s = build(&components, &inputs, &[(1, 1)], Mode::DependencyOrder).unwrap();
        let text = describe(&components, &s);
        assert_eq!(text, vec!["Get src.y", "Set opaque.u", "Get opaque.y"]);
    }

    #[test]
    fn connections_check_direction_and_type() {
        use Kind::*;
        let components = vec![ComponentPorts {
            name: "c".into(),
            ports: vec![
                port("i", 0, Integer, Role::Input),
                port(
                    "r",
                    1,
                    Real,
                    Role::Output {
                        depends_on: Some(vec![]),
                    },
                ),
                port("p", 2, Real, Role::Other),
            ],
        }];
        let mismatch = build(
            &components,
            &[((0, 0), Source::Port((0, 1)))],
            &[],
            Mode::DependencyOrder,
        );
        assert!(matches!(mismatch, Err(ScheduleError::KindMismatch { .. })));
        let not_input = build(
            &components,
            &[((0, 2), Source::Port((0, 1)))],
            &[],
            Mode::DependencyOrder,
        );
        assert_eq!(not_input, Err(ScheduleError::NotAnInput("c.p".into())));
        let not_output = build(
            &components,
            &[((0, 0), Source::Port((0, 2)))],
            &[],
            Mode::DependencyOrder,
        );
        assert_eq!(not_output, Err(ScheduleError::NotAnOutput("c.p".into())));
    }
}
