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

/// When a variable's value may change (FMI's `variability`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// A parameter: set before initialization ends, then fixed.
    Fixed,
    /// Changes at communication points only: every variable of a sampled
    /// model, and the Integer and Boolean ones of a continuous-time model.
    Discrete,
    /// A Real input or output of a continuous-time model.
    Continuous,
}

impl Variability {
    pub fn xml_name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// How a variable moves in the decoupled timing ([`crate::Timing::Decoupled`]),
/// where no output may depend on an input of the same communication point
/// and a sample is committed at the last communication point of its span.
#[derive(Clone, Debug, PartialEq)]
pub enum Decoupled {
    /// An output that depends on no input, a parameter, or an input taken
    /// as last set: the same in either timing.
    Unchanged,
    /// An input a sampler takes at the sample's instant: the value set at
    /// the first communication point of the sample's span serves the whole
    /// sample (a continuous plant's output moves on meanwhile).
    AtInstant,
    /// What the same-sample FMU showed one communication step before, and
    /// `idle` before the first step.
    Delayed { idle: Start },
    /// When the variant holds it: its value for the next sample, computed
    /// when the current one is committed, from the new state and the inputs
    /// as they were (the model makes sure that inputs already committed
    /// change nothing: a packet it holds already, say), held for the whole
    /// sample. Otherwise as [`Decoupled::Delayed`].
    Anticipated { idle: Start },
}

/// How a model's time advances; its table declares one, before anything else.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeBase {
    /// Sampled at the period held in this parameter ([`TableBuilder::sample_period`]).
    Sampled(Var<f64>),
    /// Continuous time ([`TableBuilder::continuous_time`]): any communication
    /// step; `default_step` is the default experiment's.
    Continuous { default_step: f64 },
}

/// One scalar variable. Parameters are `fixed`; inputs and outputs are
/// `discrete` in a sampled model (they change at samples only), and the Real
/// ones `continuous` in a continuous-time model; outputs are `calculated`.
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
    /// What it shows in the decoupled timing.
    pub decoupled: Decoupled,
    /// For an element `name[i]` of an array: `i`.
    pub array_index: Option<usize>,
    /// The description of the whole array (`{i}` read as `i`), or of the scalar.
    pub summary: String,
    pub variability: Variability,
    /// Index into the [`Values`] array of its kind.
    slot: usize,
}

impl Variable {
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
    time_base: TimeBase,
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

    pub fn time_base(&self) -> TimeBase {
        self.time_base
    }

    /// The parameter that holds the sample period, for a sampled model.
    pub fn sample_period(&self) -> Option<Var<f64>> {
        match self.time_base {
            TimeBase::Sampled(ts) => Some(ts),
            TimeBase::Continuous { .. } => None,
        }
    }

    /// The default experiment's step: the sample period's start value, or
    /// the continuous-time model's default step.
    pub fn default_step(&self) -> f64 {
        match self.time_base {
            TimeBase::Sampled(ts) => self.start.get(ts),
            TimeBase::Continuous { default_step } => default_step,
        }
    }

    /// Makes `start` the start value of the variable `value_reference` (of
    /// its kind), in the model description and the start values alike.
    pub(crate) fn set_start(&mut self, value_reference: u32, start: Start) {
        let v = &mut self.variables[value_reference as usize];
        let slot = v.slot;
        match &start {
            Start::Real(x) => self.start.real[slot] = *x,
            Start::Integer(x) => self.start.integer[slot] = *x,
            Start::Boolean(x) => self.start.boolean[slot] = *x,
            Start::String(x) => self.start.string[slot] = x.clone(),
        }
        v.start = Some(start);
    }

    /// Whether some output is anticipated in the decoupled timing.
    pub fn has_anticipated(&self) -> bool {
        self.variables
            .iter()
            .any(|v| matches!(v.decoupled, Decoupled::Anticipated { .. }))
    }

    /// The input variables, in value-reference order.
    pub fn inputs(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
    }

    /// The parameters, in value-reference order.
    pub fn parameters(&self) -> impl Iterator<Item = &Variable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
    }
}

/// Builds a table; value references are given in order of declaration.
/// A model declares its time base first: its sample period
/// ([`Self::sample_period`]) or that it runs in continuous time
/// ([`Self::continuous_time`]).
pub struct TableBuilder {
    variables: Vec<Variable>,
    start: Values,
    time_base: Option<TimeBase>,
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
            time_base: None,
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
        let decoupled = if causality == Causality::Output && !deps.is_empty() {
            Decoupled::Delayed {
                idle: T::unset().start(),
            }
        } else {
            Decoupled::Unchanged
        };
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
            decoupled,
            array_index,
            summary,
            // Set by `build`, which knows the time base.
            variability: Variability::Discrete,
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

    /// The sample period `Ts` (seconds, > 0) of a sampled model: its first
    /// declaration.
    pub fn sample_period(&mut self, start: f64) -> Var<f64> {
        self.first_declaration("the sample period");
        let ts = self.parameter(
            "Ts",
            start,
            "Sample period: the FMU samples every Ts seconds after the start",
        );
        self.variables[0].unit = Some("s");
        self.variables[0].min = Some(0.0);
        self.time_base = Some(TimeBase::Sampled(ts));
        ts
    }

    /// Declares a continuous-time model, whose default experiment steps by
    /// `default_step` seconds (> 0): its first declaration.
    pub fn continuous_time(&mut self, default_step: f64) {
        self.first_declaration("continuous time");
        assert!(
            default_step.is_finite() && default_step > 0.0,
            "the default step {default_step} is finite and > 0"
        );
        self.time_base = Some(TimeBase::Continuous { default_step });
    }

    fn first_declaration(&self, what: &str) {
        assert!(
            self.variables.is_empty() && self.time_base.is_none(),
            "{what} is declared first, and a table has one time base"
        );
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

    /// In the decoupled timing `output` (which depends on inputs) shows
    /// what the same-sample FMU showed one communication step before; before
    /// the first step, `idle` (by default 0, false or the empty string).
    pub fn idle<T: Scalar>(&mut self, output: &Var<T>, idle: T) {
        let v = &mut self.variables[output.vr as usize];
        v.decoupled = match v.decoupled {
            Decoupled::Delayed { .. } => Decoupled::Delayed { idle: idle.start() },
            Decoupled::Anticipated { .. } => Decoupled::Anticipated { idle: idle.start() },
            Decoupled::Unchanged | Decoupled::AtInstant => {
                panic!("{} is not an output that depends on inputs", v.name)
            }
        };
    }

    /// In the decoupled timing `input` is taken at each sample's instant
    /// ([`Decoupled::AtInstant`]).
    pub fn at_instant<T: Scalar>(&mut self, input: &Var<T>) {
        let v = &mut self.variables[input.vr as usize];
        assert!(v.causality == Causality::Input, "{} is an input", v.name);
        v.decoupled = Decoupled::AtInstant;
    }

    /// In the decoupled timing, when the variant holds them, `outputs` show
    /// their values for the next sample, computed when the current one is
    /// committed, for the whole sample ([`Decoupled::Anticipated`]).
    pub fn anticipated(&mut self, outputs: &[&dyn Dependency]) {
        for vr in outputs.iter().flat_map(|o| o.value_references()) {
            let v = &mut self.variables[vr as usize];
            let Decoupled::Delayed { idle } = &v.decoupled else {
                panic!("{} is an output that depends on inputs", v.name);
            };
            v.decoupled = Decoupled::Anticipated { idle: idle.clone() };
        }
    }

    /// The table. A model that declares no time base is a programming error
    /// of the model, found by the first test that builds its table.
    pub fn build(mut self) -> Table {
        let time_base = self.time_base.expect(
            "a model declares its time base with TableBuilder::sample_period or \
             TableBuilder::continuous_time",
        );
        let continuous = matches!(time_base, TimeBase::Continuous { .. });
        for v in &mut self.variables {
            v.variability = match v.causality {
                Causality::Parameter => Variability::Fixed,
                _ if continuous && v.kind == Kind::Real => Variability::Continuous,
                _ => Variability::Discrete,
            };
        }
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
            time_base,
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
        assert_eq!(t.sample_period(), Some(ts));
        assert_eq!(t.default_step(), 1.0);
        assert_eq!(t.get(0).unwrap().variability, Variability::Fixed);
        assert_eq!(t.by_name("x").unwrap().variability, Variability::Discrete);
        assert_eq!(t.by_name("y").unwrap().variability, Variability::Discrete);
    }

    #[test]
    fn a_continuous_time_table_has_no_sample_period_and_continuous_reals() {
        let mut b = TableBuilder::new();
        b.continuous_time(0.05);
        let k = b.parameter("k", 2.0, "gain");
        let x = b.input("x", 0.0, "input");
        let n = b.input("n", 0, "count");
        b.output::<f64>("y", "output", &[&x]);
        let t = b.build();
        assert_eq!(t.sample_period(), None);
        assert_eq!(t.default_step(), 0.05);
        assert_eq!(t.time_base(), TimeBase::Continuous { default_step: 0.05 });
        let variability = |name| t.by_name(name).unwrap().variability;
        assert_eq!(variability("k"), Variability::Fixed);
        assert_eq!(variability("x"), Variability::Continuous);
        assert_eq!(variability("n"), Variability::Discrete);
        assert_eq!(variability("y"), Variability::Continuous);
        assert_eq!(t.parameters().count(), 1);
        assert_eq!(t.start_values().get(k), 2.0);
        assert_eq!(t.start_values().get(n), 0);
    }

    #[test]
    #[should_panic(expected = "declared first")]
    fn the_time_base_comes_first() {
        let mut b = TableBuilder::new();
        b.parameter("k", 2.0, "gain");
        b.sample_period(1.0);
    }

    #[test]
    #[should_panic(expected = "declares its time base")]
    fn a_table_needs_a_time_base() {
        TableBuilder::new().build();
    }
}
