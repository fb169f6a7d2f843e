//! Time tables: input signals read from CSV, and recorded results written to
//! CSV and compared with a golden file.
//!
//! The format is plain CSV with a header `time,<component>.<variable>,...`
//! and one row per time point.

use std::fmt;
use std::fs;
use std::io::Write;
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

    /// Reads a CSV table; the first column must be `time`, increasing.
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let error = |line: Option<usize>, message: String| TableError {
            file: path.to_path_buf(),
            line,
            message,
        };
        let text =
            fs::read_to_string(path).map_err(|e| error(None, format!("cannot be read: {e}")))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| error(None, "is empty: a header `time,...` is expected".into()))?;
        let mut names = header
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_string());
        if names.next().as_deref() != Some("time") {
            return Err(error(
                Some(1),
                format!("the first column must be `time`, the header is `{header}`"),
            ));
        }
        let mut table = Table::new(names.collect());
        for (index, line) in lines {
            let number = index + 1;
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != table.columns.len() + 1 {
                return Err(error(
                    Some(number),
                    format!(
                        "{} values where the header has {} columns",
                        cells.len(),
                        table.columns.len() + 1
                    ),
                ));
            }
            let mut values = Vec::with_capacity(cells.len());
            for (j, cell) in cells.iter().enumerate() {
                let name = if j == 0 {
                    "time"
                } else {
                    &table.columns[j - 1]
                };
                let v = parse_number(cell).ok_or_else(|| {
                    error(
                        Some(number),
                        format!("column {} ('{name}'): '{cell}' is not a number", j + 1),
                    )
                })?;
                values.push(v);
            }
            let time = values[0];
            if let Some(&last) = table.times.last()
                && time <= last
            {
                return Err(error(
                    Some(number),
                    format!("time {time} does not increase (the previous row has {last})"),
                ));
            }
            table.push(time, &values[1..]);
        }
        Ok(table)
    }

    /// The row holding the values at `time`: the last row whose time is at
    /// most `time` (within `tolerance`), or `None` before the first row.
    pub fn row_at(&self, time: f64, tolerance: f64) -> Option<&[f64]> {
        let after = self.times.partition_point(|&t| t <= time + tolerance);
        after.checked_sub(1).map(|i| self.row(i))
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
    fn reads_and_holds_the_last_row_at_or_before_a_time() {
        let path = write_temp("in.csv", "time,gen.r,x.y\n0,0,1\n24,1,2\n30.5,0.5,true\n");
        let t = Table::read(&path).unwrap();
        assert_eq!(t.columns, vec!["gen.r", "x.y"]);
        assert_eq!(t.row_at(-1.0, 1e-9), None);
        assert_eq!(t.row_at(0.0, 1e-9), Some(&[0.0, 1.0][..]));
        assert_eq!(t.row_at(23.999, 1e-9), Some(&[0.0, 1.0][..]));
        assert_eq!(t.row_at(24.0 - 1e-12, 1e-9), Some(&[1.0, 2.0][..]));
        assert_eq!(t.row_at(1e6, 1e-9), Some(&[0.5, 1.0][..]));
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
        ];
        for (name, text, expected) in cases {
            let err = Table::read(&write_temp(name, text))
                .unwrap_err()
                .to_string();
            assert!(err.contains(&format!("{name}:{expected}")), "{err}");
        }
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
