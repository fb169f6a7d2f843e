//! `fmi2Status` as a `Result`, as the rust-fmi importer maps it, and the
//! status a log message carries.

/// A status that lets the computation go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2Res {
    /// fmi2OK: all well.
    Ok,
    /// fmi2Warning: things are not quite right, but the computation can
    /// continue; the logger was called with further information.
    Warning,
}

/// A status that stops the call from having its effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2Error {
    /// fmi2Discard: for co-simulation, the slave cannot return the required
    /// status information; the master decides whether the run can go on.
    Discard,
    /// fmi2Error: the FMU encountered an error; the simulation cannot be
    /// continued with this instance unless a formerly stored FMU state is set
    /// with fmi2SetFMUstate. Otherwise fmi2FreeInstance or fmi2Reset must follow.
    Error,
    /// fmi2Fatal: the model computations are irreparably corrupted; only
    /// fmi2FreeInstance may follow.
    Fatal,
}

pub type Fmi2Result = Result<Fmi2Res, Fmi2Error>;

impl Fmi2Error {
    /// The standard's name, e.g. `fmi2Error`.
    pub fn name(self) -> &'static str {
        LogStatus::from(self).name()
    }
}

/// The standard's integer codes: fmi2OK = 0 ... fmi2Fatal = 4.
pub fn status_code(r: Fmi2Result) -> i32 {
    match r {
        Ok(Fmi2Res::Ok) => 0,
        Ok(Fmi2Res::Warning) => 1,
        Err(Fmi2Error::Discard) => 2,
        Err(Fmi2Error::Error) => 3,
        Err(Fmi2Error::Fatal) => 4,
    }
}

/// The result a returned status code stands for; `None` for fmi2Pending (5,
/// never returned by a synchronous call) and numbers that are no status.
pub fn result_of(code: i32) -> Option<Fmi2Result> {
    match code {
        0 => Some(Ok(Fmi2Res::Ok)),
        1 => Some(Ok(Fmi2Res::Warning)),
        2 => Some(Err(Fmi2Error::Discard)),
        3 => Some(Err(Fmi2Error::Error)),
        4 => Some(Err(Fmi2Error::Fatal)),
        _ => None,
    }
}

/// The status a log message is reported with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogStatus {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl LogStatus {
    const ALL: [LogStatus; 5] = [
        LogStatus::Ok,
        LogStatus::Warning,
        LogStatus::Discard,
        LogStatus::Error,
        LogStatus::Fatal,
    ];

    /// The `fmi2Status` code: fmi2OK = 0 ... fmi2Fatal = 4.
    pub fn code(self) -> i32 {
        self as i32
    }

    /// The status of code `code`, or `None` for a number that is none.
    pub fn from_code(code: i32) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }

    /// The standard's name: `fmi2OK`, `fmi2Warning`, ...
    pub fn name(self) -> &'static str {
        match self {
            LogStatus::Ok => "fmi2OK",
            LogStatus::Warning => "fmi2Warning",
            LogStatus::Discard => "fmi2Discard",
            LogStatus::Error => "fmi2Error",
            LogStatus::Fatal => "fmi2Fatal",
        }
    }
}

impl From<Fmi2Error> for LogStatus {
    fn from(e: Fmi2Error) -> Self {
        match e {
            Fmi2Error::Discard => LogStatus::Discard,
            Fmi2Error::Error => LogStatus::Error,
            Fmi2Error::Fatal => LogStatus::Fatal,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_through_results_and_log_statuses() {
        for code in 0..=4 {
            let result = result_of(code).expect("0..=4 are statuses");
            assert_eq!(status_code(result), code);
            assert_eq!(LogStatus::from_code(code).map(LogStatus::code), Some(code));
        }
        assert_eq!(result_of(5), None);
        assert_eq!(LogStatus::from_code(-1), None);
        assert_eq!(Fmi2Error::Discard.name(), "fmi2Discard");
    }
}
