//! A model's variable table: the single source of truth for its value
//! references, get/set dispatch, model description, GUID and documentation.

use std::fmt;
use std::marker::PhantomData;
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

    /// The start value as the model description writes it.
    pub fn start_text(&self) -> Option<String> {
        self.start.as_ref().map(Start::xml_value)
    }
}

/// The current values of a model's variables, one array per kind.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    pub(crate) real: Vec<f64>,
    pub(crate) integer: Vec<i32>,
    pub(crate) boolean: Vec<bool>,
    pub(crate) string: Vec<String>,
}

/// The Rust type of each variable kind: `f64`, `i32`, `bool`, `String`.
pub trait Scalar: Clone + fmt::Debug + Send + Sync + 'static {
    const KIND: Kind;
    /// The start value as the model description writes it.
    fn start(self) -> Start;
    /// The value a variable without a start value begins with.
    fn unset() -> Self;
    fn column(values: &Values) -> &Vec<Self>;
    fn column_mut(values: &mut Values) -> &mut Vec<Self>;
}

macro_rules! scalar {
    ($ty:ty, $kind:ident, $field:ident, $unset:expr) => {
        impl Scalar for $ty {
            const KIND: Kind = Kind::$kind;
            fn start(self) -> Start {
                Start::$kind(self)
            }
            fn unset() -> Self {
                $unset
            }
            fn column(values: &Values) -> &Vec<Self> {
                &values.$field
            }
            fn column_mut(values: &mut Values) -> &mut Vec<Self> {
                &mut values.$field
            }
        }
    };
}

scalar!(f64, Real, real, 0.0);
scalar!(i32, Integer, integer, 0);
scalar!(bool, Boolean, boolean, false);
scalar!(String, String, string, String::new());

/// A handle to one variable of type `T`, for the model's own code.
pub struct Var<T> {
    slot: usize,
    vr: u32,
    kind: PhantomData<fn() -> T>,
}

/// A handle to the consecutive variables `name[0]..name[len-1]` of type `T`.
pub struct Array<T> {
    slot: usize,
    vr: u32,
    len: usize,
    kind: PhantomData<fn() -> T>,
}

// Derived impls would demand `T: Clone`; the handles are plain indices.
impl<T> Clone for Var<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Var<T> {}
impl<T> Clone for Array<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Array<T> {}

impl<T> fmt::Debug for Var<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Var(vr {})", self.vr)
    }
}
impl<T> fmt::Debug for Array<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Array(vr {}..{})", self.vr, self.vr as usize + self.len)
    }
}

impl<T> Array<T> {
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Something an output can depend on: the value references of an input.
pub trait Dependency {
    fn value_references(&self) -> Range<u32>;
}

impl<T> Dependency for Var<T> {
    fn value_references(&self) -> Range<u32> {
        self.vr..self.vr + 1
    }
}

impl<T> Dependency for Array<T> {
    fn value_references(&self) -> Range<u32> {
        self.vr..self.vr + self.len as u32
    }
}

impl Values {
    pub fn get<T: Scalar + Copy>(&self, v: Var<T>) -> T {
        T::column(self)[v.slot]
    }
    pub fn set<T: Scalar>(&mut self, v: Var<T>, x: T) {
        T::column_mut(self)[v.slot] = x;
    }
    pub fn slice<T: Scalar>(&self, a: Array<T>) -> &[T] {
        &T::column(self)[a.slot..a.slot + a.len]
    }
    pub fn slice_mut<T: Scalar>(&mut self, a: Array<T>) -> &mut [T] {
        &mut T::column_mut(self)[a.slot..a.slot + a.len]
    }
    #[inline]
    pub fn text(&self, v: Var<String>) -> &str {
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
    sample_period: Var<f64>,
}

impl Table {
    /// Variables in value-reference order (value reference = index).
    #[inline]
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The dispatch entry of every value reference, indexed by it.
    #[inline]
    pub fn access(&self) -> &[Access] {
        &self.access
    }

    #[inline]
    pub fn get(&self, value_reference: u32) -> Option<&Variable> {
        self.variables.get(value_reference as usize)
    }

    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    pub fn start_values(&self) -> Values {
        self.start.clone()
    }

    /// The parameter that holds the sample period.
    #[inline]
    pub fn sample_period(&self) -> Var<f64> {
        self.sample_period
    }

    /// A GUID derived from everything in the table that a tool relies on, and
    /// the crate version, so any change of interface gives a new GUID.
    pub fn guid(&self, model_identifier: &str, version: &str) -> String {
        let mut text: Vec<u8> = Vec::with_capacity(64 * self.variables.len());
        let mut field = |bytes: &[u8]| {
            text.extend_from_slice(bytes);
            text.push(0x1f);
        };
        field(model_identifier.as_bytes());
        field(version.as_bytes());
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

/// Builds a table; value references are given in order of declaration.
/// A model declares its sample period first ([`Self::sample_period`]).
pub struct TableBuilder {
    variables: Vec<Variable>,
    start: Values,
    sample_period: Option<Var<f64>>,
}

impl Default for TableBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl TableBuilder {
    pub fn new() -> Self {
        TableBuilder {
            variables: Vec::new(),
            start: Values {
                real: Vec::new(),
                integer: Vec::new(),
                boolean: Vec::new(),
                string: Vec::new(),
            },
            sample_period: None,
        }
    }

    /// Declares one variable (an element `name[i]` of an array when `array`
    /// gives `i` and the array's summary); `{i}` in `description` becomes `i`.
    fn push<T: Scalar>(
        &mut self,
        name: String,
        causality: Causality,
        start: Option<T>,
        description: &str,
        array: Option<(usize, String)>,
        depends_on: &[&dyn Dependency],
    ) -> (usize, u32) {
        let column = T::column_mut(&mut self.start);
        let slot = column.len();
        column.push(start.clone().unwrap_or_else(T::unset));
        let vr = self.variables.len() as u32;
        let mut deps: Vec<u32> = depends_on
            .iter()
            .flat_map(|d| d.value_references())
            .collect();
        deps.sort_unstable();
        let (array_index, summary, description) = match array {
            Some((i, summary)) => (Some(i), summary, description.replace("{i}", &i.to_string())),
            None => (None, description.to_string(), description.to_string()),
        };
        self.variables.push(Variable {
            name,
            value_reference: vr,
            kind: T::KIND,
            causality,
            start: start.map(T::start),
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

    fn scalar<T: Scalar>(
        &mut self,
        name: &str,
        causality: Causality,
        start: Option<T>,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> Var<T> {
        let (slot, vr) = self.push(
            name.to_string(),
            causality,
            start,
            description,
            None,
            depends_on,
        );
        Var {
            slot,
            vr,
            kind: PhantomData,
        }
    }

    /// Adds `name[0]..name[len-1]`, one start value each (`None` for outputs).
    fn array<T: Scalar>(
        &mut self,
        name: &str,
        causality: Causality,
        starts: Vec<Option<T>>,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> Array<T> {
        assert!(!starts.is_empty(), "array {name} has no elements");
        let summary = description.replace("{i}", "i");
        let len = starts.len();
        let mut first = None;
        for (i, start) in starts.into_iter().enumerate() {
            let element = self.push(
                format!("{name}[{i}]"),
                causality,
                start,
                description,
                Some((i, summary.clone())),
                depends_on,
            );
            first.get_or_insert(element);
        }
        let (slot, vr) = first.expect("arrays have at least one element");
        Array {
            slot,
            vr,
            len,
            kind: PhantomData,
        }
    }

    /// The sample period `Ts` (seconds, > 0), which every sampled model
    /// declares first.
    pub fn sample_period(&mut self, start: f64) -> Var<f64> {
        assert!(
            self.variables.is_empty(),
            "the sample period is declared first"
        );
        let ts = self.parameter(
            "Ts",
            start,
            "Sample period: one fmi2DoStep advances one sample",
        );
        self.variables[0].unit = Some("s");
        self.variables[0].min = Some(0.0);
        self.sample_period = Some(ts);
        ts
    }

    pub fn parameter<T: Scalar>(&mut self, name: &str, start: T, description: &str) -> Var<T> {
        self.scalar(name, Causality::Parameter, Some(start), description, &[])
    }

    /// `name[0..]`, one element per start value.
    pub fn parameters<T: Scalar>(
        &mut self,
        name: &str,
        starts: &[T],
        description: &str,
    ) -> Array<T> {
        let starts = starts.iter().cloned().map(Some).collect();
        self.array(name, Causality::Parameter, starts, description, &[])
    }

    pub fn input<T: Scalar>(&mut self, name: &str, start: T, description: &str) -> Var<T> {
        self.scalar(name, Causality::Input, Some(start), description, &[])
    }

    /// `name[0..len-1]`, each starting at `start`.
    pub fn inputs<T: Scalar>(
        &mut self,
        name: &str,
        len: usize,
        start: T,
        description: &str,
    ) -> Array<T> {
        let starts = vec![Some(start); len];
        self.array(name, Causality::Input, starts, description, &[])
    }

    /// An output computed from the committed state and the inputs in
    /// `depends_on` at the same sample.
    pub fn output<T: Scalar>(
        &mut self,
        name: &str,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> Var<T> {
        self.scalar(name, Causality::Output, None, description, depends_on)
    }

    /// `name[0..len-1]`, outputs as in [`Self::output`].
    pub fn outputs<T: Scalar>(
        &mut self,
        name: &str,
        len: usize,
        description: &str,
        depends_on: &[&dyn Dependency],
    ) -> Array<T> {
        self.array(
            name,
            Causality::Output,
            vec![None; len],
            description,
            depends_on,
        )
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

    /// The table. A model without [`Self::sample_period`] is a programming
    /// error of the model, found by the first test that builds its table.
    pub fn build(self) -> Table {
        let sample_period = self
            .sample_period
            .expect("a model declares its sample period with TableBuilder::sample_period");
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
            sample_period,
        }
    }
}

impl<T> PartialEq for Var<T> {
    fn eq(&self, other: &Self) -> bool {
        self.vr == other.vr
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_follow_declaration_and_slots_follow_kind() {
        let mut b = TableBuilder::new();
        let ts = b.sample_period(1.0);
        let a = b.parameters("A", &[1.0, 0.0, 0.5], "A coefficient {i}");
        let n = b.parameter("N", 3, "horizon");
        let x = b.input("x", 0.0, "input");
        let y = b.output::<f64>("y", "output", &[&x, &n]);
        let t = b.build();
        assert_eq!(t.get(0).unwrap().name, "Ts");
        assert_eq!(t.get(2).unwrap().name, "A[1]");
        assert_eq!(t.get(2).unwrap().description, "A coefficient 1");
        assert_eq!(t.get(2).unwrap().summary, "A coefficient i");
        assert_eq!(t.by_name("y").unwrap().depends_on, vec![4, 5]);
        let v = t.start_values();
        assert_eq!(v.slice(a), &[1.0, 0.0, 0.5]);
        assert_eq!(v.get(n), 3);
        assert_eq!(v.get(y), 0.0);
        assert_eq!(v.get(ts), 1.0);
        assert_eq!(t.sample_period(), ts);
    }

    #[test]
    fn guid_changes_with_the_interface() {
        let table = |start: f64| {
            let mut b = TableBuilder::new();
            b.sample_period(1.0);
            b.parameter("k", start, "gain");
            b.build()
        };
        let g = table(1.0).guid("M", "1");
        assert_eq!(g, table(1.0).guid("M", "1"));
        assert_ne!(g, table(2.0).guid("M", "1"));
        assert_ne!(g, table(1.0).guid("Other", "1"));
        assert_ne!(g, table(1.0).guid("M", "2"));
        assert_eq!(g.len(), 38);
    }
}
