//! Where an instance's messages go, and the log categories it offers.

use crate::model::Model;
pub use fmi_abi::LogStatus;

/// The host's logger, as the version's layer wraps its callback.
pub trait Logger: Send {
    fn log(&self, status: LogStatus, category: &str, message: &str);
}

/// Categories of every model: its own events, then the generic ones.
pub const CATEGORIES: usize = 4;
/// Index of the `logEvents` category.
pub const EVENTS: usize = 0;
/// Index of the `logCalls` category.
pub const CALLS: usize = 1;

/// The log categories of model `M`, with their descriptions.
pub fn categories<M: Model>() -> [(&'static str, &'static str); CATEGORIES] {
    [
        ("logEvents", M::EVENTS),
        ("logCalls", "Every FMI function call"),
        (
            "logStatusWarning",
            "Warnings (always reported, whatever the logging settings)",
        ),
        (
            "logStatusError",
            "Errors, each naming the function, the variable or parameter and the rule \
             (always reported, whatever the logging settings)",
        ),
    ]
}
