//! The paper's two designs, Examples 1 and 2, for tests, benchmarks and
//! worked examples.

use super::{Design, ParameterError};

/// Example 1, the DC motor with a PID controller, with horizon N and
/// feedback delay f as given (checked as any design is).
pub fn try_dc_motor(horizon: i64, f: i64) -> Result<Design, ParameterError> {
    Design::new(
        &[1.0, -1.088, 0.2369],
        &[0.009201, 0.005709],
        1,
        &[1.0, -1.0],
        &[0.5, 0.1, 0.16],
        horizon,
        f,
    )
}

/// Example 1 for an admissible N and f.
///
/// # Panics
/// When N or f is outside the ranges [`Design::new`] accepts.
pub fn dc_motor(horizon: i64, f: i64) -> Design {
    try_dc_motor(horizon, f).expect("Example 1 is a valid design")
}

/// Example 2, the inverted pendulum, for an admissible N and f.
///
/// # Panics
/// When N or f is outside the ranges [`Design::new`] accepts.
pub fn pendulum(horizon: i64, f: i64) -> Design {
    Design::new(
        &[1.0, -2.099, 1.0],
        &[-0.005041, -0.005041],
        1,
        &[1.0, 0.0683, 0.2201],
        &[-5.6419, -4.1665, -2.8598],
        horizon,
        f,
    )
    .expect("Example 2 is a valid design")
}
