//! What a model author writes: a variable table and three functions. Nothing
//! here knows which FMI version calls the model.

use crate::variables::{Table, TableBuilder, Values};
use state_codec::Persist;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

/// Characters of a GUID as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub const GUID_LEN: usize = 38;

/// The crate that ships the models: named in every model description, and
/// its version is part of every GUID.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Package {
    pub name: &'static str,
    pub version: &'static str,
    /// A sentence for the FMU's HTML documentation, e.g. where the models'
    /// exact behaviour is defined.
    pub documentation: &'static str,
    /// A paragraph the HTML documentation of every model of the package
    /// gives, e.g. the conventions its signals share (empty: none).
    pub conventions: &'static str,
}

/// One FMU's own code. The generic layer handles the FMI state machine,
/// value references, time and logging; the model only sees its values.
pub trait Model: Sized + Clone + Send + Persist + 'static {
    /// The modelIdentifier (and modelName).
    const IDENTIFIER: &'static str;
    /// One sentence for the model description.
    const DESCRIPTION: &'static str;
    const PACKAGE: Package;
    /// What the model reports under the `logEvents` category.
    const EVENTS: &'static str;
    /// The stop time of the model description's default experiment.
    const DEFAULT_STOP_TIME: f64;
    /// The handles to the model's variables.
    type Vars: Send + Sync + 'static;
    /// Why parameters were refused; its text names the parameter and the rule.
    type ConfigError: fmt::Display;

    /// Declares the variables, the time base first: a sampled model its
    /// sample period ([`TableBuilder::sample_period`]), a continuous-time
    /// model [`TableBuilder::continuous_time`].
    fn declare(table: &mut TableBuilder) -> Self::Vars;

    /// Where the model's one shared layout lives:
    /// `{ static CELL: LayoutCell<Vars> = LayoutCell::new(); &CELL }`.
    fn layout_cell() -> &'static LayoutCell<Self::Vars>;

    /// Validates the parameters in `values` and builds the model at sample 0.
    fn configure(
        vars: &Self::Vars,
        values: &Values,
        environment: &Environment,
    ) -> Result<Self, Self::ConfigError>;

    /// Writes the outputs of the current sample (or, in continuous time,
    /// instant) into `values`, from the committed state and the inputs in
    /// `values`; the state is unchanged.
    fn evaluate(&mut self, vars: &Self::Vars, values: &mut Values);

    /// A sampled model commits the current sample with the inputs in
    /// `values` (the layer calls it once per sample). A continuous-time
    /// model keeps this default and implements [`Self::advance`].
    fn step(&mut self, vars: &Self::Vars, values: &Values, events: &mut Events) {
        let _ = (vars, values, events);
    }

    /// A continuous-time model advances its state by `step_size` seconds
    /// (> 0) with the inputs in `values` held, or says why it cannot: the
    /// error names the signal or value and the rule. A sampled model keeps
    /// this default: the layer calls it for continuous-time models only.
    fn advance(
        &mut self,
        vars: &Self::Vars,
        values: &Values,
        step_size: f64,
        events: &mut Events,
    ) -> Result<(), String> {
        let _ = (vars, values, step_size, events);
        Ok(())
    }

    /// The model's layout, shared while any use of it is held.
    fn layout() -> LayoutRef<Self::Vars> {
        Self::layout_cell().get(Layout::of::<Self>)
    }
}

/// The FMI versions a model is exported as; each has its own identifier of
/// the model (FMI 2.0's `guid`, FMI 3.0's `instantiationToken`), a hash of
/// that version's model description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    const COUNT: usize = 2;
}

/// The identifier of model `M` for `standard`, made by `compute` the first
/// time and kept for the library's lifetime.
pub fn token<M: Model>(standard: Standard, compute: impl FnOnce() -> String) -> &'static str {
    M::layout_cell().token(standard, compute)
}

/// A GUID `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` that is a hash of `text`
/// (two 64-bit FNV-1a hashes with different bases).
pub fn guid_of(text: &[u8]) -> String {
    let fnv1a = |basis: u64| {
        text.iter().fold(basis, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (hi, lo) = (fnv1a(0xcbf2_9ce4_8422_2325), fnv1a(0x6c62_272e_07bb_0142));
    let guid = format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        hi >> 32,
        (hi >> 16) & 0xffff,
        hi & 0xffff,
        lo >> 48,
        lo & 0xffff_ffff_ffff
    );
    debug_assert_eq!(guid.len(), GUID_LEN);
    guid
}

/// Where an instance runs, as the host told it when instantiating.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Environment {
    /// The FMU's unpacked `resources` folder, if the host gave one: relative
    /// file names in parameters are resolved against it.
    pub resources: Option<PathBuf>,
}

impl Environment {
    /// `name` as a path: absolute as given, relative to the resources folder
    /// (or, without one, to the working directory).
    pub fn resolve(&self, name: &str) -> PathBuf {
        let path = Path::new(name);
        match &self.resources {
            Some(folder) if path.is_relative() => folder.join(path),
            _ => path.to_path_buf(),
        }
    }
}

/// A model's table and the handles its code uses.
pub struct Layout<V> {
    pub identifier: &'static str,
    pub package: Package,
    pub table: Table,
    pub vars: V,
}

impl<V> Layout<V> {
    fn of<M: Model<Vars = V>>() -> Self {
        let mut builder = TableBuilder::new();
        let vars = M::declare(&mut builder);
        Layout {
            identifier: M::IDENTIFIER,
            package: M::PACKAGE,
            table: builder.build(),
            vars,
        }
    }
}

/// The one copy of a model's layout shared by everyone using it.
///
/// The cell counts the [`LayoutRef`]s handed out and drops the layout when
/// the last one goes, so the tables live exactly as long as an instance (or
/// another user) needs them. (Kept in a `static` forever instead, they would
/// be orphaned, and lost, each time a host unloads the FMU's library.)
pub struct LayoutCell<V: 'static> {
    shared: Mutex<Shared<V>>,
    /// The identifier of each [`Standard`], kept for the library's lifetime
    /// in static storage (no heap, so nothing is lost when the library is
    /// unloaded).
    tokens: [OnceLock<[u8; GUID_LEN]>; Standard::COUNT],
}

struct Shared<V> {
    layout: Option<Arc<Layout<V>>>,
    users: usize,
}

impl<V> LayoutCell<V> {
    pub const fn new() -> Self {
        LayoutCell {
            shared: Mutex::new(Shared {
                layout: None,
                users: 0,
            }),
            tokens: [const { OnceLock::new() }; Standard::COUNT],
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Shared<V>> {
        // The lock guards a count and an Option; no panic leaves them half set.
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The shared layout, built by `build` when no one holds it.
    fn get(&'static self, build: impl FnOnce() -> Layout<V>) -> LayoutRef<V> {
        let mut shared = self.lock();
        let layout = match &shared.layout {
            Some(layout) => Arc::clone(layout),
            None => {
                let layout = Arc::new(build());
                shared.layout = Some(Arc::clone(&layout));
                layout
            }
        };
        shared.users += 1;
        LayoutRef { layout, cell: self }
    }

    /// The model's identifier for `standard`, made by `compute` the first time.
    fn token(&'static self, standard: Standard, compute: impl FnOnce() -> String) -> &'static str {
        let bytes = self.tokens[standard as usize].get_or_init(|| {
            let guid = compute();
            let mut bytes = [0u8; GUID_LEN];
            bytes.copy_from_slice(guid.as_bytes());
            bytes
        });
        std::str::from_utf8(bytes).expect("a GUID is ASCII")
    }
}

impl<V> Default for LayoutCell<V> {
    fn default() -> Self {
        Self::new()
    }
}

/// A use of a model's layout; the layout is freed after the last one drops.
pub struct LayoutRef<V: 'static> {
    layout: Arc<Layout<V>>,
    cell: &'static LayoutCell<V>,
}

impl<V> std::ops::Deref for LayoutRef<V> {
    type Target = Layout<V>;
    fn deref(&self) -> &Layout<V> {
        &self.layout
    }
}

impl<V> Drop for LayoutRef<V> {
    fn drop(&mut self) {
        let mut shared = self.cell.lock();
        shared.users -= 1;
        if shared.users == 0 {
            // This use's own Arc, dropped right after, is then the last.
            shared.layout = None;
        }
    }
}

/// Where a model reports notable events of a step ([`Model::EVENTS`]);
/// collected only when the host asked for the `logEvents` category.
pub struct Events<'a> {
    sink: Option<&'a mut Vec<String>>,
}

impl<'a> Events<'a> {
    #[inline]
    pub fn new(sink: Option<&'a mut Vec<String>>) -> Self {
        Events { sink }
    }

    pub fn note(&mut self, message: impl FnOnce() -> String) {
        if let Some(sink) = &mut self.sink {
            sink.push(message());
        }
    }
}
