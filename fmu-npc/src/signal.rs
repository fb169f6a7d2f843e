//! A signal given as a table of times and values, held from each row to the
//! next: the reference of a loop, written once and read by any master.
//!
//! `y(τ) = v_i` for the last row `i` with `t_i <= τ` (to a billionth of the
//! sample period), and 0 before the first row. Times count from the start
//! of the experiment.

use crate::file;
use crate::generator::ParameterError;
use state_codec::{DecodeError, Decoder, Encoder, Persist};
use std::path::Path;

/// The largest table file read.
pub const MAX_TABLE_BYTES: u64 = 16 << 20;

/// The most rows a table may have.
pub const MAX_TABLE_ROWS: usize = 1 << 20;

/// The table and how far the signal has been read.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant {
    /// (time, value), times increasing.
    rows: Vec<(f64, f64)>,
    /// Rows at or before the last time asked for.
    passed: usize,
}

impl PiecewiseConstant {
    /// The table of `text` (`source` names it in errors): a header line
    /// whose first cell is `time`, then one row `time,value` per line, the
    /// times finite and increasing, the values finite; blank lines are
    /// skipped.
    pub fn parse(text: &str, source: &str) -> Result<Self, ParameterError> {
        let fail = |line: usize, problem: String| {
            ParameterError::new("table", format!("file {source}, line {line}: {problem}"))
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty());
        match lines.next() {
            Some((_, header)) if header.split(',').next().map(str::trim) == Some("time") => {}
            Some((line, _)) => {
                return Err(fail(line, "the header must start with 'time'".into()));
            }
            None => {
                return Err(fail(
                    1,
                    "the file is empty: a header 'time,...' is expected".into(),
                ));
            }
        }
        let mut rows: Vec<(f64, f64)> = Vec::new();
        for (line, text) in lines {
            if rows.len() == MAX_TABLE_ROWS {
                return Err(fail(
                    line,
                    format!("the table has more than {MAX_TABLE_ROWS} rows"),
                ));
            }
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            let [time, value] = cells[..] else {
                return Err(fail(
                    line,
                    format!("{} cells: a row is 'time,value'", cells.len()),
                ));
            };
            let number = |cell: &str, what: &str| {
                cell.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| fail(line, format!("{what} '{cell}' is not a finite number")))
            };
            let (time, value) = (number(time, "time")?, number(value, "value")?);
            if let Some(&(last, _)) = rows.last()
                && time <= last
            {
                return Err(fail(
                    line,
                    format!("time {time} does not increase (the previous row has {last})"),
                ));
            }
            rows.push((time, value));
        }
        Ok(PiecewiseConstant { rows, passed: 0 })
    }

    /// Reads the table file at `path`, at most [`MAX_TABLE_BYTES`].
    pub fn read(path: &Path) -> Result<Self, ParameterError> {
        let text = file::read_text(path, MAX_TABLE_BYTES, "table", "a table")?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The signal at `time` (within `tolerance`); times asked for must not
    /// decrease.
    pub fn value(&mut self, time: f64, tolerance: f64) -> f64 {
        while let Some(&(t, _)) = self.rows.get(self.passed)
            && t <= time + tolerance
        {
            self.passed += 1;
        }
        self.passed.checked_sub(1).map_or(0.0, |i| self.rows[i].1)
    }

    pub fn rows(&self) -> &[(f64, f64)] {
        &self.rows
    }
}

impl Persist for PiecewiseConstant {
    fn save(&self, e: &mut Encoder) {
        e.u64(self.passed as u64);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        let passed = d.u64()?;
        self.passed = usize::try_from(passed)
            .ok()
            .filter(|&p| p <= self.rows.len())
            .ok_or_else(|| DecodeError(format!("row {passed} is beyond the table")))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_value_is_the_last_row_at_or_before_the_time() {
        let mut s = PiecewiseConstant::parse("time,r\n\n0.5, 1\n2,-3\n", "t").unwrap();
        let values: Vec<f64> = [0.0, 0.5 - 1e-12, 1.0, 2.0, 7.0]
            .iter()
            .map(|&t| s.value(t, 1e-9))
            .collect();
        assert_eq!(values, [0.0, 1.0, 1.0, -3.0, -3.0]);
        assert_eq!(s.rows(), &[(0.5, 1.0), (2.0, -3.0)]);
    }

    #[test]
    fn bad_tables_are_refused_naming_the_line_and_the_rule() {
        for (text, expected) in [
            ("", "line 1: the file is empty"),
            ("t,r\n", "line 1: the header must start with 'time'"),
            ("time,r\n1,2,3\n", "line 2: 3 cells: a row is 'time,value'"),
            ("time,r\n1,x\n", "line 2: value 'x' is not a finite number"),
            (
                "time,r\nnan,1\n",
                "line 2: time 'nan' is not a finite number",
            ),
            ("time,r\n1,1\n\n1,2\n", "line 4: time 1 does not increase"),
        ] {
            let error = PiecewiseConstant::parse(text, "ref.csv")
                .unwrap_err()
                .to_string();
            assert!(
                error.starts_with("parameter table file ref.csv") && error.contains(expected),
                "{text:?}: {error}"
            );
        }
    }

    #[test]
    fn a_restored_table_continues_where_it_was() {
        let mut s = PiecewiseConstant::parse("time,r\n0,1\n1,2\n2,3\n", "t").unwrap();
        s.value(1.0, 0.0);
        let mut e = Encoder::new();
        s.save(&mut e);
        let mut copy = PiecewiseConstant::parse("time,r\n0,1\n1,2\n2,3\n", "t").unwrap();
        copy.restore(&mut Decoder::new(&e.into_bytes())).unwrap();
        assert_eq!(copy, s);
        let mut e = Encoder::new();
        e.u64(9);
        let bytes = e.into_bytes();
        assert!(copy.restore(&mut Decoder::new(&bytes)).is_err());
    }
}
