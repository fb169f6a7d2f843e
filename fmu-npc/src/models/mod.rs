//! The six FMUs and their registry. Each model is its variable table and
//! its step; the FMI machinery is the generic `fmi-export` layer.

pub mod arx_plant;
pub mod continuous_plant;
pub mod network_delay;
pub mod npc_compensator;
pub mod npc_generator;
pub mod signal_table;

pub use arx_plant::ArxPlant;
pub use continuous_plant::ContinuousPlant;
pub use network_delay::NetworkDelay;
pub use npc_compensator::NpcCompensator;
pub use npc_generator::NpcGenerator;
pub use signal_table::SignalTable;

use crate::packet::Verdict;
use fmi_export::{Events, ModelEntry, Package, entry};

/// Every model of this binary, once: the FMI functions instantiate from it,
/// `harness pack` packs it, the documents and the generic tests follow it.
pub static MODELS: &[ModelEntry] = &[
    entry::<NpcGenerator>(),
    entry::<NpcCompensator>(),
    entry::<NetworkDelay>(),
    entry::<ArxPlant>(),
    entry::<ContinuousPlant>(),
    entry::<SignalTable>(),
];

/// This crate, as every model description names it.
pub const PACKAGE: Package = Package {
    name: env!("CARGO_PKG_NAME"),
    version: env!("CARGO_PKG_VERSION"),
    documentation: "the sample-by-sample definition is docs/semantics.md of the project.",
    conventions: "Packets are time-stamped: a stamp is the sample its values belong to, counted \
                  from 0 at the start time. A stamp input starts at -1, which means that no \
                  packet has been received yet; a stamp output is -1 until there is a packet to \
                  send or deliver, and a master that starts a stamp connection at 0 (as fmpy's \
                  does) offers a packet stamped 0, which the decoupled timing ignores.",
};

/// What the models report under `logEvents`.
const EVENTS: &str = "Notable events of a step: packets ignored, fallback engaged or released";

/// The default experiment's stop time: 100 samples of the default Ts.
const DEFAULT_STOP_TIME: f64 = 100.0;

/// Notes (logEvents) why a packet of the named kind was ignored; packets
/// used, and stale ones, which eq. (23) ignores by design, go unnoted.
fn note_ignored_packet(events: &mut Events, kind: &str, stamp: i64, verdict: Verdict) {
    let why = match verdict {
        Verdict::Impossible => "no sample can send it now",
        Verdict::NotFinite => "a value is not finite",
        Verdict::New | Verdict::Stale => return,
    };
    events.note(|| format!("{kind} packet stamped {stamp} ignored: {why}"));
}
