//! Closed-loop stability of networked predictive control (Section 3).
//!
//! - [`polynomials`]: the characteristic polynomials (29) (constant delays)
//!   and (34) (a tuple of forward delays) from a generator [`Design`].
//! - [`roots`]: the largest root modulus in O(n²), certified by the
//!   Schur-Cohn test.
//! - [`grid`]: the largest modulus over a grid of forward and backward
//!   delays (the paper's Fig. 5).
//! - [`switched`]: constrained switched linear systems: the delay tuples and
//!   companion matrices of eq. (35), spectral radii and lower bounds on the
//!   joint spectral radius along admissible switching sequences.
//! - [`exact`]: the exact switched state-space model of the implemented loop
//!   (plant, generator, compensator buffer) under a sequence of packet ages.
//! - [`markov`]: random packet delays as a Markov chain of ages: the exact
//!   moments of the loop and its mean-square stability radius.
//!
//! Nothing here knows FMI; the semi-definite certificates are computed by
//! the harness.
//!
//! [`Design`]: crate::generator::Design

pub mod exact;
pub mod grid;
pub mod markov;
pub mod polynomials;
pub mod roots;
mod shift_map;
pub mod switched;

pub use exact::{LoopModel, Mode};
pub use grid::{GridPoint, fixed_delay_grid};
pub use markov::{AgeChain, DelayDistribution, MarkovLoop, Moments};
pub use polynomials::DelayPolynomials;
pub use roots::{RootModulus, all_roots_within, count_roots_inside, largest_root_modulus};
pub use switched::{Cycle, SwitchedSystem};
