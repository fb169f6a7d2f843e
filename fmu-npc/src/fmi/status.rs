//! `fmi2Status` as a `Result`, as the rust-fmi importer maps it.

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
    pub fn code(self) -> i32 {
        match self {
            LogStatus::Ok => 0,
            LogStatus::Warning => 1,
            LogStatus::Discard => 2,
            LogStatus::Error => 3,
            LogStatus::Fatal => 4,
        }
    }
}
