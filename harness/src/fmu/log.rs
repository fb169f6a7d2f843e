//! The messages FMUs send through fmi2CallbackLogger: kept per instance, and
//! echoed on standard error as far as [`set_echo`] asks.

use fmi_abi::LogStatus;
use std::collections::VecDeque;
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

/// The most bytes of messages a [`LogBook`] keeps (their text and the
/// records that hold it): beyond, the oldest go. A run with debug logging
/// sends kilobytes per sample, which were all kept.
pub const MAX_KEPT_BYTES: usize = 256 << 10;

/// What a record takes in memory, about: its strings, their headers and
/// the allocator's rounding.
fn footprint(record: &LogRecord) -> usize {
    std::mem::size_of::<LogRecord>()
        + record.instance.len()
        + record.category.len()
        + record.message.len()
        + 3 * 16
}

/// The log of one instance; the logger callback writes to it from whatever
/// thread the FMU calls it on. It keeps the newest messages, at most
/// [`MAX_KEPT_BYTES`] of them (each at most [`crate::text::MAX_MESSAGE_BYTES`]).
#[derive(Debug)]
pub struct LogBook {
    /// The name the harness instantiated the FMU with.
    instance: String,
    kept: Mutex<Kept>,
    /// The messages logged so far, readable without the lock: every FMU
    /// call takes a mark.
    count: AtomicUsize,
}

#[derive(Debug, Default)]
struct Kept {
    records: VecDeque<LogRecord>,
    /// Messages logged before the first of `records`.
    gone: usize,
    bytes: usize,
}

impl LogBook {
    pub fn new(instance: &str) -> Self {
        LogBook {
            instance: instance.to_string(),
            kept: Mutex::new(Kept::default()),
            count: AtomicUsize::new(0),
        }
    }

    fn kept(&self) -> std::sync::MutexGuard<'_, Kept> {
        // A record is pushed whole, so a panic elsewhere leaves the list sound.
        self.kept.lock().unwrap_or_else(PoisonError::into_inner)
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
        let message = match crate::text::at_most_a_message(&message) {
            std::borrow::Cow::Borrowed(_) => message,
            std::borrow::Cow::Owned(shorter) => shorter,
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
        let mut kept = self.kept();
        kept.bytes += footprint(&record);
        kept.records.push_back(record);
        while kept.bytes > MAX_KEPT_BYTES && kept.records.len() > 1 {
            let oldest = kept.records.pop_front().expect("more than one");
            kept.bytes -= footprint(&oldest);
            kept.gone += 1;
        }
        self.count
            .store(kept.gone + kept.records.len(), Ordering::Release);
    }

    /// How many messages were logged so far: a mark for [`Self::since`].
    pub fn len(&self) -> usize {
        self.count.load(Ordering::Acquire)
    }

    /// The messages from `mark` on (those of the call that began there)
    /// that are still kept.
    pub fn since(&self, mark: usize) -> Vec<LogRecord> {
        let kept = self.kept();
        let skip = mark.saturating_sub(kept.gone);
        kept.records.iter().skip(skip).cloned().collect()
    }

    /// Removes and returns every message kept.
    pub fn take(&self) -> Vec<LogRecord> {
        let mut kept = self.kept();
        kept.gone += kept.records.len();
        kept.bytes = 0;
        kept.records.drain(..).collect()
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
        assert_eq!(book.len(), 2, "a mark counts every message logged");
        assert!(book.take().is_empty());
    }

    #[test]
    fn the_newest_messages_are_kept_within_the_bound() {
        let book = LogBook::new("inst");
        let line = "x".repeat(1000);
        for n in 0..5000 {
            book.record(None, 0, "logEvents", format!("{n} {line}"));
        }
        assert_eq!(book.len(), 5000);
        let kept = book.since(0);
        let bytes: usize = kept.iter().map(footprint).sum();
        assert!(bytes <= MAX_KEPT_BYTES, "{bytes}");
        assert!(kept.len() > 100, "{}", kept.len());
        assert!(kept.last().unwrap().message.starts_with("4999 "));
        // A mark past the dropped ones still finds its call's messages.
        assert_eq!(book.since(4998).len(), 2);
        // One message longer than a whole message may be is kept shortened.
        book.record(None, 2, "", "y ".repeat(5 << 20));
        let last = book.since(5000);
        assert!(last[0].message.len() <= crate::text::MAX_MESSAGE_BYTES + 100);
    }
}
