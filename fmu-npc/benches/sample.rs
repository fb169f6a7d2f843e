//! One sample through the exported FMI functions: set the inputs, read the
//! outputs, fmi2DoStep. Also the two formulations of eq. (21) side by side.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fmi_export::Model;
use fmi_export::fmi2::description::guid;
use fmu_npc::generator::rollout::{Histories, rollout};
use fmu_npc::generator::{ClosedForm, Design};
use fmu_npc::models::{NpcCompensator, NpcGenerator};
use std::hint::black_box;

/// The calls through the C ABI, exactly as a host makes them.
#[allow(unsafe_code)]
mod ffi {
    use fmi_abi::fmi2::*;
    use fmu_npc::ffi::*;
    use std::ffi::CString;

    pub struct Instance(fmi2Component);

    impl Instance {
        pub fn new(guid: &str) -> Self {
            let name = CString::new("bench").unwrap();
            let guid = CString::new(guid).unwrap();
            let callbacks = fmi2CallbackFunctions {
                logger: None,
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            };
            // SAFETY: valid NUL-terminated strings and callback struct for the call.
            let c = unsafe {
                fmi2Instantiate(
                    name.as_ptr(),
                    1,
                    guid.as_ptr(),
                    std::ptr::null(),
                    &callbacks,
                    0,
                    0,
                )
            };
            assert!(!c.is_null());
            Instance(c)
        }

        pub fn check(status: fmi2Status) {
            assert_eq!(status, 0, "FMI call failed");
        }

        pub fn start(&self) {
            // SAFETY: a live instance from fmi2Instantiate.
            unsafe {
                Self::check(fmi2SetupExperiment(self.0, 0, 0.0, 0.0, 0, 0.0));
                Self::check(fmi2EnterInitializationMode(self.0));
            }
        }

        pub fn finish_initialization(&self) {
            // SAFETY: a live instance in initialization mode.
            unsafe { Self::check(fmi2ExitInitializationMode(self.0)) }
        }

        pub fn set_real(&self, vr: &[u32], v: &[f64]) {
            // SAFETY: both slices have vr.len() elements.
            unsafe { Self::check(fmi2SetReal(self.0, vr.as_ptr(), vr.len(), v.as_ptr())) }
        }

        pub fn set_integer(&self, vr: &[u32], v: &[i32]) {
            // SAFETY: both slices have vr.len() elements.
            unsafe { Self::check(fmi2SetInteger(self.0, vr.as_ptr(), vr.len(), v.as_ptr())) }
        }

        pub fn get_real(&self, vr: &[u32], v: &mut [f64]) {
            // SAFETY: both slices have vr.len() elements.
            unsafe { Self::check(fmi2GetReal(self.0, vr.as_ptr(), vr.len(), v.as_mut_ptr())) }
        }

        pub fn get_integer(&self, vr: &[u32], v: &mut [i32]) {
            // SAFETY: both slices have vr.len() elements.
            unsafe {
                Self::check(fmi2GetInteger(
                    self.0,
                    vr.as_ptr(),
                    vr.len(),
                    v.as_mut_ptr(),
                ))
            }
        }

        pub fn get_boolean(&self, vr: &[u32], v: &mut [i32]) {
            // SAFETY: both slices have vr.len() elements.
            unsafe {
                Self::check(fmi2GetBoolean(
                    self.0,
                    vr.as_ptr(),
                    vr.len(),
                    v.as_mut_ptr(),
                ))
            }
        }

        pub fn step(&self, time: f64) {
            // SAFETY: a live instance after initialization.
            unsafe { Self::check(fmi2DoStep(self.0, time, 1.0, 1)) }
        }
    }

    impl Drop for Instance {
        fn drop(&mut self) {
            // SAFETY: the instance is live and not used afterwards.
            unsafe { fmi2FreeInstance(self.0) }
        }
    }
}

fn vr<M: Model>(name: &str) -> u32 {
    M::layout().table.by_name(name).unwrap().value_reference
}

fn vrs<M: Model>(prefix: &str, len: usize) -> Vec<u32> {
    (0..len)
        .map(|i| vr::<M>(&format!("{prefix}[{i}]")))
        .collect()
}

const A: [f64; 3] = [1.0, -1.088, 0.2369];
const B: [f64; 2] = [0.009201, 0.005709];
const C: [f64; 2] = [1.0, -1.0];
const D: [f64; 3] = [0.5, 0.1, 0.16];

fn generator(horizon: i32, f: i32) -> ffi::Instance {
    type G = NpcGenerator;
    let g = ffi::Instance::new(guid::<G>());
    g.start();
    g.set_real(&vrs::<G>("A", 3), &A);
    g.set_real(&vrs::<G>("B", 2), &B);
    g.set_real(&vrs::<G>("C", 2), &C);
    g.set_real(&vrs::<G>("D", 3), &D);
    g.set_integer(
        &[vr::<G>("N"), vr::<G>("feedbackDelay"), vr::<G>("preview")],
        &[horizon, f, 1 + horizon],
    );
    g.finish_initialization();
    g
}

fn bench_generator(c: &mut Criterion) {
    type G = NpcGenerator;
    let mut group = c.benchmark_group("generator_sample");
    for (horizon, f) in [(25, 25), (32, 200)] {
        let g = generator(horizon, f);
        let mut inputs_vr = vrs::<G>("meas.y", 8);
        inputs_vr.push(vr::<G>("r"));
        let stamp_vr = [vr::<G>("meas.stamp")];
        let out_stamp_vr = [vr::<G>("ctrl.stamp")];
        let ctrl_vr = vrs::<G>("ctrl.u", 33);
        let mut t = 0i64;
        let mut controls = [0.0; 33];
        let mut stamp = [0];
        group.bench_function(BenchmarkId::new("N_f", format!("{horizon}_{f}")), |bench| {
            bench.iter(|| {
                let y = (t as f64 * 0.01).sin();
                let inputs = [y, y, y, y, y, y, y, y, 1.0];
                g.set_integer(&stamp_vr, &[(t - i64::from(f)).max(-1) as i32]);
                g.set_real(&inputs_vr, &inputs);
                g.get_integer(&out_stamp_vr, &mut stamp);
                g.get_real(&ctrl_vr, &mut controls);
                g.step(t as f64);
                t += 1;
                black_box(&controls);
            })
        });
    }
    group.finish();
}

fn bench_compensator(c: &mut Criterion) {
    type K = NpcCompensator;
    let k = ffi::Instance::new(guid::<K>());
    k.start();
    k.finish_initialization();
    let mut inputs_vr = vrs::<K>("ctrl.u", 33);
    inputs_vr.push(vr::<K>("y"));
    let stamp_vr = [vr::<K>("ctrl.stamp")];
    let u_vr = [vr::<K>("u")];
    let int_out = [vr::<K>("age"), vr::<K>("meas.stamp")];
    let starved_vr = [vr::<K>("starved")];
    let meas_vr = vrs::<K>("meas.y", 8);
    let mut t = 0i64;
    let mut inputs = [0.5; 34];
    let (mut u, mut ints, mut starved, mut meas) = ([0.0], [0; 2], [0], [0.0; 8]);
    c.bench_function("compensator_sample", |bench| {
        bench.iter(|| {
            inputs[33] = (t as f64 * 0.01).sin();
            k.set_integer(&stamp_vr, &[(t - 3).max(-1) as i32]);
            k.set_real(&inputs_vr, &inputs);
            k.get_real(&u_vr, &mut u);
            k.get_integer(&int_out, &mut ints);
            k.get_boolean(&starved_vr, &mut starved);
            k.get_real(&meas_vr, &mut meas);
            k.step(t as f64);
            t += 1;
            black_box((&u, &ints, &starved, &meas));
        })
    });
}

/// Eq. (21) as the runtime evaluates it, against the direct rollout oracle.
fn bench_formulations(c: &mut Criterion) {
    let design = Design::new(&A, &B, 1, &C, &D, 25, 25).unwrap();
    let form = ClosedForm::new(&design);
    let window: Vec<f64> = (0..form.padded_window_len())
        .map(|k| (k as f64 * 0.37).sin())
        .collect();
    let mut out = vec![0.0; form.rows()];
    let mut group = c.benchmark_group("eq21_N25_f25");
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            form.apply(black_box(&window), &mut out);
            black_box(&out);
        })
    });
    let signal = |tau: i64| (tau as f64 * 0.37).sin();
    let h = Histories {
        output: &signal,
        control: &signal,
        reference: &signal,
    };
    group.bench_function("rollout", |b| {
        b.iter(|| black_box(rollout(&design, 100, &h)))
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_generator,
    bench_compensator,
    bench_formulations
);
criterion_main!(benches);
