//! Drives the models in-process through the generic FMI layer (what the
//! exported functions call), and wires the paper's loop of eq. (27).
#![allow(dead_code)]

use fmi_abi::LogStatus;
use fmi_export::fmi2::Fmu;
use fmi_export::variables::Table;
use fmi_export::{Environment, Logger, Model, ModelEntry, Timing, Variant, registry};
use fmu_npc::models::{ArxPlant, MODELS, NetworkDelay, NpcCompensator, NpcGenerator};
use std::sync::{Arc, Mutex};

/// Collects every message an instance logs.
#[derive(Clone, Default)]
pub struct Messages(pub Arc<Mutex<Vec<(LogStatus, String, String)>>>);

impl Logger for Messages {
    fn log(&self, status: LogStatus, category: &str, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category.to_string(), message.to_string()));
    }
}

impl Messages {
    pub fn errors(&self) -> Vec<String> {
        self.0
            .lock()
            .unwrap()
            .iter()
            .filter(|(s, _, _)| matches!(s, LogStatus::Error | LogStatus::Fatal))
            .map(|(_, _, m)| m.clone())
            .collect()
    }
}

/// One instance with name-based access, for tests.
pub struct Unit {
    pub fmu: Box<dyn Fmu>,
    pub table: Table,
    pub messages: Messages,
}

impl Unit {
    pub fn new<M: Model>(name: &str) -> Self {
        let entry = registry::by_identifier(MODELS, M::IDENTIFIER)
            .unwrap_or_else(|| panic!("{} is not in the registry", M::IDENTIFIER));
        Self::of(entry, name)
    }

    /// An instance of the registry's model `entry`.
    pub fn of(entry: &ModelEntry, name: &str) -> Self {
        Self::varied(entry, name, &Variant::default())
    }

    /// An instance of `variant` of the registry's model `entry`.
    pub fn varied(entry: &ModelEntry, name: &str, variant: &Variant) -> Self {
        let messages = Messages::default();
        Unit {
            fmu: (entry.instantiate_fmi2)(
                name,
                Box::new(messages.clone()),
                false,
                Environment::default(),
                variant,
            )
            .expect("the variant fits the model"),
            table: (entry.table)(),
            messages,
        }
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.table
            .by_name(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }

    pub fn vrs(&self, prefix: &str, len: usize) -> Vec<u32> {
        (0..len)
            .map(|i| self.vr(&format!("{prefix}[{i}]")))
            .collect()
    }

    pub fn set_real(&mut self, name: &str, v: f64) {
        let vr = self.vr(name);
        self.fmu.set_real(&[vr], &[v]).expect(name);
    }

    pub fn set_reals(&mut self, prefix: &str, v: &[f64]) {
        let vrs = self.vrs(prefix, v.len());
        self.fmu.set_real(&vrs, v).expect(prefix);
    }

    pub fn set_integer(&mut self, name: &str, v: i32) {
        let vr = self.vr(name);
        self.fmu.set_integer(&[vr], &[v]).expect(name);
    }

    pub fn real(&mut self, name: &str) -> f64 {
        let vr = self.vr(name);
        let mut out = [0.0];
        self.fmu.get_real(&[vr], &mut out).expect(name);
        out[0]
    }

    pub fn integer(&mut self, name: &str) -> i32 {
        let vr = self.vr(name);
        let mut out = [0];
        self.fmu.get_integer(&[vr], &mut out).expect(name);
        out[0]
    }

    pub fn boolean(&mut self, name: &str) -> bool {
        let vr = self.vr(name);
        let mut out = [0];
        self.fmu.get_boolean(&[vr], &mut out).expect(name);
        out[0] != 0
    }

    pub fn initialize(&mut self) {
        self.fmu.setup_experiment(0.0, None).unwrap();
        self.fmu.enter_initialization_mode().unwrap();
    }

    pub fn start(&mut self) {
        self.fmu
            .exit_initialization_mode()
            .unwrap_or_else(|e| panic!("{e:?}: {:?}", self.messages.errors()));
    }
}

/// A plant model and the nominal controller designed for it.
#[derive(Clone, Debug)]
pub struct Example {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub delay: i32,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub y0: Vec<f64>,
}

/// Example 1: the DC motor (36) with the PID controller (37).
pub fn dc_motor() -> Example {
    Example {
        a: vec![1.0, -1.088, 0.2369],
        b: vec![0.009201, 0.005709],
        delay: 1,
        c: vec![1.0, -1.0],
        d: vec![0.5, 0.1, 0.16],
        y0: vec![0.0],
    }
}

/// Example 2: the unstable pendulum (37) with controller (38), y(0) = 0.1.
pub fn pendulum() -> Example {
    Example {
        a: vec![1.0, -2.099, 1.0],
        b: vec![-0.005041, -0.005041],
        delay: 1,
        c: vec![1.0, 0.0683, 0.2201],
        d: vec![-5.6419, -4.1665, -2.8598],
        y0: vec![0.1, 0.0],
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Channel {
    pub min: i32,
    pub max: i32,
    pub seed: i32,
}

impl Channel {
    /// Delays uniform on 0..=max samples, drawn from `seed`.
    pub fn uniform(max: i32, seed: i32) -> Self {
        Channel { min: 0, max, seed }
    }

    pub fn constant(k: i32) -> Self {
        Channel {
            min: k,
            max: k,
            seed: 0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct LoopConfig {
    pub plant: Example,
    pub model: Example,
    pub horizon: i32,
    pub feedback_delay: i32,
    pub preview: i32,
    pub forward: Channel,
    pub backward: Channel,
    /// The compensator's `compensate`: false is plain networked control.
    pub compensate: bool,
    /// The variant of all five FMUs (its timing; in the decoupled timing
    /// the compensator's hold).
    pub variant: Variant,
}

impl LoopConfig {
    /// The decoupled twin of this same-sample design (fmu_npc::timing) for
    /// `steps` communication steps per sample and the compensator holding
    /// its control or not: horizon, backward delay and preview shifted by
    /// the samples the timing adds.
    pub fn decoupled(&self, hold: bool, steps: u32) -> Self {
        let settling = fmu_npc::timing::settling_steps(hold);
        let added = fmu_npc::timing::added_samples(hold, steps, settling).expect("a settling step");
        let value = |p: &str| match p {
            "N" => self.horizon,
            "feedbackDelay" => self.feedback_delay,
            "preview" => self.preview,
            _ => unreachable!("{p}"),
        };
        let mut variant = Variant::with_timing(Timing::Decoupled);
        variant.hold = hold;
        variant.steps_per_sample = (steps > 1).then_some(steps);
        let mut shifted = LoopConfig {
            variant,
            ..self.clone()
        };
        for (p, new) in
            fmu_npc::timing::decoupled_design(NpcGenerator::IDENTIFIER, added, value).unwrap()
        {
            match p {
                "N" => shifted.horizon = new,
                "feedbackDelay" => shifted.feedback_delay = new,
                "preview" => shifted.preview = new,
                _ => unreachable!("{p}"),
            }
        }
        let compensator =
            fmu_npc::timing::decoupled_design(NpcCompensator::IDENTIFIER, added, value).unwrap();
        assert!(compensator.iter().all(|&(_, n)| n == shifted.horizon));
        shifted
    }

    /// Example 1 (DC motor, PID) with an exact model, N = 25 and the
    /// generator designed for a feedback delay of 25 samples.
    pub fn example1(forward: Channel, backward: Channel) -> Self {
        LoopConfig {
            plant: dc_motor(),
            model: dc_motor(),
            horizon: 25,
            feedback_delay: 25,
            preview: 26,
            forward,
            backward,
            compensate: true,
            variant: Variant::default(),
        }
    }
}

/// What the loop produced at each sample.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub age: Vec<i32>,
    pub starved: Vec<bool>,
}

/// The five instances of the paper's loop, wired as in eq. (27).
pub struct NpcLoop {
    generator: Unit,
    compensator: Unit,
    forward: Unit,
    backward: Unit,
    plant: Unit,
    /// Every output read before any input is set, as a Jacobi master does
    /// (else in dependency order).
    jacobi: bool,
    /// Whether the FMUs are in the decoupled timing.
    decoupled: bool,
}

fn configure_network(u: &mut Unit, c: Channel) {
    u.initialize();
    u.set_integer("delayMin", c.min);
    u.set_integer("delayMax", c.max);
    u.set_integer("seed", c.seed);
    u.start();
}

impl Unit {
    /// An instance of `variant` of model `M`.
    pub fn of_variant<M: Model>(name: &str, variant: &Variant) -> Self {
        let entry = registry::by_identifier(MODELS, M::IDENTIFIER).unwrap();
        Self::varied(entry, name, variant)
    }
}

impl NpcLoop {
    pub fn new(cfg: &LoopConfig) -> Self {
        let variant = &cfg.variant;
        let mut plant = Unit::of_variant::<ArxPlant>("plant", variant);
        plant.initialize();
        plant.set_reals("A", &cfg.plant.a);
        plant.set_reals("B", &cfg.plant.b);
        plant.set_integer("delay", cfg.plant.delay);
        plant.set_reals("y0", &cfg.plant.y0);
        plant.start();

        let mut generator = Unit::of_variant::<NpcGenerator>("gen", variant);
        generator.initialize();
        generator.set_reals("A", &cfg.model.a);
        generator.set_reals("B", &cfg.model.b);
        generator.set_integer("delay", cfg.model.delay);
        generator.set_reals("C", &cfg.model.c);
        generator.set_reals("D", &cfg.model.d);
        generator.set_integer("N", cfg.horizon);
        generator.set_integer("feedbackDelay", cfg.feedback_delay);
        generator.set_integer("preview", cfg.preview);
        generator.start();

        // The decoupled timing's first step takes the inputs' start values:
        // the compensator's is the plant's initial output, as harness bundle
        // makes it.
        let mut comp_variant = variant.clone();
        comp_variant.set_start("y", &fmi_export::variables::Start::Real(cfg.plant.y0[0]));
        let mut compensator = Unit::of_variant::<NpcCompensator>("comp", &comp_variant);
        compensator.initialize();
        compensator.set_integer("N", cfg.horizon);
        if !cfg.compensate {
            let vr = compensator.vr("compensate");
            compensator
                .fmu
                .set_boolean(&[vr], &[0])
                .expect("compensate");
        }
        compensator.start();

        let mut forward = Unit::of_variant::<NetworkDelay>("fwd", variant);
        configure_network(&mut forward, cfg.forward);
        let mut backward = Unit::of_variant::<NetworkDelay>("bwd", variant);
        configure_network(&mut backward, cfg.backward);
        NpcLoop {
            generator,
            compensator,
            forward,
            backward,
            plant,
            jacobi: false,
            decoupled: variant.timing == Timing::Decoupled,
        }
    }

    /// The loop driven as a Jacobi master drives it.
    pub fn jacobi(self) -> Self {
        NpcLoop {
            jacobi: true,
            ..self
        }
    }

    /// The five instances, in the order plant, compensator, backward
    /// channel, generator, forward channel.
    pub fn units(&mut self) -> [&mut Unit; 5] {
        [
            &mut self.plant,
            &mut self.compensator,
            &mut self.backward,
            &mut self.generator,
            &mut self.forward,
        ]
    }

    /// Runs `steps` samples from sample `first` with `reference_input(t)` on
    /// the generator's `r`, one fmi2DoStep of Ts = 1 per sample.
    pub fn run_from(
        &mut self,
        first: i64,
        steps: usize,
        reference_input: impl Fn(i64) -> f64,
    ) -> Trace {
        self.run_at(first, steps, 1, reference_input)
    }

    /// As [`Self::run_from`], with `k` communication steps of Ts/k per
    /// sample: the values are exchanged at every point, as a master does,
    /// and the trace holds those of the sample points.
    pub fn run_at(
        &mut self,
        first: i64,
        steps: usize,
        k: u32,
        reference_input: impl Fn(i64) -> f64,
    ) -> Trace {
        let meas_y = self.compensator.vrs("meas.y", 8);
        let bwd_in = self.backward.vrs("in.x", 8);
        let bwd_out = self.backward.vrs("out.x", 8);
        let gen_meas = self.generator.vrs("meas.y", 8);
        let ctrl_u = self.generator.vrs("ctrl.u", 33);
        let fwd_in = self.forward.vrs("in.x", 33);
        let fwd_out = self.forward.vrs("out.x", 33);
        let comp_ctrl = self.compensator.vrs("ctrl.u", 33);
        let mut trace = Trace::default();
        let mut buf8 = [0.0; 8];
        let mut buf33 = [0.0; 33];
        let h = 1.0 / f64::from(k);
        // A sample's values: at its first point, or in the decoupled timing
        // (where they settle over the sample) at its last.
        let recorded = if self.decoupled { k - 1 } else { 0 };
        for t in first..first + steps as i64 {
            for j in 0..k {
                let (y, u);
                if self.jacobi {
                    // Every output first, from the values of the last step.
                    y = self.plant.real("y");
                    let meas_stamp = self.compensator.integer("meas.stamp");
                    self.compensator.fmu.get_real(&meas_y, &mut buf8).unwrap();
                    let meas = buf8;
                    let bwd_stamp = self.backward.integer("out.stamp");
                    self.backward.fmu.get_real(&bwd_out, &mut buf8).unwrap();
                    let ctrl_stamp = self.generator.integer("ctrl.stamp");
                    self.generator.fmu.get_real(&ctrl_u, &mut buf33).unwrap();
                    let ctrl = buf33;
                    let fwd_stamp = self.forward.integer("out.stamp");
                    self.forward.fmu.get_real(&fwd_out, &mut buf33).unwrap();
                    u = self.compensator.real("u");
                    if j == recorded {
                        trace.age.push(self.compensator.integer("age"));
                        trace.starved.push(self.compensator.boolean("starved"));
                    }
                    self.compensator.set_real("y", y);
                    self.backward.set_integer("in.stamp", meas_stamp);
                    self.backward.fmu.set_real(&bwd_in, &meas).unwrap();
                    self.generator.set_integer("meas.stamp", bwd_stamp);
                    self.generator.fmu.set_real(&gen_meas, &buf8).unwrap();
                    self.generator.set_real("r", reference_input(t));
                    self.forward.set_integer("in.stamp", ctrl_stamp);
                    self.forward.fmu.set_real(&fwd_in, &ctrl).unwrap();
                    self.compensator.set_integer("ctrl.stamp", fwd_stamp);
                    self.compensator.fmu.set_real(&comp_ctrl, &buf33).unwrap();
                } else {
                    y = self.plant.real("y");
                    self.compensator.set_real("y", y);
                    let stamp = self.compensator.integer("meas.stamp");
                    self.compensator.fmu.get_real(&meas_y, &mut buf8).unwrap();
                    self.backward.set_integer("in.stamp", stamp);
                    self.backward.fmu.set_real(&bwd_in, &buf8).unwrap();
                    let stamp = self.backward.integer("out.stamp");
                    self.backward.fmu.get_real(&bwd_out, &mut buf8).unwrap();
                    self.generator.set_integer("meas.stamp", stamp);
                    self.generator.fmu.set_real(&gen_meas, &buf8).unwrap();
                    self.generator.set_real("r", reference_input(t));
                    let stamp = self.generator.integer("ctrl.stamp");
                    self.generator.fmu.get_real(&ctrl_u, &mut buf33).unwrap();
                    self.forward.set_integer("in.stamp", stamp);
                    self.forward.fmu.set_real(&fwd_in, &buf33).unwrap();
                    let stamp = self.forward.integer("out.stamp");
                    self.forward.fmu.get_real(&fwd_out, &mut buf33).unwrap();
                    self.compensator.set_integer("ctrl.stamp", stamp);
                    self.compensator.fmu.set_real(&comp_ctrl, &buf33).unwrap();
                    u = self.compensator.real("u");
                    if j == recorded {
                        trace.age.push(self.compensator.integer("age"));
                        trace.starved.push(self.compensator.boolean("starved"));
                    }
                }
                if j == recorded {
                    trace.y.push(y);
                    trace.u.push(u);
                }
                self.plant.set_real("u", u);
                let time = t as f64 + f64::from(j) * h;
                for unit in self.units() {
                    unit.fmu.do_step(time, h).unwrap();
                }
            }
        }
        trace
    }

    /// Runs `steps` samples from sample 0.
    pub fn run(&mut self, steps: usize, reference_input: impl Fn(i64) -> f64) -> Trace {
        self.run_from(0, steps, reference_input)
    }
}

impl NpcLoop {
    /// The loop of `cfg` with the forward channel's delays read from the
    /// trace file `path` (NetworkDelay's `trace`: entry `s mod L` for stamp s).
    pub fn with_forward_trace(cfg: &LoopConfig, path: &str) -> Self {
        let mut l = NpcLoop::new(cfg);
        let mut forward = Unit::new::<NetworkDelay>("fwd");
        forward.initialize();
        let vr = forward.vr("trace");
        forward
            .fmu
            .set_string(&[vr], &[path])
            .expect("NetworkDelay takes a trace file");
        forward.start();
        l.forward = forward;
        l
    }
}

/// The pendulum loop of Example 2 with an exact model: horizon N, the
/// generator's f, and the two channels.
pub fn pendulum_loop(
    horizon: i32,
    feedback_delay: i32,
    forward: Channel,
    backward: Channel,
) -> LoopConfig {
    LoopConfig {
        plant: pendulum(),
        model: pendulum(),
        horizon,
        feedback_delay,
        preview: 1 + horizon,
        forward,
        backward,
        compensate: true,
        variant: Variant::default(),
    }
}
