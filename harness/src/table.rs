//! Time tables: input signals read from CSV, and recorded results written to
//! CSV and compared with a golden file.
//!
//! The format is plain CSV with a header `time,<component>.<variable>,...`
//! and one row per time point. Input files come from anywhere, so they are
//! read as a stream, one line of bounded length at a time ([`CsvRows`]), and
//! a run reads only the rows it reaches ([`Signals`]).

use crate::output::{OutputError, OutputFile};
use crate::text::{excerpt, number};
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

    /// Writes the table to `path` as an [`OutputFile`]: a reader sees the
    /// old file or the complete new one, never a part.
    pub fn write(&self, path: &Path) -> Result<(), TableError> {
        let error = |e: OutputError| TableError {
            file: e.path,
            line: None,
            message: e.problem,
        };
        let mut csv = CsvWriter::new(OutputFile::create(path).map_err(error)?, &self.columns)
            .map_err(|e| write_error(path, &e))?;
        for (t, row) in self.times.iter().zip(self.rows()) {
            csv.row(*t, row).map_err(|e| write_error(path, &e))?;
        }
        csv.finish()
            .map_err(|e| write_error(path, &e))?
            .commit()
            .map_err(error)
    }

    /// The first difference from `expected` beyond `atol + rtol |expected|`.
    pub fn first_mismatch(&self, expected: &Table, rtol: f64, atol: f64) -> Option<Mismatch> {
        let mut comparison = Expectation::new(expected.clone(), &self.columns, rtol, atol);
        for (t, row) in self.times.iter().zip(self.rows()) {
            comparison.row(*t, row);
        }
        comparison.finish()
    }
}

/// Compares rows with an expected table as they are produced, keeping
/// nothing but the first difference: a difference in the columns comes
/// first, then one in the number of rows, then the first value beyond
/// `atol + rtol |expected|`.
pub struct Expectation {
    expected: Table,
    rtol: f64,
    atol: f64,
    rows: usize,
    columns: Option<Mismatch>,
    value: Option<Mismatch>,
}

impl Expectation {
    /// A comparison of rows of `columns` with `expected`.
    pub fn new(expected: Table, columns: &[String], rtol: f64, atol: f64) -> Self {
        let columns = (columns != expected.columns).then(|| {
            let missing = expected
                .columns
                .iter()
                .filter(|c| !columns.contains(c))
                .cloned()
                .collect();
            let extra = columns
                .iter()
                .filter(|c| !expected.columns.contains(c))
                .cloned()
                .collect();
            Mismatch::Columns { missing, extra }
        });
        Expectation {
            expected,
            rtol,
            atol,
            rows: 0,
            columns,
            value: None,
        }
    }

    /// Compares the next row.
    pub fn row(&mut self, time: f64, values: &[f64]) {
        let i = self.rows;
        self.rows += 1;
        if self.columns.is_some() || self.value.is_some() || i >= self.expected.times.len() {
            return;
        }
        let (rtol, atol) = (self.rtol, self.atol);
        let close = |a: f64, b: f64| a == b || (a - b).abs() <= atol + rtol * b.abs();
        let te = self.expected.times[i];
        if !close(time, te) {
            self.value = Some(Mismatch::Value {
                column: "time".into(),
                sample: i,
                time: te,
                got: time,
                expected: te,
            });
            return;
        }
        let expected_row = self.expected.row(i);
        if let Some(j) = (0..values.len()).find(|&j| !close(values[j], expected_row[j])) {
            self.value = Some(Mismatch::Value {
                column: self.expected.columns[j].clone(),
                sample: i,
                time: te,
                got: values[j],
                expected: expected_row[j],
            });
        }
    }

    /// The first difference, once every row has been compared.
    pub fn finish(self) -> Option<Mismatch> {
        if self.columns.is_some() {
            return self.columns;
        }
        if self.rows != self.expected.times.len() {
            return Some(Mismatch::Rows {
                got: self.rows,
                expected: self.expected.times.len(),
            });
        }
        self.value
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

fn write_error(path: &Path, e: &std::io::Error) -> TableError {
    TableError {
        file: path.to_path_buf(),
        line: None,
        message: format!("cannot be written: {e}"),
    }
}

/// Appends `text` as one CSV field (RFC 4180): quoted, its quotes doubled,
/// when it holds a comma, a quote or a line break.
pub fn push_field(out: &mut Vec<u8>, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        out.push(b'"');
        out.extend_from_slice(text.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(text.as_bytes());
    }
}

/// The fields of a CSV header line (RFC 4180: a field in quotes may hold
/// commas, doubled quotes and line breaks), each trimmed of the blanks
/// around it; `None` when a quoted field is still open at the end of `text`
/// (it goes on on the next line).
fn header_fields(text: &str) -> Result<Option<Vec<String>>, String> {
    let mut fields = Vec::new();
    let mut chars = text.chars().peekable();
    loop {
        while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
        let mut field = String::new();
        if chars.next_if_eq(&'"').is_some() {
            loop {
                match chars.next() {
                    None => return Ok(None),
                    Some('"') if chars.next_if_eq(&'"').is_some() => field.push('"'),
                    Some('"') => break,
                    Some(c) => field.push(c),
                }
            }
            while chars.next_if(|c| *c == ' ' || *c == '\t').is_some() {}
            match chars.next() {
                None => {
                    fields.push(field);
                    return Ok(Some(fields));
                }
                Some(',') => fields.push(field),
                Some(c) => {
                    return Err(format!(
                        "'{c}' after the quoted name \"{}\": a quoted field ends at a comma",
                        excerpt(&field)
                    ));
                }
            }
        } else {
            let mut last = true;
            for c in chars.by_ref() {
                if c == ',' {
                    last = false;
                    break;
                }
                field.push(c);
            }
            fields.push(field.trim_end().to_string());
            if last {
                return Ok(Some(fields));
            }
        }
    }
}

/// Writes a table row by row as it is produced: the header `time,<column>,...`,
/// then one line per row, each number spelled exactly as Rust's `{}`
/// formatting spells it (shortest round-trip digits, never an exponent).
pub struct CsvWriter<W: Write> {
    out: std::io::BufWriter<W>,
    line: Vec<u8>,
    width: usize,
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header of `columns` to `out`.
    pub fn new(out: W, columns: &[String]) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::with_capacity(1 << 16, out);
        let mut header = b"time".to_vec();
        for c in columns {
            header.push(b',');
            push_field(&mut header, c);
        }
        header.push(b'\n');
        out.write_all(&header)?;
        Ok(CsvWriter {
            out,
            line: Vec::with_capacity(64 * (columns.len() + 1)),
            width: columns.len(),
        })
    }

    /// Appends the row of `values` (one per column) at `time`.
    pub fn row(&mut self, time: f64, values: &[f64]) -> std::io::Result<()> {
        assert_eq!(values.len(), self.width, "one value per column");
        self.line.clear();
        push_number(&mut self.line, time);
        for &v in values {
            self.line.push(b',');
            push_number(&mut self.line, v);
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flushes the rows and returns the writer.
    pub fn finish(self) -> std::io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

/// Appends `v` as `format!("{v}")` spells it, several times faster: whole
/// numbers (counters, stamps, flags) directly, others from the shortest
/// round-trip digits (Ryū), laid out without an exponent as `{}` does.
pub fn push_number(out: &mut Vec<u8>, v: f64) {
    if v == v.trunc() && v.abs() < 1e15 {
        if v == 0.0 && v.is_sign_negative() {
            out.extend_from_slice(b"-0");
        } else {
            out.extend_from_slice(itoa::Buffer::new().format(v as i64).as_bytes());
        }
        return;
    }
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(v).as_bytes();
    // Without an exponent (`e-308` at most: in the last five bytes) and away
    // from a tie, Ryū's text is `{}`'s: the common case of a recorded signal.
    let exponent = text[text.len().saturating_sub(5)..].contains(&b'e');
    if !exponent && !may_be_halfway(v) {
        out.extend_from_slice(text);
        return;
    }
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    // Ryū writes `d.ddd`, `ddd.ddd`, `0.000ddd` or `d.ddde±x`; gather the
    // significant digits and the power of ten of the first one.
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(e) => {
            let x: i32 = std::str::from_utf8(&text[e + 1..])
                .ok()
                .and_then(|x| x.parse().ok())
                .expect("Ryū writes an integer exponent");
            (&text[..e], x)
        }
        None => (text, 0),
    };
    let point = mantissa
        .iter()
        .position(|&c| c == b'.')
        .unwrap_or(mantissa.len());
    let mut digits = [0u8; 32];
    let mut count = 0;
    // The power of ten of the digit before the point is point - 1.
    let mut first_power = point as i32 - 1 + exponent;
    for &c in mantissa.iter().filter(|&&c| c != b'.') {
        if count == 0 && c == b'0' {
            first_power -= 1;
            continue;
        }
        digits[count] = c;
        count += 1;
    }
    while count > 1 && digits[count - 1] == b'0' {
        count -= 1;
    }
    // Where v lies exactly halfway between two shortest candidates, Ryū
    // takes the even digit and `{}` the larger one.
    if is_halfway(v.abs(), &digits[..count], first_power - count as i32 + 1) {
        let mut k = count;
        loop {
            if k == 0 {
                digits.copy_within(0..count, 1);
                digits[0] = b'1';
                first_power += 1;
                count += 1;
                break;
            }
            k -= 1;
            if digits[k] == b'9' {
                digits[k] = b'0';
            } else {
                digits[k] += 1;
                break;
            }
        }
        while count > 1 && digits[count - 1] == b'0' {
            count -= 1;
        }
    }
    let digits = &digits[..count];
    if negative {
        out.push(b'-');
    }
    // `{}` writes the digits with zeros up to the point, or after `0.`.
    if first_power < 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-first_power - 1) as usize));
        out.extend_from_slice(digits);
    } else {
        let whole = first_power as usize + 1;
        if whole >= digits.len() {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', whole - digits.len()));
        } else {
            out.extend_from_slice(&digits[..whole]);
            out.push(b'.');
            out.extend_from_slice(&digits[whole..]);
        }
    }
}

/// Whether `v` (finite) may lie halfway between two shortest candidates:
/// false when its exact decimal expansion is longer than 18 significant
/// digits, one more than the shortest digits ever have. v = m·2^e with m
/// odd and e < 0 has the expansion m·5^-e·10^e, whose digits are at least
/// those of 5^-e: 19 once -e > 25.
fn may_be_halfway(v: f64) -> bool {
    let bits = v.to_bits();
    let fraction = bits & ((1 << 52) - 1);
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    m != 0 && e + m.trailing_zeros() as i32 >= -25
}

/// Whether `v` (positive, finite) is exactly `digits·10^last + 5·10^(last-1)`,
/// the midpoint after the digits: v = m·2^e has that short an exact
/// decimal expansion only when m·2^e or m·5^-e is a small integer.
fn is_halfway(v: f64, digits: &[u8], last: i32) -> bool {
    let bits = v.to_bits();
    let (mut m, mut e) = (
        (bits & ((1 << 52) - 1)) as u128,
        ((bits >> 52) & 0x7ff) as i32,
    );
    if e == 0 {
        e = 1;
    } else {
        m |= 1 << 52;
    }
    e -= 1075;
    if m == 0 {
        return false;
    }
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    // v = n·10^power exactly.
    let (mut n, mut power) = if e >= 0 {
        match 2u128.checked_pow(e as u32).and_then(|p| m.checked_mul(p)) {
            Some(n) => (n, 0),
            None => return false,
        }
    } else {
        match 5u128
            .checked_pow((-e) as u32)
            .and_then(|p| m.checked_mul(p))
        {
            Some(n) => (n, e),
            None => return false,
        }
    };
    while n % 10 == 0 {
        n /= 10;
        power += 1;
    }
    let mut midpoint: u128 = 0;
    for &d in digits {
        midpoint = midpoint * 10 + u128::from(d - b'0');
    }
    n == midpoint * 10 + 5 && power == last - 1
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
        Self::open_as(path, path)
    }

    /// Opens the file at `read` and reads its header; messages name it
    /// `name` (the file the user gave, of which `read` is a copy).
    fn open_as(read: &Path, name: &Path) -> Result<Self, TableError> {
        let file = fs::File::open(read).map_err(|e| TableError {
            file: name.to_path_buf(),
            line: None,
            message: format!("cannot be read: {e}"),
        })?;
        let mut rows = CsvRows {
            file: name.to_path_buf(),
            reader: BufReader::new(file),
            columns: Vec::new(),
            line: 0,
            text: Vec::new(),
            last_time: None,
        };
        if !rows.advance()? {
            return Err(rows.error(None, "is empty: a header `time,...` is expected".into()));
        }
        let first_line = rows.line;
        // The lines as read, line breaks and all: a quoted name may hold them.
        let mut header = rows.raw_text().to_string();
        let fields = loop {
            let text = header.trim_end_matches(['\n', '\r']);
            match header_fields(text.strip_prefix('\u{feff}').unwrap_or(text)) {
                Ok(Some(fields)) => break fields,
                Ok(None) if header.len() <= MAX_LINE_BYTES && rows.advance_raw()? => {
                    header.push_str(rows.raw_text());
                }
                Ok(None) => {
                    let message = "a quoted column name is not closed".to_string();
                    return Err(rows.error(Some(first_line), message));
                }
                Err(problem) => return Err(rows.error(Some(rows.line), problem)),
            }
        };
        let mut names = fields.into_iter();
        if names.next().as_deref() != Some("time") {
            let message = format!(
                "the first column must be `time`, the header is `{}`",
                excerpt(&header)
            );
            return Err(rows.error(Some(first_line), message));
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
        while self.advance_raw()? {
            if !self.text().trim().is_empty() {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Reads the next line, blank or not; `false` at the end of the file.
    fn advance_raw(&mut self) -> Result<bool, TableError> {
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
            Ok(_) => Ok(true),
            Err(e) => {
                let message = format!("not UTF-8 text (byte {} of the line)", e.valid_up_to() + 1);
                Err(self.error(Some(self.line), message))
            }
        }
    }

    /// The line [`advance_raw`](Self::advance_raw) read, without its line break.
    fn text(&self) -> &str {
        self.raw_text().trim_end_matches(['\n', '\r'])
    }

    /// The line [`advance_raw`](Self::advance_raw) read, with its line break.
    fn raw_text(&self) -> &str {
        std::str::from_utf8(&self.text).expect("advance_raw checks that the line is UTF-8")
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
            return Err(self.error(
                line,
                format!("time {} is not a finite number", number(time)),
            ));
        }
        if let Some(last) = self.last_time
            && time <= last
        {
            return Err(self.error(
                line,
                format!(
                    "time {} does not increase (the previous row has {})",
                    number(time),
                    number(last)
                ),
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

/// The most bytes of an input that is no regular file (a pipe, `<(...)`,
/// `/dev/stdin`): it is read once, into a copy in the temporary folder.
pub const MAX_PIPED_INPUT_BYTES: u64 = 1 << 30;

/// An input file as runs read it, each from its start: the file itself when
/// it is a regular file, else a copy of what it gave, read once (a pipe
/// gives its rows once) into the temporary folder and removed with this.
#[derive(Debug)]
pub struct InputFile {
    name: PathBuf,
    copy: Option<(tempfile::TempPath, crate::cleanup::Registration)>,
}

impl InputFile {
    /// The input at `path`; a pipe or device is read to its end now.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        let fail = |message: String| TableError {
            file: path.to_path_buf(),
            line: None,
            message,
        };
        let metadata = fs::metadata(path).map_err(|e| fail(format!("cannot be read: {e}")))?;
        if metadata.is_file() {
            return Ok(InputFile {
                name: path.to_path_buf(),
                copy: None,
            });
        }
        if metadata.is_dir() {
            return Err(fail("is a folder, not a CSV file".into()));
        }
        let source = fs::File::open(path).map_err(|e| fail(format!("cannot be read: {e}")))?;
        let mut copy = crate::cleanup::creating(|| {
            tempfile::Builder::new().prefix("harness-input-").tempfile()
        })
        .map_err(|e| fail(format!("cannot copy it to the temporary folder: {e}")))?;
        let registration = crate::cleanup::register(copy.path());
        let copied = std::io::copy(
            &mut std::io::Read::take(source, MAX_PIPED_INPUT_BYTES + 1),
            copy.as_file_mut(),
        )
        .map_err(|e| fail(format!("cannot be read to its end: {e}")))?;
        if copied > MAX_PIPED_INPUT_BYTES {
            return Err(fail(format!(
                "gives more than {MAX_PIPED_INPUT_BYTES} bytes: an input that is no regular \
                 file is copied before the run, up to that size; give a regular file"
            )));
        }
        Ok(InputFile {
            name: path.to_path_buf(),
            copy: Some((copy.into_temp_path(), registration)),
        })
    }

    /// The file as the user named it.
    pub fn name(&self) -> &Path {
        &self.name
    }

    /// Its signals from the first row on.
    pub fn signals(&self) -> Result<Signals, TableError> {
        let read = self.copy.as_ref().map_or(self.name.as_path(), |(c, _)| c);
        Signals::of(CsvRows::open_as(read, &self.name)?)
    }
}

impl Signals {
    /// Opens the file and reads its header and first row.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        Self::of(CsvRows::open(path)?)
    }

    fn of(mut rows: CsvRows) -> Result<Self, TableError> {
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
    fn header_fields_follow_rfc_4180() {
        let fields = |text: &str| header_fields(text).unwrap();
        let names = |list: &[&str]| Some(list.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(fields("time, a.y ,b"), names(&["time", "a.y", "b"]));
        assert_eq!(
            fields(r#"time,"y[1,2]","say ""hi""",c"#),
            names(&["time", "y[1,2]", r#"say "hi""#, "c"])
        );
        assert_eq!(fields(r#"time, "q" ,"#), names(&["time", "q", ""]));
        assert_eq!(fields("time,\"open"), None, "goes on on the next line");
        assert!(
            header_fields(r#"time,"a"b"#)
                .unwrap_err()
                .contains("ends at a comma")
        );
    }

    #[test]
    fn the_writer_s_header_reads_back_whatever_the_names() {
        let names: Vec<String> = ["y[1,2]", "a\"b", "line\nfeed", "cr\r\nlf", " plain"]
            .map(String::from)
            .to_vec();
        let mut bytes = Vec::new();
        let mut writer = CsvWriter::new(&mut bytes, &names).unwrap();
        writer.row(0.0, &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        writer.finish().unwrap();
        let path = write_temp("quoted.csv", std::str::from_utf8(&bytes).unwrap());
        let mut rows = CsvRows::open(&path).unwrap();
        // A name with blanks around it is read trimmed, as it always was.
        let mut expected = names.clone();
        expected[4] = "plain".into();
        assert_eq!(rows.columns(), expected);
        let mut values = Vec::new();
        assert_eq!(rows.next_row(&mut values).unwrap(), Some(0.0));
        assert_eq!(values, [1.0, 2.0, 3.0, 4.0, 5.0]);
        let open = write_temp("open.csv", "time,\"never closed\n0,1\n");
        let e = CsvRows::open(&open).err().unwrap();
        assert_eq!(e.line, Some(1));
        assert!(
            e.message.contains("a quoted column name is not closed"),
            "{e}"
        );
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
        assert_eq!(fs::read_dir(path.parent().unwrap()).unwrap().count(), 1);
        let back = Table::read(&path).unwrap();
        assert_eq!(back, t);
        assert_eq!(back.first_mismatch(&t, 0.0, 0.0), None);
    }

    #[test]
    fn numbers_are_spelled_as_rust_formats_them() {
        let mut special = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1 + 0.2,
            1e-300,
            -2.5e-308,
            5e-324,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e15,
            1e16,
            123456789012345.6,
            9.999999999999999e14,
            1e-7,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Halfway cases: multiples of 1/4 between 2^50 and 2^51, where
        // the shortest digits stop one place before the exact value's 5.
        for k in 0..2000u64 {
            special.push((1u64 << 50) as f64 + k as f64 * 1.25e11 + 0.25);
            special.push((1u64 << 50) as f64 + k as f64 * 3.5e10 + 0.75);
        }
        special.push(1_308_548_795_726_862.0 + 0.25);
        // Odd mantissas times small powers of two: short exact expansions.
        for shift in -12..=12 {
            for i in 0..500u64 {
                let m = ((1u64 << 52) + i * 7_919_113 + 1) as f64;
                special.push(m * 2f64.powi(shift));
            }
        }
        // Random bit patterns cover every exponent; a SplitMix64 stream.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..200_000 {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            special.push(f64::from_bits(z ^ (z >> 31)));
        }
        // Signals as a run records them: every scale without an exponent.
        for scale in -5..=15 {
            for _ in 0..20_000 {
                x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
                let mut z = x;
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                let unit = (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                special.push(unit * 10f64.powi(scale));
            }
        }
        let mut out = Vec::new();
        for v in special {
            out.clear();
            push_number(&mut out, v);
            assert_eq!(std::str::from_utf8(&out).unwrap(), format!("{v}"), "{v:e}");
        }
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
