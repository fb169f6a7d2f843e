//! `harness moments`: the exact moments of the NPC loop of a system under
//! its channels' random delays.

use super::{CliError, create_output, say, system_files};
use clap::Args;
use harness::moments::{self, LoopSetup, Report};
use harness::table::{push_field, push_number};
use harness::{output, plot, ssp, text};
use std::path::PathBuf;

#[derive(Args)]
pub struct MomentsArgs {
    /// An SSP system (.ssd or .ssp) holding one NPC loop: NpcGenerator,
    /// NpcCompensator and ArxPlant, each channel a NetworkDelay or none.
    system: PathBuf,
    /// CSV of the reference: the column GEN.r, or of the system input
    /// feeding it, as `harness run --input` reads it.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Stop time (default: the system's stopTime).
    #[arg(long)]
    stop_time: Option<f64>,
    /// The error e = A - B: A is PLANT.y or COMP.u, B a number, GEN.r or
    /// GEN.r@k (k samples earlier), as `harness sweep --error` (default:
    /// PLANT.y:GEN.r@preview).
    #[arg(long, value_name = "A[:B]")]
    error: Option<String>,
    /// CSV: time, then mean and standard deviation of y, u and e per sample.
    #[arg(long)]
    out: Option<PathBuf>,
    /// PNG fan chart: the exact mean ± 2σ of y over 50 Monte Carlo runs of
    /// the same system (seeded as `harness sweep` seeds trials 0..49).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

/// The Monte Carlo runs the fan chart shows.
const FAN_RUNS: usize = 50;

/// `harness moments`.
pub fn run(args: MomentsArgs) -> Result<(), CliError> {
    let system = ssp::load(&args.system)?;
    let mut taken = system_files(&system);
    if let Some(input) = &args.input {
        taken.push(("the --input file", input.as_path()));
    }
    for (flag, path) in [("--out", &args.out), ("--plot", &args.plot)] {
        if let Some(path) = path {
            drop(create_output(flag, path, &taken)?);
            taken.push((
                if flag == "--out" {
                    "the --out file"
                } else {
                    "the --plot file"
                },
                path,
            ));
        }
    }
    let (setup, report) = moments::analyse_system(
        &system,
        args.input.as_deref(),
        args.stop_time,
        args.error.as_deref(),
    )?;
    if let Some(out) = &args.out {
        output::write_file(out, &csv(&setup, &report))?;
    }
    if let Some(path) = &args.plot {
        let runs = moments::monte_carlo_outputs(
            &system,
            &setup,
            &report,
            args.input.as_deref(),
            FAN_RUNS,
        )?;
        let mut file = output::OutputFile::create(path)?;
        let m = &report.moments;
        plot::plot_fan(
            &mut file,
            &format!(
                "{}.y: exact mean ± 2σ and {FAN_RUNS} runs",
                setup.plant_name
            ),
            setup.period,
            &m.y_mean,
            &m.y_std(),
            &runs,
        )?;
        file.commit()?;
    }
    say(if args.json {
        json(&report)
    } else {
        summary(&setup, &report)
    })
}

fn csv(setup: &LoopSetup, report: &Report) -> Vec<u8> {
    let mut out = Vec::new();
    let y = format!("{}.y", setup.plant_name);
    let u = format!("{}.u", setup.compensator);
    let names = [
        "time".to_string(),
        format!("{y} mean"),
        format!("{y} std"),
        format!("{u} mean"),
        format!("{u} std"),
        "error mean".to_string(),
        "error std".to_string(),
    ];
    for (i, name) in names.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_field(&mut out, name);
    }
    out.push(b'\n');
    let m = &report.moments;
    let (y_std, u_std) = (m.y_std(), m.u_std());
    for n in 0..report.times.len() {
        let row = [
            report.times[n],
            m.y_mean[n],
            y_std[n],
            m.u_mean[n],
            u_std[n],
            report.error_mean[n],
            report.error_std[n],
        ];
        for (i, v) in row.into_iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            push_number(&mut out, v);
        }
        out.push(b'\n');
    }
    out
}

/// A JSON number, or null for what is not finite.
fn json_number(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => {
            let mut out = Vec::new();
            push_number(&mut out, v);
            String::from_utf8(out).expect("digits")
        }
        _ => "null".into(),
    }
}

fn json(report: &Report) -> String {
    let fields = [
        ("samples", Some(report.times.len() as f64)),
        ("expected_sse", Some(report.expected_sse)),
        ("mss_radius", Some(report.radius.radius)),
        ("mss_residual", Some(report.radius.residual)),
        ("stationary_variance_y", report.stationary_variance),
        ("states", Some(report.states as f64)),
        ("dimension", Some(report.dimension as f64)),
    ];
    let body: Vec<String> = fields
        .iter()
        .map(|(name, v)| format!("\"{name}\": {}", json_number(*v)))
        .collect();
    format!("{{{}}}", body.join(", "))
}

fn summary(setup: &LoopSetup, report: &Report) -> String {
    let radius = &report.radius;
    let verdict = if radius.radius < 1.0 {
        "mean-square stable: E|x(t)|² decays"
    } else {
        "not mean-square stable"
    };
    let mut text = format!(
        "{} samples of Ts = {}; {} states of the applied packet's age, state dimension {}\n\
         expected sum of squared errors E[sse] = {}\n\
         mean-square radius {:.6} ({} applications of the operator, residual {:.1e}): {verdict}",
        report.times.len(),
        text::number(setup.period),
        report.states,
        report.dimension,
        text::number(report.expected_sse),
        radius.radius,
        radius.iterations,
        radius.residual,
    );
    if let Some(v) = report.stationary_variance {
        text.push_str(&format!(
            "\nstationary variance of {}.y (the last reference held): {}",
            setup.plant_name,
            text::number(v)
        ));
    }
    text
}
