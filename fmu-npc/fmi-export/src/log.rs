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

/// Sets the `flags` of the categories `names` names (all when it is empty)
/// to `on`;
/// the error names the unknown ones, which are ignored, and the known.
pub fn choose<M: Model>(
    flags: &mut [bool; CATEGORIES],
    on: bool,
    names: &[&str],
) -> Result<(), String> {
    let known = categories::<M>();
    let mut chosen = [names.is_empty(); CATEGORIES];
    let mut unknown: Vec<String> = Vec::new();
    for name in names {
        match known.iter().position(|(c, _)| c == name) {
            Some(i) => chosen[i] = true,
            None => unknown.push(format!("'{name}'")),
        }
    }
    for (flag, chosen) in flags.iter_mut().zip(chosen) {
        if chosen {
            *flag = on;
        }
    }
    if unknown.is_empty() {
        return Ok(());
    }
    let names: Vec<&str> = known.iter().map(|(c, _)| *c).collect();
    Err(format!(
        "unknown log categor{} {}, ignored; known: {}",
        if unknown.len() == 1 { "y" } else { "ies" },
        unknown.join(", "),
        names.join(", ")
    ))
}
