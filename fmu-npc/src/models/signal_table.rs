//! SignalTable: a signal from a table file, such as a loop's reference.

use crate::generator::ParameterError;
use crate::signal::PiecewiseConstant;
use fmi_export::{Environment, Events, LayoutCell, Model, Package, TableBuilder, Values, Var};
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// How close to a sample's time a row's time counts as at it, in sample
/// periods (as the harness reads its --input file, in steps).
const TOLERANCE: f64 = 1e-9;

pub struct Vars {
    ts: Var<f64>,
    table: Var<String>,
    y: Var<f64>,
}

#[derive(Clone, Debug)]
pub struct SignalTable {
    signal: PiecewiseConstant,
    ts: f64,
    sample: i64,
}

impl Model for SignalTable {
    const IDENTIFIER: &'static str = "SignalTable";
    const DESCRIPTION: &'static str = "A signal read from a table file: at each sample, the value of \
         the last row at or before the sample's time from the start (0 before the first row, and \
         without a table)";
    const PACKAGE: Package = super::PACKAGE;
    const EVENTS: &'static str = super::EVENTS;
    const DEFAULT_STOP_TIME: f64 = super::DEFAULT_STOP_TIME;
    type Vars = Vars;
    type ConfigError = ParameterError;

    fn declare(t: &mut TableBuilder) -> Vars {
        let ts = t.sample_period(1.0);
        let table = t.parameter(
            "table",
            String::new(),
            "Table file (CSV): a header 'time,...', then rows 'time,value', times in seconds from \
             the start, increasing; relative to the FMU's resources folder. Empty: y = 0",
        );
        let y = t.output(
            "y",
            "The value of the last row at or before this sample's time",
            &[],
        );
        Vars { ts, table, y }
    }

    fn layout_cell() -> &'static LayoutCell<Vars> {
        static CELL: LayoutCell<Vars> = LayoutCell::new();
        &CELL
    }

    fn configure(
        v: &Vars,
        values: &Values,
        environment: &Environment,
    ) -> Result<Self, ParameterError> {
        let name = values.text(v.table);
        let signal = if name.is_empty() {
            PiecewiseConstant::parse("time\n", "(none)")?
        } else {
            PiecewiseConstant::read(&environment.resolve(name))?
        };
        Ok(SignalTable {
            signal,
            ts: values.get(v.ts),
            sample: 0,
        })
    }

    fn evaluate(&mut self, v: &Vars, values: &mut Values) {
        let time = self.sample as f64 * self.ts;
        values.set(v.y, self.signal.value(time, TOLERANCE * self.ts));
    }

    fn step(&mut self, _: &Vars, _: &Values, _: &mut Events) {
        self.sample += 1;
    }
}

impl Persist for SignalTable {
    fn save(&self, e: &mut Encoder) {
        self.signal.save(e);
        e.i64(self.sample);
    }
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.signal.restore(d)?;
        self.sample = d.i64()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A relative table name is a file of the FMU's resources folder.
    #[test]
    fn a_table_is_read_from_the_resources_folder_and_sampled_at_ts() {
        let folder = std::env::temp_dir().join(format!("npc-table-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("r.csv"), "time,r\n0,0\n0.25,1\n1,2\n").unwrap();
        let layout = SignalTable::layout();
        let mut values = layout.table.start_values();
        values.set(layout.vars.table, "r.csv".to_string());
        values.set(layout.vars.ts, 0.25);
        let inside = Environment {
            resources: Some(folder.clone()),
        };
        let configured = SignalTable::configure(&layout.vars, &values, &inside);
        let elsewhere = SignalTable::configure(&layout.vars, &values, &Environment::default());
        std::fs::remove_dir_all(&folder).unwrap();
        let mut model = configured.unwrap();
        let mut signal = Vec::new();
        for _ in 0..6 {
            model.evaluate(&layout.vars, &mut values);
            signal.push(values.get(layout.vars.y));
            model.step(&layout.vars, &values, &mut Events::new(None));
        }
        assert_eq!(signal, [0.0, 1.0, 1.0, 1.0, 2.0, 2.0]);
        let error = elsewhere.expect_err("no r.csv in the working directory");
        assert!(error.to_string().contains("r.csv"), "{error}");
    }
}
