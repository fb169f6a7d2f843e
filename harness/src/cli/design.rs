//! `harness design`: an NPC loop from a user's plant and delay bounds.

use super::CliError;
use clap::Args;
use harness::bundle::{self, BundleOptions};
use harness::design::{self, ControllerSpec, DesignSpec, PlantSpec};
use nalgebra::Complex;
use std::path::PathBuf;

#[derive(Args)]
pub struct DesignArgs {
    /// A continuous plant G(s) = NUM/DEN, coefficients in descending powers
    /// of s separated by commas (python-control's and scipy's order), e.g.
    /// `2/1,0.6,1`; sampled with a zero-order hold.
    #[arg(long, value_name = "NUM/DEN", conflicts_with = "discrete")]
    continuous: Option<String>,
    /// A discrete plant G(z) = NUM/DEN, descending powers of z.
    #[arg(long, value_name = "NUM/DEN")]
    discrete: Option<String>,
    /// The sample period Ts.
    #[arg(long)]
    ts: f64,
    /// Closed-loop poles in z, e.g. `0.8+0.2i,0.8-0.2i,0.5`; the rest at 0.
    #[arg(long, conflicts_with_all = ["bandwidth", "controller"])]
    poles: Option<String>,
    /// A continuous natural frequency (rad per unit time) for the dominant
    /// pair of poles, with --damping.
    #[arg(long, requires = "damping", conflicts_with = "controller")]
    bandwidth: Option<f64>,
    /// The damping ratio of the dominant pair.
    #[arg(long, requires = "bandwidth")]
    damping: Option<f64>,
    /// A given nominal controller C/D, ascending powers of z^-1 as the
    /// generator takes them, e.g. `1,-1/0.5,0.1,0.16`.
    #[arg(long, value_name = "C/D")]
    controller: Option<String>,
    /// Place the poles without integral action (C(1) = 0 by default).
    #[arg(long)]
    no_integral: bool,
    /// The largest forward network delay in samples: the horizon N.
    #[arg(long)]
    fwd: usize,
    /// The largest backward network delay in samples: feedbackDelay.
    #[arg(long)]
    bwd: usize,
    /// Print the generator's parameters as one JSON object instead of the report.
    #[arg(long)]
    json: bool,
    /// Also write the whole loop as an SSP archive: the plant (ContinuousPlant
    /// for --continuous, run at a step Ts/k; ArxPlant for --discrete), the
    /// compensator, both channels and the generator, gen.r open.
    #[arg(long, value_name = "LOOP.ssp")]
    out: Option<PathBuf>,
    /// The folder of the FMUs the --out archive packs.
    #[arg(long, value_name = "DIR", default_value = "out/fmus", requires = "out")]
    fmu_dir: PathBuf,
}

fn numbers(argument: &str, text: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    CliError::Usage(format!("{argument}: '{}' is not a finite number", t.trim()))
                })
        })
        .collect()
}

fn fraction(argument: &str, text: &str) -> Result<(Vec<f64>, Vec<f64>), CliError> {
    let (num, den) = text.split_once('/').ok_or_else(|| {
        CliError::Usage(format!(
            "{argument} '{text}': expected NUM/DEN, e.g. 2/1,0.6,1"
        ))
    })?;
    Ok((numbers(argument, num)?, numbers(argument, den)?))
}

/// `a`, `a+bi`, `a-bi` or `bi`.
fn complex(text: &str) -> Option<Complex<f64>> {
    let t = text.trim();
    let Some(body) = t.strip_suffix('i') else {
        return t.parse().ok().map(|re| Complex::new(re, 0.0));
    };
    let split = body
        .char_indices()
        .skip(1)
        .filter(|&(_, c)| c == '+' || c == '-')
        .map(|(i, _)| i)
        .filter(|&i| !body[..i].ends_with(['e', 'E']))
        .last();
    match split {
        Some(i) => Some(Complex::new(
            body[..i].parse().ok()?,
            body[i..].parse().ok()?,
        )),
        None => Some(Complex::new(0.0, body.parse().ok()?)),
    }
}

/// `harness design`.
pub fn run(args: DesignArgs) -> Result<(), CliError> {
    let plant = match (&args.continuous, &args.discrete) {
        (Some(text), _) => {
            let (num, den) = fraction("--continuous", text)?;
            PlantSpec::Continuous { num, den }
        }
        (None, Some(text)) => {
            let (num, den) = fraction("--discrete", text)?;
            PlantSpec::Discrete { num, den }
        }
        (None, None) => {
            return Err(CliError::Usage(
                "give the plant: --continuous NUM/DEN or --discrete NUM/DEN".into(),
            ));
        }
    };
    let poles = args
        .poles
        .as_deref()
        .map(|text| {
            text.split(',')
                .map(|p| {
                    complex(p).ok_or_else(|| {
                        CliError::Usage(format!(
                            "--poles: '{}' is not a number a, a+bi or a-bi",
                            p.trim()
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    let given = args
        .controller
        .as_deref()
        .map(|text| fraction("--controller", text))
        .transpose()?;
    let bandwidth = args.bandwidth.zip(args.damping);
    let controller = ControllerSpec::choose(poles, bandwidth, given, !args.no_integral)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let spec = DesignSpec {
        plant,
        period: args.ts,
        controller,
        forward: args.fwd,
        backward: args.bwd,
    };
    let designed = design::design(&spec).map_err(|e| CliError::Usage(e.to_string()))?;
    let mut written = String::new();
    if let Some(out) = &args.out {
        let system = design::loop_system(&spec, &designed, &args.fmu_dir)
            .map_err(|e| CliError::Usage(e.to_string()))?;
        bundle::bundle(&system, out, &BundleOptions::default()).map_err(CliError::Bundle)?;
        let step = match spec.plant {
            PlantSpec::Continuous { .. } => {
                format!(" at a step Ts/k, e.g. --step {}", args.ts / 10.0)
            }
            PlantSpec::Discrete { .. } => String::new(),
        };
        written = format!(
            "wrote {}: run it{step} with gen.r = r(t + {}) as its input (harness run {} --input \
             FILE.csv)\n",
            out.display(),
            designed.preview,
            out.display()
        );
    }
    let text = if args.json {
        let fields: Vec<String> = designed
            .parameters()
            .iter()
            .map(|(name, v)| format!("\"{name}\": {v:?}"))
            .collect();
        format!("{{{}}}\n", fields.join(", "))
    } else {
        designed.report()
    };
    // Beside the report or the JSON, which stay as they are.
    eprint!("{written}");
    use std::io::Write;
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(CliError::Stdout)
}

#[cfg(test)]
mod tests {
    use super::complex;
    use nalgebra::Complex;

    #[test]
    fn poles_read_as_complex_numbers() {
        assert_eq!(complex("0.5"), Some(Complex::new(0.5, 0.0)));
        assert_eq!(complex("0.8+0.2i"), Some(Complex::new(0.8, 0.2)));
        assert_eq!(complex(" 0.8-0.2i "), Some(Complex::new(0.8, -0.2)));
        assert_eq!(complex("-0.3i"), Some(Complex::new(0.0, -0.3)));
        assert_eq!(complex("1e-3+2e-2i"), Some(Complex::new(1e-3, 2e-2)));
        assert_eq!(complex("x"), None);
    }
}
