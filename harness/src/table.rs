//! Time tables: input signals read from CSV, and recorded results written to
//! CSV and compared with a golden file.
//!
//! The format is plain CSV with a header `time,<component>.<variable>,...`
//! and one row per time point. Input files come from anywhere, so they are
//! read as a stream, one line of bounded length at a time ([`CsvRows`]), and
//! a run reads only the rows it reaches ([`Signals`]).

use crate::text::excerpt;
use std::collections::HashMap;
use std::fmt;
use std::fs;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct TableError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file.display(), self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for TableError {}

/// Columns of numbers over increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names after `time`.
    pub columns: Vec<String>,
    times: Vec<f64>,
    /// Row after row in one buffer (one allocation, not one per sample):
    /// column j at `times[i]` is `values[i * columns.len() + j]`.
    values: Vec<f64>,
}

impl Table {
    pub fn new(columns: Vec<String>) -> Self {
        Table {
            columns,
            times: Vec::new(),
            values: Vec::new(),
        }
    }

    /// The time of each row.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Room for `rows` more rows without reallocating.
    pub fn reserve(&mut self, rows: usize) {
        self.times.reserve(rows);
        self.values.reserve(rows * self.columns.len());
    }

    /// Row `i`: its value of every column.
    pub fn row(&self, i: usize) -> &[f64] {
        let width = self.columns.len();
        &self.values[i * width..(i + 1) * width]
    }

    /// The rows in time order.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        (0..self.times.len()).map(|i| self.row(i))
    }

    /// Column `j` over time.
    pub fn column(&self, j: usize) -> Vec<f64> {
        self.rows().map(|r| r[j]).collect()
    }

    /// Reads a whole CSV table (see [`CsvRows`] for the format and its checks).
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let mut rows = CsvRows::open(path)?;
        let mut table = Table::new(rows.columns().to_vec());
        let mut values = Vec::new();
        while let Some(time) = rows.next_row(&mut values)? {
            table.push(time, &values);
        }
        Ok(table)
    }

    /// Appends the row of `values` (one per column) at `time`.
    pub fn push(&mut self, time: f64, values: &[f64]) {
        assert_eq!(values.len(), self.columns.len(), "one value per column");
        self.times.push(time);
        self.values.extend_from_slice(values);
    }

    fn to_csv(&self) -> String {
        let mut s = String::from("time");
        for c in &self.columns {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        for (t, row) in self.times.iter().zip(self.rows()) {
            s.push_str(&format!("{t}"));
            for v in row {
                s.push_str(&format!(",{v}"));
            }
            s.push('\n');
        }
        s
    }

    /// Writes the table to `path` atomically: a reader sees the old file or
    /// the complete new one, never a part.
    pub fn write(&self, path: &Path) -> Result<(), TableError> {
        let error = |message: String| TableError {
            file: path.to_path_buf(),
            line: None,
            message,
        };
        let partial = path.with_extension("csv.part");
        let mut file =
            fs::File::create(&partial).map_err(|e| error(format!("cannot be created: {e}")))?;
        file.write_all(self.to_csv().as_bytes())
            .and_then(|()| file.sync_all())
            .map_err(|e| error(format!("cannot be written: {e}")))?;
        fs::rename(&partial, path).map_err(|e| error(format!("cannot be put in place: {e}")))
    }

    /// The first difference from `expected` beyond `atol + rtol |expected|`.
    pub fn first_mismatch(&self, expected: &Table, rtol: f64, atol: f64) -> Option<Mismatch> {
        if self.columns != expected.columns {
            let missing: Vec<&String> = expected
                .columns
                .iter()
                .filter(|c| !self.columns.contains(c))
                .collect();
            let extra: Vec<&String> = self
                .columns
                .iter()
                .filter(|c| !expected.columns.contains(c))
                .collect();
            return Some(Mismatch::Columns {
                missing: missing.into_iter().cloned().collect(),
                extra: extra.into_iter().cloned().collect(),
            });
        }
        if self.times.len() != expected.times.len() {
            return Some(Mismatch::Rows {
                got: self.times.len(),
                expected: expected.times.len(),
            });
        }
        for (i, ((t, row), (te, expected_row))) in self
            .times
            .iter()
            .zip(self.rows())
            .zip(expected.times.iter().zip(expected.rows()))
            .enumerate()
        {
            let close = |a: f64, b: f64| a == b || (a - b).abs() <= atol + rtol * b.abs();
            if !close(*t, *te) {
                return Some(Mismatch::Value {
                    column: "time".into(),
                    sample: i,
                    time: *te,
                    got: *t,
                    expected: *te,
                });
            }
            for (j, (a, b)) in row.iter().zip(expected_row).enumerate() {
                if !close(*a, *b) {
                    return Some(Mismatch::Value {
                        column: self.columns[j].clone(),
                        sample: i,
                        time: *te,
                        got: *a,
                        expected: *b,
                    });
                }
            }
        }
        None
    }
}

/// How a result differs from the expected one.
#[derive(Clone, Debug, PartialEq)]
pub enum Mismatch {
    Columns {
        missing: Vec<String>,
        extra: Vec<String>,
    },
    Rows {
        got: usize,
        expected: usize,
    },
    Value {
        column: String,
        sample: usize,
        time: f64,
        got: f64,
        expected: f64,
    },
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mismatch::Columns { missing, extra } => write!(
                f,
                "the columns differ: missing [{}], not expected [{}]",
                missing.join(", "),
                extra.join(", ")
            ),
            Mismatch::Rows { got, expected } => {
                write!(f, "{got} samples where {expected} are expected")
            }
            Mismatch::Value {
                column,
                sample,
                time,
                got,
                expected,
            } => write!(
                f,
                "column {column}, sample {sample} (time {time}): got {got}, expected {expected} \
                 (difference {:e})",
                got - expected
            ),
        }
    }
}

/// The longest line a CSV file may have: room for a hundred thousand
/// columns of numbers, and a bound on what one line can make the reader hold.
pub const MAX_LINE_BYTES: usize = 4 << 20;

/// The rows of a CSV file, read one line at a time. The first line that is
/// not blank is the header, `time` and then the column names, each once (a
/// byte order mark before it is allowed); each later line that is not blank
/// is a row of as many numbers, its time finite and greater than the one
/// before. Every line is UTF-8 and at most [`MAX_LINE_BYTES`] long.
pub struct CsvRows {
    file: PathBuf,
    reader: BufReader<fs::File>,
    columns: Vec<String>,
    /// The number of the line last read.
    line: usize,
    text: Vec<u8>,
    last_time: Option<f64>,
}

impl CsvRows {
    /// Opens the file and reads its header.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        let file = fs::File::open(path).map_err(|e| TableError {
            file: path.to_path_buf(),
            line: None,
            message: format!("cannot be read: {e}"),
        })?;
        let mut rows = CsvRows {
            file: path.to_path_buf(),
            reader: BufReader::new(file),
            columns: Vec::new(),
            line: 0,
            text: Vec::new(),
            last_time: None,
        };
        if !rows.advance()? {
            return Err(rows.error(None, "is empty: a header `time,...` is expected".into()));
        }
        let header = rows.text();
        let header = header.strip_prefix('\u{feff}').unwrap_or(header);
        let mut names = header
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_string());
        if names.next().as_deref() != Some("time") {
            let message = format!(
                "the first column must be `time`, the header is `{}`",
                excerpt(header)
            );
            return Err(rows.error(Some(rows.line), message));
        }
        let columns: Vec<String> = names.collect();
        let mut first: HashMap<&str, usize> = HashMap::new();
        for (j, name) in columns.iter().enumerate() {
            if let Some(i) = first.insert(name, j) {
                let message = format!(
                    "column {} '{}' repeats column {}: each variable takes one column",
                    j + 2,
                    excerpt(name),
                    i + 2
                );
                return Err(rows.error(Some(rows.line), message));
            }
        }
        rows.columns = columns;
        Ok(rows)
    }

    /// The column names after `time`.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    fn error(&self, line: Option<usize>, message: String) -> TableError {
        TableError {
            file: self.file.clone(),
            line,
            message,
        }
    }

    /// Reads the next line that is not blank; `false` at the end of the file.
    fn advance(&mut self) -> Result<bool, TableError> {
        loop {
            self.text.clear();
            self.line += 1;
            loop {
                let available = self.reader.fill_buf().map_err(|e| TableError {
                    file: self.file.clone(),
                    line: Some(self.line),
                    message: format!("cannot be read: {e}"),
                })?;
                if available.is_empty() {
                    if self.text.is_empty() {
                        return Ok(false);
                    }
                    break;
                }
                let (take, complete) = match available.iter().position(|&b| b == b'\n') {
                    Some(i) => (i + 1, true),
                    None => (available.len(), false),
                };
                if self.text.len() + take > MAX_LINE_BYTES + 1 {
                    return Err(self.error(
                        Some(self.line),
                        format!("the line is longer than {MAX_LINE_BYTES} bytes"),
                    ));
                }
                self.text.extend_from_slice(&available[..take]);
                self.reader.consume(take);
                if complete {
                    break;
                }
            }
            match std::str::from_utf8(&self.text) {
                Ok(text) if text.trim().is_empty() => continue,
                Ok(_) => return Ok(true),
                Err(e) => {
                    let message =
                        format!("not UTF-8 text (byte {} of the line)", e.valid_up_to() + 1);
                    return Err(self.error(Some(self.line), message));
                }
            }
        }
    }

    /// The line [`advance`](Self::advance) read, without its line break.
    fn text(&self) -> &str {
        std::str::from_utf8(&self.text)
            .expect("advance checks that the line is UTF-8")
            .trim_end_matches(['\n', '\r'])
    }

    /// Reads the next row into `values` (one per column) and returns its
    /// time; `None` at the end of the file.
    pub fn next_row(&mut self, values: &mut Vec<f64>) -> Result<Option<f64>, TableError> {
        let width = self.columns.len() + 1;
        if !self.advance()? {
            return Ok(None);
        }
        let text = self.text();
        let mut cells = 0;
        let mut bad: Option<(usize, String)> = None;
        let mut time = f64::NAN;
        values.clear();
        for cell in text.split(',').map(str::trim) {
            cells += 1;
            if cells > width || bad.is_some() {
                continue;
            }
            match parse_number(cell) {
                Some(v) if cells == 1 => time = v,
                Some(v) => values.push(v),
                None => bad = Some((cells, excerpt(cell).into_owned())),
            }
        }
        let line = Some(self.line);
        if cells != width {
            return Err(self.error(
                line,
                format!("{cells} values where the header has {width} columns"),
            ));
        }
        if let Some((j, cell)) = bad {
            let name = if j == 1 { "time" } else { &self.columns[j - 2] };
            let message = format!("column {j} ('{}'): '{cell}' is not a number", excerpt(name));
            return Err(self.error(line, message));
        }
        if !time.is_finite() {
            return Err(self.error(line, format!("time {time} is not a finite number")));
        }
        if let Some(last) = self.last_time
            && time <= last
        {
            return Err(self.error(
                line,
                format!("time {time} does not increase (the previous row has {last})"),
            ));
        }
        self.last_time = Some(time);
        Ok(Some(time))
    }
}

/// Input signals read from a CSV file as a run reaches them: the values at
/// a time are those of the last row at or before it, and a row is parsed
/// only when the run comes within one row of it.
pub struct Signals {
    rows: CsvRows,
    /// The values of the last row at or before the last time asked for.
    current: Option<Vec<f64>>,
    /// The row after it, read ahead: its time and values.
    next: Option<(f64, Vec<f64>)>,
}

impl Signals {
    /// Opens the file and reads its header and first row.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        let mut rows = CsvRows::open(path)?;
        let mut values = Vec::new();
        let next = rows.next_row(&mut values)?.map(|t| (t, values));
        Ok(Signals {
            rows,
            current: None,
            next,
        })
    }

    /// The column names after `time`.
    pub fn columns(&self) -> &[String] {
        self.rows.columns()
    }

    pub fn file(&self) -> &Path {
        self.rows.file()
    }

    /// The values at `time`: those of the last row whose time is at most
    /// `time` (within `tolerance`), or `None` before the first row. The
    /// times asked for must not decrease.
    pub fn at(&mut self, time: f64, tolerance: f64) -> Result<Option<&[f64]>, TableError> {
        while let Some((t, _)) = &self.next
            && *t <= time + tolerance
        {
            let (_, values) = self.next.take().expect("matched above");
            let mut spare = self.current.replace(values).unwrap_or_default();
            self.next = self.rows.next_row(&mut spare)?.map(|t| (t, spare));
        }
        Ok(self.current.as_deref())
    }
}

/// Numbers as CSV writers spell them, plus `true`/`false`.
fn parse_number(cell: &str) -> Option<f64> {
    match cell {
        "true" => Some(1.0),
        "false" => Some(0.0),
        _ => cell.trim_matches('"').parse::<f64>().ok(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_temp(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("harness-table-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn signals_hold_the_last_row_at_or_before_a_time() {
        let path = write_temp("in.csv", "time,gen.r,x.y\n0,0,1\n24,1,2\n30.5,0.5,true\n");
        let mut s = Signals::open(&path).unwrap();
        assert_eq!(s.columns(), ["gen.r", "x.y"]);
        assert_eq!(s.at(-1.0, 1e-9).unwrap(), None);
        assert_eq!(s.at(0.0, 1e-9).unwrap(), Some(&[0.0, 1.0][..]));
        assert_eq!(s.at(23.999, 1e-9).unwrap(), Some(&[0.0, 1.0][..]));
        assert_eq!(s.at(24.0 - 1e-12, 1e-9).unwrap(), Some(&[1.0, 2.0][..]));
        assert_eq!(s.at(1e6, 1e-9).unwrap(), Some(&[0.5, 1.0][..]));
        assert_eq!(Table::read(&path).unwrap().times(), [0.0, 24.0, 30.5]);
    }

    #[test]
    fn signals_parse_only_the_rows_a_run_reaches() {
        // A broken row after the times asked for is never parsed.
        let path = write_temp("late.csv", "time,r\n0,1\n1,2\n2,3\n3,x\n");
        let mut s = Signals::open(&path).unwrap();
        assert_eq!(s.at(1.0, 1e-9).unwrap(), Some(&[2.0][..]));
        let e = s.at(2.0, 1e-9).unwrap_err();
        assert_eq!(
            e.line,
            Some(5),
            "reading ahead of time 2 reaches line 5: {e}"
        );
        assert!(e.message.contains("'x' is not a number"), "{e}");
    }

    #[test]
    fn a_byte_order_mark_and_blank_lines_are_allowed() {
        let path = write_temp("bom.csv", "\u{feff}time,r\r\n\r\n0,1\r\n\n2,3\r\n");
        let t = Table::read(&path).unwrap();
        assert_eq!(t.columns, ["r"]);
        assert_eq!((t.times(), t.row(1)), (&[0.0, 2.0][..], &[3.0][..]));
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let cases = [
            (
                "bad1.csv",
                "t,a\n0,1\n",
                "1: the first column must be `time`",
            ),
            (
                "bad2.csv",
                "time,a\n0,1\n1,x\n",
                "3: column 2 ('a'): 'x' is not a number",
            ),
            (
                "bad3.csv",
                "time,a\n0,1\n1,2,3\n",
                "3: 3 values where the header has 2 columns",
            ),
            (
                "bad4.csv",
                "time,a\n1,1\n1,2\n",
                "3: time 1 does not increase",
            ),
            (
                "bad5.csv",
                "time,a\n0,1\nNaN,2\n3,3\n",
                "3: time NaN is not a finite",
            ),
            (
                "bad6.csv",
                "time,a\n0,1\ninf,2\n",
                "3: time inf is not a finite",
            ),
            (
                "bad7.csv",
                "time,a,b,a\n0,1,2,3\n",
                "1: column 4 'a' repeats column 2",
            ),
            (
                "bad8.csv",
                "\n\ntime,a\n0,\u{feff}1\n",
                "4: column 2 ('a'): '\\u{feff}1'",
            ),
        ];
        for (name, text, expected) in cases {
            let err = Table::read(&write_temp(name, text))
                .unwrap_err()
                .to_string();
            assert!(err.contains(&format!("{name}:{expected}")), "{err}");
        }
        let latin1 = write_temp("latin1.csv", "");
        fs::write(&latin1, b"time,a\n0,\xb51\n").unwrap();
        let err = Table::read(&latin1).unwrap_err().to_string();
        assert!(
            err.ends_with("latin1.csv:2: not UTF-8 text (byte 3 of the line)"),
            "{err}"
        );
    }

    #[test]
    fn writes_round_trip_exactly_and_atomically() {
        let mut t = Table::new(vec!["a.y".into(), "b.n".into()]);
        t.push(0.0, &[0.1 + 0.2, -3.0]);
        t.push(1.0, &[1e-300, 7.0]);
        let path = write_temp("out.csv", "old");
        t.write(&path).unwrap();
        assert!(!path.with_extension("csv.part").exists());
        let back = Table::read(&path).unwrap();
        assert_eq!(back, t);
        assert_eq!(back.first_mismatch(&t, 0.0, 0.0), None);
    }

    #[test]
    fn reports_the_first_mismatching_column_and_sample() {
        let mut a = Table::new(vec!["y".into(), "u".into()]);
        a.push(0.0, &[1.0, 2.0]);
        a.push(1.0, &[1.0, 2.5]);
        let mut b = Table::new(a.columns.clone());
        b.push(0.0, &[1.0, 2.0]);
        b.push(1.0, &[1.0, 2.5 + 1e-6]);
        match a.first_mismatch(&b, 1e-9, 0.0) {
            Some(Mismatch::Value { column, sample, .. }) => {
                assert_eq!((column.as_str(), sample), ("u", 1))
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(a.first_mismatch(&b, 1e-5, 0.0), None);
        let c = Table::new(vec!["y".into()]);
        assert!(matches!(
            a.first_mismatch(&c, 0.0, 0.0),
            Some(Mismatch::Columns { .. })
        ));
    }
}
