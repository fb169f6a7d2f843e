//! ContinuousPlant through the generic FMI layer: exact responses at any
//! steps, and every bad coefficient or state reported through the logger by
//! the function, the value and the rule.

mod common;

use common::Unit;
use fmi_export::fmi2::StatusKind;
use fmu_npc::models::ContinuousPlant;

/// An initialized plant `num(s) / den(s)`, or the error messages of
/// fmi2ExitInitializationMode.
fn plant(num: &[f64], den: &[f64]) -> Result<Unit, Vec<String>> {
    let mut unit = Unit::new::<ContinuousPlant>("plant");
    unit.initialize();
    let mut all = |name: &str, values: &[f64]| {
        let mut padded = values.to_vec();
        padded.resize(9, 0.0);
        unit.set_reals(name, &padded);
    };
    all("num", num);
    all("den", den);
    match unit.fmu.exit_initialization_mode() {
        Ok(_) => Ok(unit),
        Err(_) => Err(unit.messages.errors()),
    }
}

#[test]
fn uneven_steps_follow_the_step_response_of_a_lag() {
    // 2 / (s + 2) from rest under u = 1: y = 1 - e^(-2 t).
    let mut p = plant(&[2.0], &[2.0, 1.0]).unwrap();
    p.set_real("u", 1.0);
    let mut time: f64 = 0.0;
    for h in [0.01, 0.3, 0.07, 1.1, 0.005, 0.6] {
        let y = p.real("y");
        assert!(
            (y - (1.0 - (-2.0 * time).exp())).abs() < 1e-14,
            "{y} at {time}"
        );
        p.fmu.do_step(time, h).unwrap();
        time += h;
    }
    let reached = p.fmu.real_status(StatusKind::LastSuccessfulTime).unwrap();
    assert_eq!(reached, time);
}

#[test]
fn the_output_does_not_follow_the_input_of_the_same_instant() {
    let mut p = plant(&[1.0, 0.5], &[3.0, 2.0, 1.0]).unwrap();
    p.set_real("u", 1.0);
    p.fmu.do_step(0.0, 0.4).unwrap();
    let y = p.real("y");
    assert!(y > 0.0);
    for u in [-5.0, 0.0, 1e6] {
        p.set_real("u", u);
        assert_eq!(p.real("y"), y, "u = {u}");
    }
}

#[test]
fn bad_coefficients_are_refused_at_exit_initialization_naming_them_and_the_rule() {
    let cases: [(&[f64], &[f64], &str); 4] = [
        (
            &[1.0, 0.0, 2.0],
            &[1.0, 1.0],
            "fmi2ExitInitializationMode: parameter num[2] is 2: G(s) must be proper, but num has \
             degree 2 above the order 1",
        ),
        (
            &[1.0],
            &[],
            "fmi2ExitInitializationMode: parameter den is all zero: the denominator needs a \
             nonzero coefficient",
        ),
        (
            &[3.0, 1.0],
            &[1.0, 1.0],
            "fmi2ExitInitializationMode: parameter num[1] is 1: G(s) must be strictly proper \
             (num of degree below the order 1 of den)",
        ),
        (
            &[2.0],
            &[4.0],
            "fmi2ExitInitializationMode: parameter num[0] is 2: G(s) must be strictly proper",
        ),
    ];
    for (num, den, expected) in cases {
        let errors = plant(num, den).err().expect("refused");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(
            errors[0].starts_with(expected),
            "{num:?}/{den:?}: {errors:?}"
        );
    }
    // (The value is written out in full: 1e-300 is 0.000...0001.)
    let errors = plant(&[1e300], &[1.0, 1e-300]).err().expect("refused");
    assert!(
        errors[0].starts_with("fmi2ExitInitializationMode: parameter den[1] is 0.0000")
            && errors[0]
                .ends_with("1: dividing the coefficients by it (the leading one) overflows"),
        "{errors:?}"
    );
    // The zero plant is strictly proper.
    let mut zero = plant(&[], &[5.0]).unwrap();
    zero.fmu.do_step(0.0, 1.0).unwrap();
    assert_eq!(zero.real("y"), 0.0);
}

#[test]
fn a_non_finite_coefficient_is_refused_when_it_is_set() {
    let mut unit = Unit::new::<ContinuousPlant>("plant");
    unit.initialize();
    let vr = unit.vr("den[1]");
    assert!(unit.fmu.set_real(&[vr], &[f64::NAN]).is_err());
    assert_eq!(
        unit.messages.errors(),
        ["fmi2SetReal: 'den[1]' = NaN: values must be finite; the value was not set"]
    );
}

#[test]
fn a_state_beyond_the_bound_stops_the_step_that_would_reach_it() {
    // 1 / (s - 1) from rest under u = 1: x = e^t - 1 passes 1e100 between
    // t = 230 and 231.
    let mut p = plant(&[1.0], &[-1.0, 1.0]).unwrap();
    p.set_real("u", 1.0);
    let mut time = 0.0;
    let failed_at = loop {
        if p.fmu.do_step(time, 1.0).is_err() {
            break time;
        }
        time += 1.0;
        assert!(time < 1000.0, "never left the bound");
    };
    assert_eq!(failed_at, 230.0);
    let errors = p.messages.errors();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].starts_with("fmi2DoStep: x[0] = 2."), "{errors:?}");
    assert!(
        errors[0].contains("at t = 231 exceeds the bound 1e100 on the state and output"),
        "{errors:?}"
    );
    // The refused step changed nothing: y is still e^230 - 1.
    let y = p.real("y");
    assert!((y / (230f64.exp() - 1.0) - 1.0).abs() < 1e-12, "{y}");
}
