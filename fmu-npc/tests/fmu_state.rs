//! FMU states (canGetAndSetFMUstate, canSerializeFMUstate): a restored or
//! deserialized state continues exactly as the original run did.

mod common;

use common::{Channel, LoopConfig, NpcLoop, Unit};
use fmi_export::fmi2::Function;
use fmi_export::variables::{Causality, Kind};
use fmu_npc::models::{ArxPlant, MODELS, NpcGenerator};
use std::any::Any;

fn random_loop() -> NpcLoop {
    NpcLoop::new(&LoopConfig::example1(
        Channel::uniform(25, 3),
        Channel::uniform(25, 4),
    ))
}

fn reference(t: i64) -> f64 {
    if t >= 20 { 1.0 } else { 0.0 }
}

fn saved(npc: &mut NpcLoop) -> Vec<Box<dyn Any + Send>> {
    npc.units()
        .into_iter()
        .map(|u| u.fmu.get_state().unwrap())
        .collect()
}

#[test]
fn a_restored_state_continues_bit_identically_from_any_point() {
    // Points of the run, some before and some after the reference step.
    for at in [0usize, 3, 19, 20, 41, 77] {
        let mut npc = random_loop();
        npc.run(at, reference);
        let states = saved(&mut npc);
        let first = npc.run_from(at as i64, 80, reference);
        for (unit, state) in npc.units().into_iter().zip(&states) {
            unit.fmu.set_state(state.as_ref()).unwrap();
        }
        let again = npc.run_from(at as i64, 80, reference);
        assert_eq!(first.y, again.y, "restored at {at}");
        assert_eq!(first.u, again.u, "restored at {at}");
        assert_eq!(first.age, again.age, "restored at {at}");
        // The run did something: the reference step moved the output.
        assert!(first.y.iter().any(|&y| y > 0.5), "restored at {at}");
    }
}

/// In the decoupled timing (h = Ts/6, Jacobi-style) a state saves the
/// outputs a step late, the held ones and those taken at the instant too.
#[test]
fn a_restored_decoupled_state_continues_bit_identically() {
    for hold in [false, true] {
        let cfg = LoopConfig::example1(Channel::uniform(25, 3), Channel::uniform(25, 4))
            .decoupled(hold, 6);
        for at in [0usize, 19, 41] {
            let mut npc = NpcLoop::new(&cfg).jacobi();
            npc.run_at(0, at, 6, reference);
            let states = saved(&mut npc);
            let first = npc.run_at(at as i64, 60, 6, reference);
            for (unit, state) in npc.units().into_iter().zip(&states) {
                unit.fmu.set_state(state.as_ref()).unwrap();
            }
            let again = npc.run_at(at as i64, 60, 6, reference);
            assert_eq!(
                (&first.y, &first.u, &first.age),
                (&again.y, &again.u, &again.age)
            );
            assert!(
                first.y.iter().any(|&y| y > 0.1),
                "hold {hold}, restored at {at}"
            );
        }
    }
}

#[test]
fn a_deserialized_state_continues_bit_identically_in_a_fresh_loop() {
    let mut npc = random_loop();
    npc.run(60, reference);
    let states = saved(&mut npc);
    let bytes: Vec<Vec<u8>> = npc
        .units()
        .into_iter()
        .zip(&states)
        .map(|(u, s)| {
            u.fmu
                .serialize_state(Function::SerializeFMUstate, s.as_ref())
                .unwrap()
        })
        .collect();
    let first = npc.run_from(60, 80, reference);

    let mut fresh = random_loop();
    for (unit, b) in fresh.units().into_iter().zip(&bytes) {
        let state = unit.fmu.deserialize_state(b).unwrap();
        unit.fmu.set_state(state.as_ref()).unwrap();
    }
    let again = fresh.run_from(60, 80, reference);
    assert_eq!(first.y, again.y);
    assert_eq!(first.u, again.u);
}

#[test]
fn states_of_another_model_or_truncated_bytes_are_rejected() {
    let f = Function::SerializeFMUstate;
    let mut plant = Unit::new::<ArxPlant>("plant");
    plant.initialize();
    plant.start();
    let mut generator = Unit::new::<NpcGenerator>("gen");
    generator.initialize();
    generator.start();
    let plant_state = plant.fmu.get_state().unwrap();
    let bytes = plant.fmu.serialize_state(f, plant_state.as_ref()).unwrap();

    assert!(generator.fmu.set_state(plant_state.as_ref()).is_err());
    assert!(
        generator
            .messages
            .errors()
            .last()
            .unwrap()
            .contains("not made by a NpcGenerator")
    );
    // An error leaves the instance in the error state; a good state revives it.
    let own = {
        let mut g = Unit::new::<NpcGenerator>("gen2");
        g.initialize();
        g.start();
        g.fmu.get_state().unwrap()
    };
    generator.fmu.set_state(own.as_ref()).unwrap();
    generator.fmu.do_step(0.0, 1.0).unwrap();

    assert!(generator.fmu.deserialize_state(&bytes).is_err());
    assert!(
        generator
            .messages
            .errors()
            .last()
            .unwrap()
            .contains("another model")
    );
    for cut in [0, 7, bytes.len() / 2, bytes.len() - 1] {
        assert!(
            plant.fmu.deserialize_state(&bytes[..cut]).is_err(),
            "cut at {cut}"
        );
        plant.fmu.set_state(plant_state.as_ref()).unwrap();
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(plant.fmu.deserialize_state(&longer).is_err());
}

/// Steps `unit` over communication points `from..to` of step h with its
/// Real inputs driven by a signal of the point, and returns every Real
/// output at every point.
fn drive(unit: &mut Unit, h: f64, from: i32, to: i32) -> Vec<f64> {
    let table = unit.table.clone();
    let of = |causality| -> Vec<u32> {
        table
            .variables()
            .iter()
            .filter(|v| v.kind == Kind::Real && v.causality == causality)
            .map(|v| v.value_reference)
            .collect()
    };
    let (inputs, outputs) = (of(Causality::Input), of(Causality::Output));
    let mut seen = Vec::new();
    for n in from..to {
        let values: Vec<f64> = (0..inputs.len())
            .map(|i| (f64::from(n) * 0.7 + i as f64).sin())
            .collect();
        unit.fmu.set_real(&inputs, &values).unwrap();
        let mut out = vec![0.0; outputs.len()];
        unit.fmu.get_real(&outputs, &mut out).unwrap();
        seen.extend(out);
        unit.fmu.do_step(f64::from(n) * h, h).unwrap();
    }
    seen
}

/// The registry drives the loop: every model's serialized state, restored
/// in a fresh instance, continues bit-identically, taken at a sample (the
/// model's default step) and between samples (a quarter of it: point 7 is
/// three quarters into a sample of a sampled model).
#[test]
fn every_model_continues_bit_identically_from_a_deserialized_state() {
    for model in MODELS {
        for h in [1.0, 0.25].map(|f| f * (model.table)().default_step()) {
            let mut original = Unit::of(model, "original");
            original.initialize();
            original.start();
            drive(&mut original, h, 0, 7);
            let state = original.fmu.get_state().unwrap();
            let bytes = original
                .fmu
                .serialize_state(Function::SerializeFMUstate, state.as_ref())
                .unwrap();
            let first = drive(&mut original, h, 7, 15);

            let mut copy = Unit::of(model, "copy");
            let restored = copy.fmu.deserialize_state(&bytes).unwrap();
            copy.fmu.set_state(restored.as_ref()).unwrap();
            let again = drive(&mut copy, h, 7, 15);
            assert_eq!(first, again, "{} at h = {h}", model.identifier);
        }
    }
}

/// A decoupled compensator's state taken within a sample keeps the plant
/// output taken at the sample's instant: a fresh instance that deserializes
/// it measures the same.
#[test]
fn a_decoupled_state_within_a_sample_keeps_what_was_taken_at_its_instant() {
    use fmi_export::{Timing, Variant};
    let mut variant = Variant::with_timing(Timing::Decoupled);
    variant.steps_per_sample = Some(4);
    let entry = fmi_export::registry::by_identifier(MODELS, "NpcCompensator").unwrap();
    let started = || {
        let mut u = Unit::varied(entry, "comp", &variant);
        u.initialize();
        u.start();
        u
    };
    let h = 0.25;
    // y at each point: the instant of sample 1 is point 4, where y = 4.
    let run = |u: &mut Unit, from: usize, to: usize| -> Vec<f64> {
        (from..to)
            .map(|n| {
                u.set_real("y", n as f64);
                let seen = u.real("meas.y[0]");
                u.fmu.do_step(n as f64 * h, h).unwrap();
                seen
            })
            .collect()
    };
    let mut original = started();
    run(&mut original, 0, 6);
    let state = original.fmu.get_state().unwrap();
    let bytes = original
        .fmu
        .serialize_state(Function::SerializeFMUstate, state.as_ref())
        .unwrap();
    let first = run(&mut original, 6, 12);
    let mut fresh = started();
    let restored = fresh.fmu.deserialize_state(&bytes).unwrap();
    fresh.fmu.set_state(restored.as_ref()).unwrap();
    assert_eq!(run(&mut fresh, 6, 12), first);
    // Sample 1's measurement is y at point 4, shown from point 5 on; sample 2's
    // is y at point 8.
    assert_eq!(first, [4.0, 4.0, 4.0, 8.0, 8.0, 8.0]);
}
