//! Hostile packets and inputs: each has a documented behaviour (see
//! docs/robustness.md) and none corrupts the state. Packets that are ignored
//! must leave every later output exactly as in a run that never saw them.

mod common;

use common::{Channel, LoopConfig, NpcLoop, Unit, dc_motor};
use fmu_npc::models::{NetworkDelay, NpcCompensator, NpcGenerator};

/// A stream of packets: a new one (stamp t-1) every third sample, held in
/// between, as a network delivers them. Returns `(stamp, values)` per sample.
fn held_stream(samples: i64, width: usize) -> Vec<(i32, Vec<f64>)> {
    let mut current = (-1, vec![0.0; width]);
    (0..samples)
        .map(|t| {
            if t % 3 == 1 {
                let s = t - 1;
                current = (
                    s as i32,
                    (0..width)
                        .map(|i| (s * 7 + i as i64) as f64 * 0.01)
                        .collect(),
                );
            }
            current.clone()
        })
        .collect()
}

/// Hostile packets put in place of held (already seen) ones.
fn hostile_stream(clean: &[(i32, Vec<f64>)], width: usize) -> Vec<(i32, Vec<f64>)> {
    clean
        .iter()
        .enumerate()
        .map(|(t, packet)| {
            let t = t as i32;
            let fresh = t % 3 == 1;
            let junk = vec![1e6; width];
            match (fresh, t % 9) {
                (true, _) => packet.clone(),
                (false, 0) => (t + 5, junk),          // from the future
                (false, 2) => (-7, junk),             // negative, not the "none" code -1
                (false, 3) => (packet.0 - 20, junk),  // older than the newest seen
                (false, 5) => (packet.0, junk),       // a duplicate stamp with other values
                (false, 6) => (i32::MIN, junk),       // far below anything
                (false, _) => (-1, vec![0.0; width]), // nothing received this sample
            }
        })
        .collect()
}

fn drive_compensator(stream: &[(i32, Vec<f64>)]) -> Vec<(f64, i32, bool)> {
    let mut c = Unit::new::<NpcCompensator>("comp");
    c.initialize();
    c.set_integer("N", 4);
    c.start();
    let ctrl = c.vrs("ctrl.u", 33);
    stream
        .iter()
        .enumerate()
        .map(|(t, (stamp, values))| {
            c.set_integer("ctrl.stamp", *stamp);
            c.fmu.set_real(&ctrl, values).unwrap();
            let out = (c.real("u"), c.integer("age"), c.boolean("starved"));
            c.fmu.do_step(t as f64, 1.0).unwrap();
            out
        })
        .collect()
}

#[test]
fn the_compensator_ignores_impossible_stale_and_duplicate_packets() {
    let clean = held_stream(90, 33);
    let hostile = hostile_stream(&clean, 33);
    // "Nothing received" (-1) after a held packet is not the same input as
    // the held packet, but both leave the buffer as it is.
    assert_eq!(drive_compensator(&hostile), drive_compensator(&clean));
    assert!(
        drive_compensator(&clean)
            .iter()
            .skip(2)
            .all(|(_, _, starved)| !starved)
    );
}

fn drive_generator(stream: &[(i32, Vec<f64>)]) -> Vec<Vec<f64>> {
    let mut g = Unit::new::<NpcGenerator>("gen");
    g.initialize();
    let example = dc_motor();
    g.set_reals("A", &example.a);
    g.set_reals("B", &example.b);
    g.set_reals("C", &example.c);
    g.set_reals("D", &example.d);
    g.set_integer("N", 5);
    g.set_integer("feedbackDelay", 2);
    g.start();
    let meas = g.vrs("meas.y", 8);
    let ctrl = g.vrs("ctrl.u", 33);
    stream
        .iter()
        .enumerate()
        .map(|(t, (stamp, values))| {
            g.set_integer("meas.stamp", *stamp);
            g.fmu.set_real(&meas, values).unwrap();
            g.set_real("r", 1.0);
            let mut out = vec![0.0; 33];
            g.fmu.get_real(&ctrl, &mut out).unwrap();
            g.fmu.do_step(t as f64, 1.0).unwrap();
            out
        })
        .collect()
}

#[test]
fn the_generator_ignores_impossible_stale_and_duplicate_measurements() {
    let clean = held_stream(90, 8);
    let hostile = hostile_stream(&clean, 8);
    assert_eq!(drive_generator(&hostile), drive_generator(&clean));
}

#[test]
fn non_finite_inputs_are_refused_and_a_saved_state_resumes_the_run() {
    let clean = held_stream(40, 33);
    let expected = drive_compensator(&clean);
    let mut c = Unit::new::<NpcCompensator>("comp");
    c.initialize();
    c.set_integer("N", 4);
    c.start();
    let ctrl = c.vrs("ctrl.u", 33);
    let y = c.vr("y");
    let mut got = Vec::new();
    for (t, (stamp, values)) in clean.iter().enumerate() {
        let saved = c.fmu.get_state().unwrap();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(c.fmu.set_real(&[y], &[bad]).is_err());
            assert!(c.messages.errors().last().unwrap().contains("'y' = "));
            let mut poisoned = values.clone();
            poisoned[t % 5] = bad;
            assert!(c.fmu.set_real(&ctrl, &poisoned).is_err());
            // The refused value was not stored, and the state set back
            // makes the instance usable again.
            c.fmu.set_state(saved.as_ref()).unwrap();
        }
        c.set_integer("ctrl.stamp", *stamp);
        c.fmu.set_real(&ctrl, values).unwrap();
        got.push((c.real("u"), c.integer("age"), c.boolean("starved")));
        c.fmu.do_step(t as f64, 1.0).unwrap();
    }
    assert_eq!(got, expected);
}

fn write_trace(name: &str, text: &str) -> String {
    let path = std::env::temp_dir().join(format!("npc-trace-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn a_trace_with_a_garbage_line_is_an_error_naming_the_file_and_line() {
    let path = write_trace("garbage.txt", "1\n2 # ok\n\nfast\n3\n");
    let mut ch = Unit::new::<NetworkDelay>("fwd");
    ch.initialize();
    let vr = ch.vr("trace");
    ch.fmu.set_string(&[vr], &[&path]).unwrap();
    assert!(ch.fmu.exit_initialization_mode().is_err());
    let message = ch.messages.errors().pop().unwrap();
    assert!(
        message.contains(&format!("file {path}, line 4: neither a delay"))
            && !message.contains("fast"),
        "{message}"
    );
}

#[test]
fn bursts_of_drops_and_delays_beyond_n_starve_the_compensator_until_packets_return() {
    // Forward packets 0..59 arrive at once, 60..79 are lost, 80..89 are
    // delayed by 8 > N = 4 samples, then all arrive at once again.
    let mut entries: Vec<String> = Vec::new();
    entries.extend((0..60).map(|_| "0".to_string()));
    entries.extend((60..80).map(|_| "drop".to_string()));
    entries.extend((80..90).map(|_| "8".to_string()));
    entries.extend((90..400).map(|_| "0".to_string()));
    let trace = write_trace("burst.txt", &entries.join("\n"));
    let mut npc = NpcLoop::new(&LoopConfig {
        plant: dc_motor(),
        model: dc_motor(),
        horizon: 4,
        feedback_delay: 0,
        preview: 5,
        forward: Channel::constant(0),
        backward: Channel::constant(0),
        compensate: true,
        variant: fmi_export::Variant::default(),
    });
    let forward = npc.units()[4].vr("trace");
    {
        let [_, _, _, _, fwd] = npc.units();
        fwd.fmu.reset().unwrap();
        fwd.initialize();
        fwd.fmu.set_string(&[forward], &[&trace]).unwrap();
        fwd.start();
    }
    let trace = npc.run(200, |t| if t >= 10 { 1.0 } else { 0.0 });
    for t in 0..200usize {
        // The newest packet at t: t itself, then 59 through the loss, then
        // the delayed packets 80 and 81 at 88 and 89, then t again.
        let expected_age = match t {
            60..=87 => t as i32 - 59,
            88..=89 => 8,
            _ => 0,
        };
        assert_eq!(trace.age[t], expected_age, "t={t}");
        assert_eq!(trace.starved[t], expected_age > 4, "t={t}");
    }
    assert!(trace.starved[65] && trace.starved[85]);
    assert!(!trace.starved[95]);
    // The loop settles back on the reference once packets flow again.
    assert!((trace.y[199] - 1.0).abs() < 1e-2, "y = {}", trace.y[199]);
}
