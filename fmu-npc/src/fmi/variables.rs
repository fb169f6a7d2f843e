//! A model's variable table: the single source of truth for its value
//! references, get/set dispatch, model description, GUID and documentation.

use std::ops::Range;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    /// The element name in modelDescription.xml.
    pub fn xml_name(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Start {
    pub fn xml_value(&self) -> String {
        match self {
            Start::Real(v) => format!("{v}"),
            Start::Integer(v) => v.to_string(),
            Start::Boolean(v) => v.to_string(),
            Start::String(v) => v.clone(),
        }
    }
}

/// One scalar variable. Parameters are `fixed`; inputs and outputs are
/// `discrete` (they change at samples only); outputs are `calculated`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub start: Option<Start>,
    pub description: String,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// For outputs: the inputs it depends on at the same sample.
    pub depends_on: Vec<u32>,
    /// For an element `name[i]` of an array: `i`.
    pub array_index: Option<usize>,
    /// The description of the whole array (`{i}` read as `i`), or of the scalar.
    pub summary: String,
    /// Index into the [`Values`] array of its kind.
    slot: usize,
}

impl Variable {
    pub fn variability(&self) -> &'static str {
        match self.causality {
            Causality::Parameter => "fixed",
            Causality::Input | Causality::Output => "discrete",
        }
    }

    pub fn slot(&self) -> usize {
        self.slot
    }
}

/// Handles to variables, for the model's own code.
macro_rules! scalar_handle {
    ($scalar:ident) => {
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $scalar {
            slot: usize,
            vr: u32,
        }
        impl Dependency for $scalar {
            fn value_references(&self) -> Range<u32> {
                self.vr..self.vr + 1
            }
        }
    };
}

/// A run of consecutive real variables `name[0]..name[len-1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealArray {
    slot: usize,
    vr: u32,
    len: usize,
}

impl Dependency for RealArray {
    fn value_references(&self) -> Range<u32> {
        self.vr..self.vr + self.len as u32
    }
}

/// Something an output can depend on: the value references of an input.
pub trait Dependency {
    fn value_references(&self) -> Range<u32>;
}

scalar_handle!(RealVar);
scalar_handle!(IntVar);
scalar_handle!(BoolVar);
scalar_handle!(StringVar);

/// The parameter every model has first: the sample period.
pub const TS: RealVar = RealVar { slot: 0, vr: 0 };

/// The current values of a model's variables, one array per kind.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    pub(crate) real: Vec<f64>,
    pub(crate) integer: Vec<i32>,
    pub(crate) boolean: Vec<bool>,
    pub(crate) string: Vec<String>,
}

impl Values {
    pub fn real(&self, v: RealVar) -> f64 {
        self.real[v.slot]
    }
    pub fn set_real(&mut self, v: RealVar, x: f64) {
        self.real[v.slot] = x;
    }
    pub fn reals(&self, v: RealArray) -> &[f64] {
        &self.real[v.slot..v.slot + v.len]
    }
    pub fn reals_mut(&mut self, v: RealArray) -> &mut [f64] {
        &mut self.real[v.slot..v.slot + v.len]
    }
    pub fn integer(&self, v: IntVar) -> i32 {
        self.integer[v.slot]
    }
    pub fn set_integer(&mut self, v: IntVar, x: i32) {
        self.integer[v.slot] = x;
    }
    pub fn boolean(&self, v: BoolVar) -> bool {
        self.boolean[v.slot]
    }
    pub fn set_boolean(&mut self, v: BoolVar, x: bool) {
        self.boolean[v.slot] = x;
    }
    pub fn string(&self, v: StringVar) -> &str {
        &self.string[v.slot]
    }
}

/// What get/set need to know of a value reference, packed for speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    pub kind: Kind,
    pub causality: Causality,
    pub slot: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    variables: Vec<Variable>,
    access: Vec<Access>,
    start: Values,
}

impl Table {
    /// Variables in value-reference order (value reference = index).
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The dispatch entry of every value reference, indexed by it.
    pub fn access(&self) -> &[Access] {
        &self.access
    }

    pub fn get(&self, value_reference: u32) -> Option<&Variable> {
        self.variables.get(value_reference as usize)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn start_values(&self) -> Values {
        self.start.clone()
    }

    /// A GUID derived from everything in the table that a tool relies on, and
    /// the crate version, so any change of interface gives a new GUID.
    pub fn guid(&self, model_identifier: &str) -> String {
        let mut text: Vec<u8> = Vec::with_capacity(64 * self.variables.len());
        let mut field = |bytes: &[u8]| {
            text.extend_from_slice(bytes);
            text.push(0x1f);
        };
        field(model_identifier.as_bytes());
        field(env!("CARGO_PKG_VERSION").as_bytes());
        for v in &self.variables {
            field(v.name.as_bytes());
            field(&v.value_reference.to_le_bytes());
            field(v.kind.xml_name().as_bytes());
            field(v.causality.xml_name().as_bytes());
            field(
                v.start
                    .as_ref()
                    .map_or(String::new(), Start::xml_value)
                    .as_bytes(),
            );
            field(v.unit.unwrap_or("").as_bytes());
            for bound in [v.min, v.max] {
                field(&bound.map_or([0xff; 8], f64::to_le_bytes));
            }
            for d in &v.depends_on {
                field(&d.to_le_bytes());
            }
            field(b"\n");
        }
        let hi = fnv1a(&text, 0xcbf2_9ce4_8422_2325);
        let lo = fnv1a(&text, 0x6c62_272e_07bb_0142);
        format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            hi >> 32,
            (hi >> 16) & 0xffff,
            hi & 0xffff,
            lo >> 48,
            lo & 0xffff_ffff_ffff
        )
    }
}

fn fnv1a(bytes: &[u8], basis: u64) -> u64 {
    bytes.iter().fold(basis, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Builds a table; value references are given in order of declaration,
/// starting with `Ts` at 0.
pub struct TableBuilder {
    variables: Vec<Variable>,
    start: Values,
}

impl Default for TableBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl TableBuilder {
    pub fn new() -> Self {
        let mut b = TableBuilder {
            variables: Vec::new(),
            start: Values {
                real: Vec::new(),
                integer: Vec::new(),
                boolean: Vec::new(),
                string: Vec::new(),
            },
        };
        let ts = b.real_parameter(
            "Ts",
            1.0,
            "Sample period: one fmi2DoStep advances one sample",
        );
        debug_assert_eq!(ts, TS);
        b.variables[0].unit = Some("s");
        b.variables[0].min = Some(0.0);
        b
    }

    fn push(
        &mut self,
        name: String,
        kind: Kind,
        causality: Causality,
        start: Option<Start>,
        description: String,
        depends_on: &[&dyn Dependency],
    ) -> (usize, u32) {
        self.push_element(
            name,
            kind,
            causality,
            start,
            description.clone(),
            description,
            None,
            depends_on,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn push_element(
        &mut self,
        name: String,
        kind: Kind,
        causality: Causality,
        start: Option<Start>,
        description: String,
        summary: String,
        array_index: Option<usize>,
        depends_on: &[&dyn Dependency],
    ) -> (usize, u32) {
        let slot = match kind {
            Kind::Real => self.start.real.len(),
            Kind::Integer => self.start.integer.len(),
            Kind::Boolean => self.start.boolean.len(),
            Kind::String => self.start.string.len(),
        };
        match &start {
            Some(Start::Real(v)) => self.start.real.push(*v),
            Some(Start::Integer(v)) => self.start.integer.push(*v),
            Some(Start::Boolean(v)) => self.start.boolean.push(*v),
            Some(Start::String(v)) => self.start.string.push(v.clone()),
            None => match kind {
                Kind::Real => self.start.real.push(0.0),
                Kind::Integer => self.start.integer.push(0),
                Kind::Boolean => self.start.boolean.push(false),
                Kind::String => self.start.string.push(String::new()),
            },
        }
        let vr = self.variables.len() as u32;
        let mut deps: Vec<u32> = depends_on
            .iter()
            .flat_map(|d| d.value_references())
            .collect();
        deps.sort_unstable();
        self.variables.push(Variable {
            name,
            value_reference: vr,
            kind,
            causality,
            start,
            description,
            unit: None,
            min: None,
            max: None,
            depends_on: deps,
            array_index,
            summary,
            slot,
        });
        (slot, vr)
    }

    /// Adds `name[0]..name[len-1]`; `{i}` in the description becomes the index.
    fn push_array(
        &mut self,
        name: &str,
        kind: Kind,
        causality: Causality,
        starts: Vec<Option<Start>>,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> (usize, u32, usize) {
        let len = starts.len();
        let mut first = None;
        for (i, start) in starts.into_iter().enumerate() {
            let (slot, vr) = self.push_element(
                format!("{name}[{i}]"),
                kind,
                causality,
                start,
                description.replace("{i}", &i.to_string()),
                description.replace("{i}", "i"),
                Some(i),
                depends_on,
            );
            first.get_or_insert((slot, vr));
        }
        let (slot, vr) = first.expect("arrays have at least one element");
        (slot, vr, len)
    }

    pub fn real_parameter(&mut self, name: &str, start: f64, description: &str) -> RealVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Real,
            Causality::Parameter,
            Some(Start::Real(start)),
            description.into(),
            &[],
        );
        RealVar { slot, vr }
    }

    pub fn real_parameters(&mut self, name: &str, starts: &[f64], description: &str) -> RealArray {
        let starts = starts.iter().map(|&s| Some(Start::Real(s))).collect();
        let (slot, vr, len) = self.push_array(
            name,
            Kind::Real,
            Causality::Parameter,
            starts,
            description,
            &[],
        );
        RealArray { slot, vr, len }
    }

    pub fn integer_parameter(&mut self, name: &str, start: i32, description: &str) -> IntVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Integer,
            Causality::Parameter,
            Some(Start::Integer(start)),
            description.into(),
            &[],
        );
        IntVar { slot, vr }
    }

    pub fn string_parameter(&mut self, name: &str, start: &str, description: &str) -> StringVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::String,
            Causality::Parameter,
            Some(Start::String(start.into())),
            description.into(),
            &[],
        );
        StringVar { slot, vr }
    }

    pub fn real_input(&mut self, name: &str, start: f64, description: &str) -> RealVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Real,
            Causality::Input,
            Some(Start::Real(start)),
            description.into(),
            &[],
        );
        RealVar { slot, vr }
    }

    pub fn real_inputs(&mut self, name: &str, len: usize, description: &str) -> RealArray {
        let starts = vec![Some(Start::Real(0.0)); len];
        let (slot, vr, len) =
            self.push_array(name, Kind::Real, Causality::Input, starts, description, &[]);
        RealArray { slot, vr, len }
    }

    pub fn integer_input(&mut self, name: &str, start: i32, description: &str) -> IntVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Integer,
            Causality::Input,
            Some(Start::Integer(start)),
            description.into(),
            &[],
        );
        IntVar { slot, vr }
    }

    pub fn real_output(
        &mut self,
        name: &str,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> RealVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Real,
            Causality::Output,
            None,
            description.into(),
            depends_on,
        );
        RealVar { slot, vr }
    }

    pub fn real_outputs(
        &mut self,
        name: &str,
        len: usize,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> RealArray {
        let starts = vec![None; len];
        let (slot, vr, len) = self.push_array(
            name,
            Kind::Real,
            Causality::Output,
            starts,
            description,
            depends_on,
        );
        RealArray { slot, vr, len }
    }

    pub fn integer_output(
        &mut self,
        name: &str,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> IntVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Integer,
            Causality::Output,
            None,
            description.into(),
            depends_on,
        );
        IntVar { slot, vr }
    }

    pub fn boolean_output(
        &mut self,
        name: &str,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> BoolVar {
        let (slot, vr) = self.push(
            name.into(),
            Kind::Boolean,
            Causality::Output,
            None,
            description.into(),
            depends_on,
        );
        BoolVar { slot, vr }
    }

    /// Declares the range of the variables behind `handle` in the model
    /// description (the FMU checks it when initialization ends).
    pub fn range(&mut self, handle: &dyn Dependency, min: Option<f64>, max: Option<f64>) {
        for vr in handle.value_references() {
            let v = &mut self.variables[vr as usize];
            v.min = min;
            v.max = max;
        }
    }

    pub fn build(self) -> Table {
        let access = self
            .variables
            .iter()
            .map(|v| Access {
                kind: v.kind,
                causality: v.causality,
                slot: v.slot as u32,
            })
            .collect();
        Table {
            variables: self.variables,
            access,
            start: self.start,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_follow_declaration_and_slots_follow_kind() {
        let mut b = TableBuilder::new();
        let a = b.real_parameters("A", &[1.0, 0.0, 0.5], "A coefficient {i}");
        let n = b.integer_parameter("N", 3, "horizon");
        let x = b.real_input("x", 0.0, "input");
        let y = b.real_output("y", "output", &[&x, &n]);
        let t = b.build();
        assert_eq!(t.get(0).unwrap().name, "Ts");
        assert_eq!(t.get(2).unwrap().name, "A[1]");
        assert_eq!(t.get(2).unwrap().description, "A coefficient 1");
        assert_eq!(t.by_name("y").unwrap().depends_on, vec![4, 5]);
        let v = t.start_values();
        assert_eq!(v.reals(a), &[1.0, 0.0, 0.5]);
        assert_eq!(v.integer(n), 3);
        assert_eq!(v.real(y), 0.0);
        assert_eq!(v.real(TS), 1.0);
    }

    #[test]
    fn guid_changes_with_the_interface() {
        let table = |start: f64| {
            let mut b = TableBuilder::new();
            b.real_parameter("k", start, "gain");
            b.build()
        };
        let g = table(1.0).guid("M");
        assert_eq!(g, table(1.0).guid("M"));
        assert_ne!(g, table(2.0).guid("M"));
        assert_ne!(g, table(1.0).guid("Other"));
        assert_eq!(g.len(), 38);
    }
}
