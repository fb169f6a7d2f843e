//! How one FMU presents its model: its timing and the start values of its
//! parameters and inputs. The same binary serves every variant of a model; an FMU that
//! is not the default variant carries `resources/variant.txt`, and its
//! model description (with its GUID) is the one the variant gives, so that
//! any tool, whatever it sets, starts the FMU with the values it shows.
//!
//! The file, line by line (blank lines and lines starting with `#` are
//! ignored):
//!
//! ```text
//! model NpcCompensator
//! timing decoupled
//! steps-per-sample 6
//! hold
//! start N = 25
//! start y = 0.1
//! ```
//!
//! `model` comes first; `timing` is `same-sample` (the default) or
//! `decoupled`, and in the decoupled timing `steps-per-sample K` (the
//! fewest communication steps per sample the FMU takes) and `hold` (the
//! outputs the model declares anticipated are held for the whole sample)
//! may follow; each `start` names a parameter or an input once and gives
//! its value after ` = `, as the model description writes it. (An input's
//! start value is what the decoupled timing's first step takes.)

use crate::variables::{Causality, Kind, Start, Table};
use std::fmt;
use std::io::Read;
use std::path::Path;

/// The file a variant FMU carries in its `resources` folder.
pub const VARIANT_FILE: &str = "variant.txt";

/// The largest variant file read (a model's parameters take a few KB).
pub const MAX_VARIANT_BYTES: u64 = 1 << 20;

/// When an FMU's outputs may depend on its inputs (docs/semantics.md, "Timing").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Timing {
    /// The outputs at a communication point follow the inputs set at that
    /// point, as `<ModelStructure><Outputs>` declares, and a sample is
    /// committed at its first communication point: for masters that
    /// evaluate outputs in dependency order.
    #[default]
    SameSample,
    /// No output depends on an input of the same communication point: each
    /// is what the same-sample FMU showed one communication step before,
    /// and a sample is committed at its last communication point; the
    /// inputs set before the first step are not used. Every master
    /// (Jacobi, Gauss-Seidel in any order) computes the same.
    Decoupled,
}

impl Timing {
    pub const ALL: [Timing; 2] = [Timing::SameSample, Timing::Decoupled];

    /// Its name in variant files and on command lines.
    pub fn name(self) -> &'static str {
        match self {
            Timing::SameSample => "same-sample",
            Timing::Decoupled => "decoupled",
        }
    }

    pub fn from_name(name: &str) -> Option<Timing> {
        Timing::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A timing and the start values that differ from the model's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Variant {
    pub timing: Timing,
    /// In the decoupled timing: hold each output the model declares
    /// anticipated for the whole sample, at the value computed when the
    /// sample before was committed (for a consumer that integrates it over
    /// the sample, such as a continuous-time plant); else it follows the
    /// inputs one step late, as the other outputs do.
    pub hold: bool,
    /// In the decoupled timing: the fewest communication steps per sample
    /// the FMU takes (it refuses a coarser step).
    pub steps_per_sample: Option<u32>,
    /// Parameter or input name and start value, as the model description
    /// writes it.
    starts: Vec<(String, String)>,
}

/// Why a variant cannot be read or applied; the text names the file (when
/// there is one), the line or parameter, and the rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariantError(pub String);

impl fmt::Display for VariantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for VariantError {}

impl Variant {
    /// The variant with `timing` and the model's own start values.
    pub fn with_timing(timing: Timing) -> Self {
        Variant {
            timing,
            hold: false,
            steps_per_sample: None,
            starts: Vec::new(),
        }
    }

    /// The variant of model `table` with `timing` that runs right at any
    /// step and with any consumer: in the decoupled timing it holds its
    /// anticipated outputs, if it has any.
    pub fn any_step(timing: Timing, table: &Table) -> Self {
        Variant {
            hold: timing == Timing::Decoupled && table.has_anticipated(),
            ..Variant::with_timing(timing)
        }
    }

    /// Whether it is the model's default: same-sample, its own start values.
    pub fn is_default(&self) -> bool {
        *self == Variant::default()
    }

    /// Sets the start value of parameter or input `name` (replacing an
    /// earlier one).
    pub fn set_start(&mut self, name: &str, start: &Start) {
        let text = start.xml_value();
        match self.starts.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = text,
            None => self.starts.push((name.to_string(), text)),
        }
    }

    /// The start values it sets, as text.
    pub fn starts(&self) -> &[(String, String)] {
        &self.starts
    }

    /// `table` with this variant's start values; an unknown name, an output,
    /// or a value that is not of the variable's type is refused with its
    /// name and the rule.
    pub fn apply(&self, table: &Table) -> Result<Table, VariantError> {
        let mut varied = table.clone();
        for (name, text) in &self.starts {
            let v = table
                .by_name(name)
                .ok_or_else(|| VariantError(format!("'{name}' is not a variable of the model")))?;
            if v.causality == Causality::Output {
                return Err(VariantError(format!(
                    "'{name}' is an output: a variant sets the start values of parameters and \
                     inputs only"
                )));
            }
            let bad = |rule: &str| {
                VariantError(format!(
                    "start value '{text}' of {} {} '{name}': {rule}",
                    v.kind.xml_name(),
                    v.causality.xml_name()
                ))
            };
            let start = match v.kind {
                Kind::Real => match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Start::Real(x),
                    _ => return Err(bad("expected a finite number")),
                },
                Kind::Integer => Start::Integer(
                    text.parse::<i32>()
                        .map_err(|_| bad("expected a 32-bit integer"))?,
                ),
                Kind::Boolean => match text.as_str() {
                    "true" => Start::Boolean(true),
                    "false" => Start::Boolean(false),
                    _ => return Err(bad("expected true or false")),
                },
                Kind::String => Start::String(text.clone()),
            };
            varied.set_start(v.value_reference, start);
        }
        Ok(varied)
    }

    /// The variant file of model `identifier`.
    ///
    /// # Errors
    /// A string value with a line break, or with white space at either end,
    /// which the file could not give back.
    pub fn to_file(&self, identifier: &str) -> Result<String, VariantError> {
        let mut text = format!(
            "# The variant of {identifier} this FMU is: its timing and the start values of its \
             parameters\n# (docs/semantics.md, \"Timing\"). The GUID of modelDescription.xml \
             is a hash of the\n# description these give; a changed line makes the FMU refuse \
             to instantiate.\nmodel {identifier}\ntiming {}\n",
            self.timing
        );
        if let Some(k) = self.steps_per_sample {
            text.push_str(&format!("steps-per-sample {k}\n"));
        }
        if self.hold {
            text.push_str("hold\n");
        }
        for (name, value) in &self.starts {
            if value.contains(['\n', '\r']) || value.trim() != value {
                return Err(VariantError(format!(
                    "the start value of '{name}' has a line break or white space at an end, \
                     which a variant file cannot hold"
                )));
            }
            text.push_str(&format!("start {name} = {value}\n"));
        }
        Ok(text)
    }

    /// Reads a variant file's text: the model identifier and the variant.
    /// `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<(String, Variant), VariantError> {
        let mut model: Option<String> = None;
        let mut timing: Option<Timing> = None;
        let mut variant = Variant::default();
        for (number, line) in text.lines().enumerate() {
            let fail = |rule: String| VariantError(format!("{file}:{}: {rule}", number + 1));
            if line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
            match (key, &model) {
                ("model", None) if !rest.is_empty() => model = Some(rest.to_string()),
                ("model", Some(_)) => return Err(fail("a second 'model' line".into())),
                (_, None) => {
                    return Err(fail(
                        "the first line that is not a comment must be 'model IDENTIFIER'".into(),
                    ));
                }
                ("timing", _) if timing.is_some() => {
                    return Err(fail("a second 'timing' line".into()));
                }
                ("timing", _) => {
                    timing = Some(Timing::from_name(rest).ok_or_else(|| {
                        fail(format!(
                            "timing '{rest}': expected {} or {}",
                            Timing::SameSample,
                            Timing::Decoupled
                        ))
                    })?);
                }
                ("steps-per-sample", _) if variant.steps_per_sample.is_some() => {
                    return Err(fail("a second 'steps-per-sample' line".into()));
                }
                ("steps-per-sample", _) => {
                    let k = rest
                        .parse::<u32>()
                        .ok()
                        .filter(|&k| (1..=crate::clock::MAX_RATIO).contains(&k))
                        .ok_or_else(|| {
                            fail(format!(
                                "steps-per-sample '{rest}': expected a whole number from 1 to {}",
                                crate::clock::MAX_RATIO
                            ))
                        })?;
                    variant.steps_per_sample = Some(k);
                }
                ("hold", _) if rest.is_empty() && !variant.hold => variant.hold = true,
                ("hold", _) => {
                    return Err(fail("'hold' takes no value and is given once".into()));
                }
                ("start", _) => {
                    let (name, value) = rest
                        .split_once(" = ")
                        .or_else(|| rest.strip_suffix(" =").map(|n| (n, "")))
                        .ok_or_else(|| fail("expected 'start NAME = VALUE'".into()))?;
                    if variant.starts.iter().any(|(n, _)| n == name) {
                        return Err(fail(format!("'{name}' is given a second time")));
                    }
                    variant.starts.push((name.to_string(), value.to_string()));
                }
                _ => {
                    return Err(fail(format!(
                        "'{key}': expected a line 'model', 'timing' or 'start'"
                    )));
                }
            }
        }
        let model =
            model.ok_or_else(|| VariantError(format!("{file}: no 'model IDENTIFIER' line")))?;
        variant.timing = timing.unwrap_or_default();
        Ok((model, variant))
    }

    /// Reads [`VARIANT_FILE`] of the resources folder `folder`: `Ok(None)`
    /// when there is none.
    pub fn read(folder: &Path) -> Result<Option<(String, Variant)>, VariantError> {
        let path = folder.join(VARIANT_FILE);
        let shown = path.display().to_string();
        let file = match std::fs::File::open(&path) {
            Ok(file) => file,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(VariantError(format!("{shown}: cannot be read: {e}"))),
        };
        let mut bytes = Vec::new();
        file.take(MAX_VARIANT_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| VariantError(format!("{shown}: cannot be read: {e}")))?;
        if bytes.len() as u64 > MAX_VARIANT_BYTES {
            return Err(VariantError(format!(
                "{shown}: larger than {MAX_VARIANT_BYTES} bytes, more than a variant needs"
            )));
        }
        let text = String::from_utf8(bytes)
            .map_err(|_| VariantError(format!("{shown}: not UTF-8 text")))?;
        Self::parse(&text, &shown).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::test_model::Integrator;

    fn table() -> Table {
        Integrator::layout().table.clone()
    }

    #[test]
    fn a_variant_file_reads_back_as_written() {
        let mut v = Variant::with_timing(Timing::Decoupled);
        v.steps_per_sample = Some(6);
        v.set_start("gain", &Start::Real(-0.1));
        v.set_start("limit", &Start::Real(1e300));
        v.set_start("gain", &Start::Real(2.5));
        v.set_start("u", &Start::Real(0.5));
        let text = v.to_file("Integrator").unwrap();
        let (model, read) = Variant::parse(&text, "variant.txt").unwrap();
        assert_eq!(model, "Integrator");
        assert_eq!(read, v);
        assert_eq!(read.starts().len(), 3, "a start set twice is one start");
        let varied = read.apply(&table()).unwrap();
        let gain = varied.by_name("gain").unwrap();
        assert_eq!(gain.start, Some(Start::Real(2.5)));
        assert_eq!(varied.start_values().real[gain.slot()], 2.5);
        let u = varied.by_name("u").unwrap();
        assert_eq!(varied.start_values().real[u.slot()], 0.5);
        assert!(Variant::default().is_default() && !v.is_default());
    }

    #[test]
    fn bad_lines_and_values_are_named_with_their_rule() {
        for (text, expected) in [
            ("timing decoupled\n", "variant.txt:1: the first line"),
            ("model X\nmodel Y\n", "variant.txt:2: a second 'model' line"),
            (
                "model X\ntiming fast\n",
                "timing 'fast': expected same-sample or decoupled",
            ),
            (
                "model X\ntiming decoupled\ntiming decoupled\n",
                "a second 'timing'",
            ),
            (
                "model X\nstart gain 2\n",
                "variant.txt:2: expected 'start NAME = VALUE'",
            ),
            (
                "model X\nstart gain = 1\nstart gain = 2\n",
                "'gain' is given a second time",
            ),
            (
                "model X\nspeed 3\n",
                "'speed': expected a line 'model', 'timing' or 'start'",
            ),
            (
                "# only a comment\n",
                "variant.txt: no 'model IDENTIFIER' line",
            ),
        ] {
            let error = Variant::parse(text, "variant.txt").unwrap_err().0;
            assert!(error.contains(expected), "{text:?}: {error}");
        }
        for (name, value, expected) in [
            (
                "gain",
                "fast",
                "start value 'fast' of Real parameter 'gain': expected a finite number",
            ),
            ("gain", "inf", "expected a finite number"),
            (
                "y",
                "1",
                "'y' is an output: a variant sets the start values of parameters and inputs",
            ),
            (
                "u",
                "x",
                "start value 'x' of Real input 'u': expected a finite number",
            ),
            ("nothing", "1", "'nothing' is not a variable of the model"),
        ] {
            let text = format!("model Integrator\nstart {name} = {value}\n");
            let (_, v) = Variant::parse(&text, "v").unwrap();
            let error = v.apply(&table()).unwrap_err().0;
            assert!(error.contains(expected), "{name} = {value}: {error}");
        }
        let mut v = Variant::default();
        v.set_start("trace", &Start::String("a\nb".into()));
        assert!(v.to_file("X").unwrap_err().0.contains("line break"));
    }

    #[test]
    fn a_missing_file_is_no_variant_and_a_huge_one_is_refused() {
        let folder = std::env::temp_dir().join(format!("variant-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        assert_eq!(Variant::read(&folder), Ok(None));
        let huge = "# x\n".repeat((MAX_VARIANT_BYTES as usize) / 4 + 1);
        std::fs::write(folder.join(VARIANT_FILE), huge).unwrap();
        let error = Variant::read(&folder).unwrap_err().0;
        std::fs::remove_dir_all(&folder).unwrap();
        assert!(error.contains("larger than 1048576 bytes"), "{error}");
    }
}
