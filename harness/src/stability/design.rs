//! The generator design from NpcGenerator parameter values, and the delay
//! ranges of the command line.

use super::StabilityError;
use fmi_export::Model;
use fmi_export::variables::{Causality, Kind, Start, Variable};
use fmu_npc::generator::Design;
use fmu_npc::models::NpcGenerator;

/// The parameters that make up a [`Design`] (arrays by their name).
const DESIGN_ARRAYS: [&str; 4] = ["A", "B", "C", "D"];
const DESIGN_SCALARS: [&str; 3] = ["delay", "N", "feedbackDelay"];

fn generator_parameters() -> Vec<Variable> {
    NpcGenerator::layout()
        .table
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .cloned()
        .collect()
}

/// Checks that every name is a parameter of NpcGenerator.
pub fn check_parameter_names<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), StabilityError> {
    let parameters = generator_parameters();
    for name in names {
        if !parameters.iter().any(|v| v.name == name) {
            let known: Vec<&str> = parameters.iter().map(|v| v.name.as_str()).collect();
            return Err(StabilityError::Design(format!(
                "'{name}' is not an NpcGenerator parameter (parameters: {})",
                known.join(", ")
            )));
        }
    }
    Ok(())
}

/// The number `text` given for `variable`, checked against its type.
fn parse_value(variable: &Variable, text: &str) -> Result<f64, String> {
    let text = text.trim();
    match variable.kind {
        Kind::Real => text
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                format!(
                    "parameter {} = '{text}': a Real parameter needs a finite number",
                    variable.name
                )
            }),
        Kind::Integer => text.parse::<i32>().map(f64::from).map_err(|_| {
            format!(
                "parameter {} = '{text}': an Integer parameter needs an integer",
                variable.name
            )
        }),
        Kind::Boolean | Kind::String => Err(format!(
            "parameter {} is not numeric and takes no part in the design",
            variable.name
        )),
    }
}

fn start_value(variable: &Variable) -> f64 {
    match variable.start {
        Some(Start::Real(v)) => v,
        Some(Start::Integer(v)) => f64::from(v),
        _ => 0.0,
    }
}

/// The generator design (model A, B, d; controller C, D; horizon N; backward
/// delay f) from NpcGenerator parameters: `value(name)` gives the value of
/// the parameter `name` (e.g. `A[1]`, `N`) as text when it is set, and the
/// model's start value is used otherwise. The text is checked against the
/// parameter's type and the design against [`Design::new`]'s rules.
pub fn generator_design(value: &dyn Fn(&str) -> Option<String>) -> Result<Design, StabilityError> {
    let read = |v: &Variable| -> Result<f64, StabilityError> {
        match value(&v.name) {
            Some(text) => parse_value(v, &text).map_err(StabilityError::Design),
            None => Ok(start_value(v)),
        }
    };
    let mut arrays: [Vec<f64>; 4] = Default::default();
    let mut scalars = [0i64; 3];
    for v in &generator_parameters() {
        let base = v.name.split('[').next().unwrap_or(&v.name);
        if let Some(a) = DESIGN_ARRAYS.iter().position(|&n| n == base) {
            let i = v.array_index.unwrap_or(0);
            if arrays[a].len() <= i {
                arrays[a].resize(i + 1, 0.0);
            }
            arrays[a][i] = read(v)?;
        } else if let Some(s) = DESIGN_SCALARS.iter().position(|&n| n == v.name) {
            scalars[s] = read(v)? as i64;
        }
    }
    let [a, b, c, d] = arrays;
    let [delay, horizon, f] = scalars;
    Design::new(&a, &b, delay, &c, &d, horizon, f)
        .map_err(|e| StabilityError::Design(e.to_string()))
}

/// The largest delay of a grid, forward or backward: the cost of a point
/// grows with about the cube of its polynomial's degree (at f = 1000 about
/// 5 s a point on this project's test machine, at f = 3000 over 4 minutes).
pub const MAX_GRID_DELAY: usize = 2_000;

/// The most points of a grid: sixteen times the paper's Fig. 5.
pub const MAX_GRID_POINTS: usize = 100_000;

/// A delay range: `a` (one value), `a..b` (inclusive) or `a..b:s` (step s).
pub fn parse_range(what: &str, text: &str) -> Result<Vec<usize>, StabilityError> {
    let fail = |rule: &str| StabilityError::Range {
        argument: what.to_string(),
        text: text.to_string(),
        rule: rule.to_string(),
    };
    let number = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| fail(&format!("'{s}' is not a non-negative integer")))
    };
    let (span, step) = match text.split_once(':') {
        Some((span, step)) => (span, number(step)?),
        None => (text, 1),
    };
    if step == 0 {
        return Err(fail("the step must be at least 1"));
    }
    let (lo, hi) = match span.split_once("..") {
        Some((lo, hi)) => (number(lo)?, number(hi)?),
        None => {
            let v = number(span)?;
            (v, v)
        }
    };
    if hi < lo {
        return Err(fail("the range a..b needs a <= b"));
    }
    if hi > MAX_GRID_DELAY {
        return Err(fail(&format!(
            "a delay of the grid is at most {MAX_GRID_DELAY} samples"
        )));
    }
    Ok((lo..=hi).step_by(step).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn lookup(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| map.get(name).cloned()
    }

    #[test]
    fn names_override_start_values() {
        let design = generator_design(&lookup(&[
            ("A[1]", "-1.088"),
            ("A[2]", "0.2369"),
            ("B[0]", "0.009201"),
            ("B[1]", "0.005709"),
            ("C[1]", "-1"),
            ("D[0]", "0.5"),
            ("D[1]", "0.1"),
            ("D[2]", "0.16"),
            ("feedbackDelay", "7"),
        ]))
        .unwrap();
        assert_eq!(design.a().coeffs(), &[1.0, -1.088, 0.2369]);
        assert_eq!(design.d().coeffs(), &[0.5, 0.1, 0.16]);
        // Start values: delay 1, N 25.
        assert_eq!(design.plant_delay(), 1);
        assert_eq!(design.horizon(), 25);
        assert_eq!(design.feedback_delay(), 7);
    }

    #[test]
    fn bad_values_name_the_parameter_and_the_rule() {
        let text = |e: StabilityError| match e {
            StabilityError::Design(text) => text,
            other => panic!("not a design error: {other}"),
        };
        let e = text(generator_design(&lookup(&[("N", "2.5")])).unwrap_err());
        assert!(
            e.contains("parameter N = '2.5'") && e.contains("Integer"),
            "{e}"
        );
        let e = text(generator_design(&lookup(&[("A[0]", "nan")])).unwrap_err());
        assert!(e.contains("A[0]") && e.contains("finite"), "{e}");
        // B = 0 with D = 0 start values is valid, but N = 40 is not.
        let e = text(generator_design(&lookup(&[("N", "40")])).unwrap_err());
        assert!(e.contains("parameter N") && e.contains("0..=32"), "{e}");
        let e = text(check_parameter_names(["A[1]", "Nope"]).unwrap_err());
        assert!(e.contains("'Nope'") && e.contains("feedbackDelay"), "{e}");
        assert!(check_parameter_names(["meas.stamp"]).is_err());
    }

    #[test]
    fn ranges() {
        assert_eq!(parse_range("--fwd", "3").unwrap(), vec![3]);
        assert_eq!(parse_range("--fwd", "0..3").unwrap(), vec![0, 1, 2, 3]);
        assert_eq!(parse_range("--bwd", "0..10:5").unwrap(), vec![0, 5, 10]);
        assert_eq!(parse_range("--bwd", "1..8:3").unwrap(), vec![1, 4, 7]);
        for bad in ["3..1", "a..2", "0..4:0", "-1..2", ""] {
            let e = parse_range("--bwd", bad).unwrap_err();
            assert!(
                matches!(&e, StabilityError::Range { argument, text, .. } if argument == "--bwd" && text == bad),
                "{e}"
            );
            assert!(
                e.to_string().starts_with(&format!("--bwd '{bad}': ")),
                "{e}"
            );
        }
    }
}
