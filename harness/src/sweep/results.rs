//! A sweep's results file: one row per trial, as CSV or Parquet, streamed
//! as the trials finish.
//!
//! The columns: `trial`, `seed`; each varied parameter and each component's
//! derived seed as `component.parameter` (the values `harness run --set`
//! takes to reproduce the trial); `sse`, `iae`, `max_abs`; each flag count
//! and counter as `component.output`; `status`, `ok` or the message of the
//! failure. A failed trial's costs are NaN and its counts missing (an empty
//! CSV cell, a Parquet null).

use super::{Sweep, TrialResult, value_text};
use crate::output::OutputFile;
use crate::ssp::Value;
use crate::table::{push_field, push_number};
use std::io::Write;
use std::path::Path;

/// The type of a results column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    Integer,
    Real,
    Boolean,
    Text,
}

/// A results column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub ty: ColumnType,
}

/// The status of a trial that ran to its end.
pub const OK: &str = "ok";

fn value_type(v: &Value) -> ColumnType {
    match v {
        Value::Real(_) => ColumnType::Real,
        Value::Integer(_) => ColumnType::Integer,
        Value::Boolean(_) => ColumnType::Boolean,
        Value::String(_) => ColumnType::Text,
    }
}

/// The columns of `sweep`'s rows.
pub(super) fn columns(sweep: &Sweep) -> Vec<Column> {
    let column = |name: &str, ty| Column {
        name: name.to_string(),
        ty,
    };
    let mut columns = vec![
        column("trial", ColumnType::Integer),
        column("seed", ColumnType::Integer),
    ];
    let (_, first) = sweep.overrides(0);
    for (name, o) in sweep.parameter_columns().iter().zip(&first) {
        columns.push(column(name, value_type(&o.value)));
    }
    for name in ["sse", "iae", "max_abs"] {
        columns.push(column(name, ColumnType::Real));
    }
    for name in sweep.count_columns() {
        columns.push(column(&name, ColumnType::Integer));
    }
    columns.push(column("status", ColumnType::Text));
    columns
}

/// A results file being written.
pub trait ResultsWriter {
    fn write(&mut self, result: &TrialResult) -> Result<(), String>;
    /// Flushes everything and returns the file, to be committed.
    fn finish(self: Box<Self>) -> Result<OutputFile, String>;
}

/// A writer for `file`, CSV or Parquet as its name ends.
pub fn writer(file: OutputFile, columns: &[Column]) -> Result<Box<dyn ResultsWriter>, String> {
    let extension = file
        .path()
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("csv") => Ok(Box::new(CsvResults::new(file, columns)?)),
        Some("parquet") => parquet_writer(file, columns),
        _ => Err(format!(
            "{}: the results file is .csv or .parquet",
            file.path().display()
        )),
    }
}

/// Whether `path` names a results file this build writes.
pub fn check_results_path(path: &Path) -> Result<(), String> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("csv") => Ok(()),
        Some("parquet") if cfg!(feature = "parquet") => Ok(()),
        Some("parquet") => Err(
            "this harness is built without Parquet (cargo feature `parquet`); write .csv".into(),
        ),
        _ => Err("the results file is .csv or .parquet".into()),
    }
}

struct CsvResults {
    out: std::io::BufWriter<OutputFile>,
    line: Vec<u8>,
    /// The count columns, which a failed trial leaves empty.
    counts: usize,
}

impl CsvResults {
    fn new(file: OutputFile, columns: &[Column]) -> Result<Self, String> {
        let mut out = std::io::BufWriter::new(file);
        let mut line = Vec::new();
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                line.push(b',');
            }
            push_field(&mut line, &c.name);
        }
        line.push(b'\n');
        out.write_all(&line).map_err(|e| e.to_string())?;
        let costs = columns
            .iter()
            .position(|c| c.name == "sse")
            .expect("every sweep has costs");
        let counts = columns.len() - costs - 4;
        Ok(CsvResults { out, line, counts })
    }
}

impl ResultsWriter for CsvResults {
    fn write(&mut self, r: &TrialResult) -> Result<(), String> {
        let line = &mut self.line;
        line.clear();
        let integer = |line: &mut Vec<u8>, x: i64| {
            line.extend_from_slice(itoa::Buffer::new().format(x).as_bytes());
            line.push(b',');
        };
        integer(line, r.trial as i64);
        integer(line, r.seed);
        for v in &r.parameters {
            match v {
                Value::Real(x) => push_number(line, *x),
                _ => push_field(line, &value_text(v)),
            }
            line.push(b',');
        }
        for x in [r.sse, r.iae, r.max_abs] {
            push_number(line, x);
            line.push(b',');
        }
        if r.status.is_ok() {
            for &x in &r.counts {
                integer(line, x);
            }
        } else {
            line.extend(std::iter::repeat_n(b',', self.counts));
        }
        match &r.status {
            Ok(()) => line.extend_from_slice(OK.as_bytes()),
            Err(message) => push_field(line, message),
        }
        line.push(b'\n');
        self.out.write_all(line).map_err(|e| e.to_string())
    }

    fn finish(self: Box<Self>) -> Result<OutputFile, String> {
        self.out
            .into_inner()
            .map_err(|e| e.into_error().to_string())
    }
}

#[cfg(feature = "parquet")]
fn parquet_writer(file: OutputFile, columns: &[Column]) -> Result<Box<dyn ResultsWriter>, String> {
    Ok(Box::new(parquet_results::ParquetResults::new(
        file, columns,
    )?))
}

#[cfg(not(feature = "parquet"))]
fn parquet_writer(file: OutputFile, _: &[Column]) -> Result<Box<dyn ResultsWriter>, String> {
    Err(format!(
        "{}: this harness is built without Parquet (cargo feature `parquet`)",
        file.path().display()
    ))
}

#[cfg(feature = "parquet")]
mod parquet_results {
    use super::{Column, ColumnType, OK, ResultsWriter, TrialResult};
    use crate::output::OutputFile;
    use crate::ssp::Value;
    use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
    use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DataType, DoubleType, Int64Type};
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::{SerializedColumnWriter, SerializedFileWriter};
    use parquet::schema::types::Type;
    use std::sync::Arc;

    /// Rows per row group: what is kept in memory before it is written.
    const ROW_GROUP: usize = 8192;

    pub(super) struct ParquetResults {
        writer: SerializedFileWriter<OutputFile>,
        columns: Vec<Column>,
        rows: Vec<TrialResult>,
    }

    fn error(e: impl std::fmt::Display) -> String {
        format!("writing Parquet: {e}")
    }

    /// Writes one column's `values`; `levels` has a 1 for each row with a
    /// value and a 0 for each null.
    fn write_values<T: DataType>(
        writer: &mut SerializedColumnWriter<'_>,
        values: &[T::T],
        levels: &[i16],
    ) -> Result<(), String> {
        writer
            .typed::<T>()
            .write_batch(values, Some(levels), None)
            .map(drop)
            .map_err(error)
    }

    impl ParquetResults {
        pub(super) fn new(file: OutputFile, columns: &[Column]) -> Result<Self, String> {
            let fields = columns
                .iter()
                .map(|c| {
                    let (physical, logical) = match c.ty {
                        ColumnType::Integer => (Physical::INT64, None),
                        ColumnType::Real => (Physical::DOUBLE, None),
                        ColumnType::Boolean => (Physical::BOOLEAN, None),
                        ColumnType::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
                    };
                    Type::primitive_type_builder(&c.name, physical)
                        .with_repetition(Repetition::OPTIONAL)
                        .with_logical_type(logical)
                        .build()
                        .map(Arc::new)
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(error)?;
            let schema = Type::group_type_builder("sweep")
                .with_fields(fields)
                .build()
                .map_err(error)?;
            let properties = WriterProperties::builder()
                .set_compression(Compression::SNAPPY)
                .build();
            let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties))
                .map_err(error)?;
            Ok(ParquetResults {
                writer,
                columns: columns.to_vec(),
                rows: Vec::with_capacity(ROW_GROUP),
            })
        }

        /// Writes the rows kept as one row group.
        fn flush(&mut self) -> Result<(), String> {
            if self.rows.is_empty() {
                return Ok(());
            }
            let mut group = self.writer.next_row_group().map_err(error)?;
            let parameters = 2;
            let costs = parameters + self.rows[0].parameters.len();
            let counts = costs + 3;
            let status = self.columns.len() - 1;
            for (k, column) in self.columns.iter().enumerate() {
                let mut writer = group
                    .next_column()
                    .map_err(error)?
                    .ok_or_else(|| error("fewer columns than the schema"))?;
                match column.ty {
                    ColumnType::Integer => {
                        let mut levels = Vec::with_capacity(self.rows.len());
                        let mut values = Vec::with_capacity(self.rows.len());
                        for r in &self.rows {
                            let cell = if k == 0 {
                                Some(r.trial as i64)
                            } else if k == 1 {
                                Some(r.seed)
                            } else if k < costs {
                                match r.parameters[k - parameters] {
                                    Value::Integer(x) => Some(i64::from(x)),
                                    _ => None,
                                }
                            } else {
                                r.counts.get(k - counts).copied()
                            };
                            levels.push(i16::from(cell.is_some()));
                            values.extend(cell);
                        }
                        write_values::<Int64Type>(&mut writer, &values, &levels)?;
                    }
                    ColumnType::Real => {
                        let values: Vec<f64> = self
                            .rows
                            .iter()
                            .map(|r| match k {
                                _ if k == costs => r.sse,
                                _ if k == costs + 1 => r.iae,
                                _ if k == costs + 2 => r.max_abs,
                                _ => match r.parameters[k - parameters] {
                                    Value::Real(x) => x,
                                    _ => f64::NAN,
                                },
                            })
                            .collect();
                        write_values::<DoubleType>(&mut writer, &values, &vec![1; values.len()])?;
                    }
                    ColumnType::Boolean => {
                        let values: Vec<bool> = self
                            .rows
                            .iter()
                            .map(|r| matches!(r.parameters[k - parameters], Value::Boolean(true)))
                            .collect();
                        write_values::<BoolType>(&mut writer, &values, &vec![1; values.len()])?;
                    }
                    ColumnType::Text => {
                        let values: Vec<ByteArray> = self
                            .rows
                            .iter()
                            .map(|r| {
                                let text = if k == status {
                                    match &r.status {
                                        Ok(()) => OK.to_string(),
                                        Err(m) => m.clone(),
                                    }
                                } else {
                                    super::value_text(&r.parameters[k - parameters])
                                };
                                ByteArray::from(text.into_bytes())
                            })
                            .collect();
                        write_values::<ByteArrayType>(
                            &mut writer,
                            &values,
                            &vec![1; values.len()],
                        )?;
                    }
                }
                writer.close().map_err(error)?;
            }
            group.close().map_err(error)?;
            self.rows.clear();
            Ok(())
        }
    }

    impl ResultsWriter for ParquetResults {
        fn write(&mut self, result: &TrialResult) -> Result<(), String> {
            self.rows.push(result.clone());
            if self.rows.len() == ROW_GROUP {
                self.flush()?;
            }
            Ok(())
        }

        fn finish(mut self: Box<Self>) -> Result<OutputFile, String> {
            self.flush()?;
            self.writer.into_inner().map_err(error)
        }
    }
}
