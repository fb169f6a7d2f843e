//! The messages FMUs send through fmi2CallbackLogger: kept per instance, and
//! echoed on standard error as far as [`set_echo`] asks.

use fmi_abi::LogStatus;
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// One message an FMU logged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    /// The instance name the FMU gave (a container FMU forwards its
    /// embedded FMUs' messages under their names).
    pub instance: String,
    pub status: LogStatus,
    pub category: String,
    /// The formatted text.
    pub message: String,
}

/// Which messages are echoed on standard error (all are kept in the
/// instance's log, whatever this says).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Echo {
    Nothing,
    /// Warnings, discards, errors and fatal errors: the default.
    Problems,
    /// Also the fmi2OK messages (the `logEvents`/`logCalls` kind).
    Everything,
}

static ECHO: AtomicU8 = AtomicU8::new(Echo::Problems as u8);

/// Sets, for the whole process, which FMU messages go to standard error.
pub fn set_echo(echo: Echo) {
    ECHO.store(echo as u8, Ordering::Relaxed);
}

fn echoes(status: LogStatus) -> bool {
    let echo = ECHO.load(Ordering::Relaxed);
    echo == Echo::Everything as u8 || (echo == Echo::Problems as u8 && status != LogStatus::Ok)
}

/// The log of one instance; the logger callback writes to it from whatever
/// thread the FMU calls it on.
#[derive(Debug)]
pub struct LogBook {
    /// The name the harness instantiated the FMU with.
    instance: String,
    records: Mutex<Vec<LogRecord>>,
    /// `records.len()`, readable without the lock: every FMU call takes a mark.
    count: AtomicUsize,
}

impl LogBook {
    pub fn new(instance: &str) -> Self {
        LogBook {
            instance: instance.to_string(),
            records: Mutex::new(Vec::new()),
            count: AtomicUsize::new(0),
        }
    }

    fn records(&self) -> std::sync::MutexGuard<'_, Vec<LogRecord>> {
        // A record is pushed whole, so a panic elsewhere leaves the list sound.
        self.records.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Keeps and echoes one message. `instance` is the name the FMU passed
    /// (`None` for NULL); a status code outside 0..=4 is kept as an error
    /// whose text names the code.
    pub fn record(&self, instance: Option<&str>, code: i32, category: &str, message: String) {
        let (status, message) = match LogStatus::from_code(code) {
            Some(status) => (status, message),
            None => (
                LogStatus::Error,
                format!("(logged with status {code}, which is no fmi2Status) {message}"),
            ),
        };
        let record = LogRecord {
            instance: instance.unwrap_or(&self.instance).to_string(),
            status,
            category: category.to_string(),
            message,
        };
        if echoes(status) {
            eprintln!(
                "[fmu] instance '{}' {} [{}]: {}",
                record.instance,
                status.name(),
                record.category,
                record.message
            );
        }
        let mut records = self.records();
        records.push(record);
        self.count.store(records.len(), Ordering::Release);
    }

    /// How many records there are: a mark for [`Self::since`].
    pub fn len(&self) -> usize {
        self.count.load(Ordering::Acquire)
    }

    /// The records from `mark` on (those of the call that began there).
    pub fn since(&self, mark: usize) -> Vec<LogRecord> {
        self.records()
            .get(mark..)
            .map(<[_]>::to_vec)
            .unwrap_or_default()
    }

    /// Removes and returns every record.
    pub fn take(&self) -> Vec<LogRecord> {
        let mut records = self.records();
        self.count.store(0, Ordering::Release);
        std::mem::take(&mut *records)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_keep_the_instance_and_unknown_codes_are_kept_as_errors() {
        let book = LogBook::new("inst");
        book.record(None, 0, "logCalls", "first".into());
        let mark = book.len();
        book.record(Some("inner"), 7, "", "odd".into());
        let since = book.since(mark);
        assert_eq!(since.len(), 1);
        assert_eq!(since[0].instance, "inner");
        assert_eq!(since[0].status, LogStatus::Error);
        assert!(since[0].message.contains("status 7") && since[0].message.ends_with("odd"));
        let all = book.take();
        assert_eq!(all[0].instance, "inst");
        assert_eq!(all.len(), 2);
        assert_eq!(book.len(), 0);
    }
}
