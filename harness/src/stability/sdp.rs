//! Quadratic Lyapunov certificates for a constrained switched system
//! `x(t+1) = M_σ(t) x(t)`, found by semi-definite programming (Clarabel).
//!
//! For a rate γ the LMIs are, with `P ⪰ I`:
//! - common quadratic: `M_σ^T P M_σ ⪯ γ² P` for every mode σ (valid for any
//!   switching, so a fortiori for the admissible ones);
//! - graph-dependent: one `P_σ ⪰ I` per mode and, for every admissible
//!   transition σ → σ', `M_σ^T P_σ' M_σ ⪯ γ² P_σ`, so that
//!   `V(t) = x(t)^T P_σ(t) x(t)` shrinks by γ² each sample along every
//!   admissible sequence.
//!
//! A feasible γ bounds the constrained joint spectral radius from above;
//! γ < 1 certifies stability for every admissible switching sequence. The
//! objective Σ trace P_σ keeps the problem bounded. A solution is accepted
//! only after the LMIs are checked again on the returned matrices: with
//! `λ` the most negative eigenvalue of `γ² P_σ - M^T P_σ' M` and `P_σ ⪰ μ I`,
//! the rate `sqrt(γ² + max(0, -λ) / μ)` is proven, and that is what is
//! reported.

#[cfg(feature = "sdp")]
use clarabel::algebra::CscMatrix;
#[cfg(feature = "sdp")]
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use fmu_npc::stability::SwitchedSystem;
#[cfg(feature = "sdp")]
use nalgebra::DMatrix;
#[cfg(feature = "sdp")]
use std::collections::BTreeMap;

/// Which Lyapunov function is searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lyapunov {
    /// One P for all modes, any switching.
    Common,
    /// One P per mode, decreasing along the admissible transitions.
    Graph,
}

/// The outcome at one rate γ.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Feasible: the proven rate (at least γ).
    Certified(f64),
    /// The solver proved the LMIs infeasible at γ.
    Infeasible,
    /// No decision (iteration limit, numerical trouble, or a solution that
    /// fails the check).
    Unknown(String),
}

/// The smallest rate found by bisection, and the number of SDPs solved.
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    pub rate: Option<f64>,
    pub solves: usize,
    /// Why no bound was found, when none was.
    pub note: Option<String>,
}

fn triangle(n: usize) -> usize {
    n * (n + 1) / 2
}

#[cfg(feature = "sdp")]
/// Index of entry (i, j), i <= j, in Clarabel's svec order (upper
/// triangle by columns).
fn svec_index(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    j * (j + 1) / 2 + i
}

/// The dimension of the SDP's KKT system: the entries of the P blocks and
/// of the cones. Each cone's scaling block is dense, so Clarabel's sparse
/// LDL factorisation costs about (this)³ / 3 flops per iteration: 1 200
/// takes about 0.3 s with the reference BLAS, 1 500 (Example 1 at K = 1,
/// quotient dimension 27) about 0.7 s, and some 25 iterations per SDP.
pub fn kkt_dimension(system: &SwitchedSystem, kind: Lyapunov) -> usize {
    let t = triangle(system.dim());
    let (blocks, cones) = match kind {
        Lyapunov::Common => (1, system.modes().len() + 1),
        Lyapunov::Graph => (system.modes().len(), system.modes().len() + system.edges()),
    };
    (blocks + cones) * t
}

/// Solves the LMIs at rate `gamma`.
#[cfg(feature = "sdp")]
pub fn certify(system: &SwitchedSystem, kind: Lyapunov, gamma: f64) -> Outcome {
    let n = system.dim();
    let t = triangle(n);
    let modes = system.modes();
    let blocks = match kind {
        Lyapunov::Common => 1,
        Lyapunov::Graph => modes.len(),
    };
    let var = |block: usize, i: usize, j: usize| block * t + svec_index(i, j);
    let sqrt2 = std::f64::consts::SQRT_2;
    // Nonzeros of each column of each mode: (row, value).
    let columns: Vec<Vec<Vec<(usize, f64)>>> = modes
        .iter()
        .map(|m| {
            (0..n)
                .map(|j| {
                    (0..n)
                        .filter(|&i| m[(i, j)] != 0.0)
                        .map(|i| (i, m[(i, j)]))
                        .collect()
                })
                .collect()
        })
        .collect();
    let mut entries: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut b: Vec<f64> = Vec::new();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    // Cone rows are s = b - A x = svec(F(x)); entries hold A.
    let add = |entries: &mut BTreeMap<(usize, usize), f64>, row: usize, col: usize, v: f64| {
        *entries.entry((col, row)).or_insert(0.0) -= v;
    };
    // P_block - I ⪰ 0.
    for block in 0..blocks {
        let base = b.len();
        for j in 0..n {
            for i in 0..=j {
                let row = base + svec_index(i, j);
                let scale = if i == j { 1.0 } else { sqrt2 };
                add(&mut entries, row, var(block, i, j), scale);
                // The rows come in svec order: b = svec(-I).
                debug_assert_eq!(b.len(), row);
                b.push(if i == j { -1.0 } else { 0.0 });
            }
        }
        cones.push(SupportedConeT::PSDTriangleConeT(n));
    }
    // γ² P_from - M^T P_to M ⪰ 0 for each (mode, block of P_from, block of P_to).
    let pairs: Vec<(usize, usize, usize)> = match kind {
        Lyapunov::Common => (0..modes.len()).map(|m| (m, 0, 0)).collect(),
        Lyapunov::Graph => system
            .successors()
            .iter()
            .enumerate()
            .flat_map(|(m, succ)| succ.iter().map(move |&s| (m, m, s)))
            .collect(),
    };
    for &(m, from, to) in &pairs {
        let base = b.len();
        let cols = &columns[m];
        for j in 0..n {
            for i in 0..=j {
                let row = base + svec_index(i, j);
                let scale = if i == j { 1.0 } else { sqrt2 };
                add(&mut entries, row, var(from, i, j), scale * gamma * gamma);
                // (M^T P M)_ij = Σ_kl M_ki P_kl M_lj.
                for &(k, mki) in &cols[i] {
                    for &(l, mlj) in &cols[j] {
                        add(&mut entries, row, var(to, k, l), -scale * mki * mlj);
                    }
                }
            }
        }
        b.extend(std::iter::repeat_n(0.0, t));
        cones.push(SupportedConeT::PSDTriangleConeT(n));
    }
    let rows = b.len();
    let cols = blocks * t;
    let (mut ci, mut ri, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    for (&(c, r), &v) in &entries {
        if v != 0.0 {
            ci.push(c);
            ri.push(r);
            vi.push(v);
        }
    }
    let a = CscMatrix::new_from_triplets(rows, cols, ri, ci, vi);
    // Objective: Σ trace P_block.
    let mut q = vec![0.0; cols];
    for block in 0..blocks {
        for i in 0..n {
            q[var(block, i, i)] = 1.0;
        }
    }
    let p = CscMatrix::zeros((cols, cols));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .expect("the settings are valid");
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(e) => return Outcome::Unknown(format!("Clarabel rejected the problem: {e:?}")),
    };
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            let lyapunov: Vec<DMatrix<f64>> = (0..blocks)
                .map(|block| DMatrix::from_fn(n, n, |i, j| x[var(block, i, j)]))
                .collect();
            verify(system, &lyapunov, &pairs, gamma)
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Outcome::Infeasible
        }
        other => Outcome::Unknown(format!("Clarabel stopped with {other:?}")),
    }
}

/// No decision: this build has no SDP solver. The Python extension leaves
/// it out, as a manylinux wheel cannot link the system's BLAS and LAPACK.
#[cfg(not(feature = "sdp"))]
pub fn certify(_system: &SwitchedSystem, _kind: Lyapunov, _gamma: f64) -> Outcome {
    Outcome::Unknown(
        "this build has no SDP solver (the harness's feature sdp: Clarabel with BLAS and LAPACK)"
            .into(),
    )
}

/// Re-checks the LMIs on the solver's matrices; the proven rate.
#[cfg(feature = "sdp")]
fn verify(
    system: &SwitchedSystem,
    lyapunov: &[DMatrix<f64>],
    pairs: &[(usize, usize, usize)],
    gamma: f64,
) -> Outcome {
    let min_eig = |m: &DMatrix<f64>| {
        let sym = (m + m.transpose()) * 0.5;
        sym.symmetric_eigenvalues().min()
    };
    let mu = lyapunov.iter().map(min_eig).fold(f64::INFINITY, f64::min);
    if mu.is_nan() || mu <= 0.0 {
        return Outcome::Unknown(format!(
            "the returned P is not positive definite (λmin {mu:e})"
        ));
    }
    let mut slack = 0.0f64;
    for &(m, from, to) in pairs {
        let mode = &system.modes()[m];
        let lmi = &lyapunov[from] * (gamma * gamma) - mode.transpose() * &lyapunov[to] * mode;
        slack = slack.max(-min_eig(&lmi));
    }
    Outcome::Certified((gamma * gamma + slack / mu).sqrt())
}

/// Bisection for the smallest certified rate in `[lower, upper]`, to the
/// relative width `tolerance`; `upper` must be feasible for the common
/// function (e.g. the largest spectral norm of the modes).
pub fn smallest_rate(
    system: &SwitchedSystem,
    kind: Lyapunov,
    lower: f64,
    upper: f64,
    tolerance: f64,
) -> Bound {
    let mut solves = 0;
    let mut note = None;
    let mut best = None;
    let (mut lo, mut hi) = (lower, upper);
    // The verdict needs γ just below 1 decided first when it is in range.
    let mut probes = Vec::new();
    if lo < 1.0 && 1.0 < hi {
        probes.push(1.0 - 1e-6);
    }
    loop {
        let gamma = match probes.pop() {
            Some(g) => g,
            None if hi - lo > tolerance * hi => 0.5 * (lo + hi),
            None => break,
        };
        solves += 1;
        match certify(system, kind, gamma) {
            Outcome::Certified(rate) => {
                best = Some(best.map_or(rate, |b: f64| b.min(rate)));
                hi = gamma;
            }
            Outcome::Infeasible => lo = gamma,
            Outcome::Unknown(why) => {
                // Treat as infeasible for the search, but say so.
                note = Some(why);
                lo = gamma;
            }
        }
    }
    if best.is_none() {
        if let Outcome::Certified(rate) = certify(system, kind, upper) {
            best = Some(rate);
        }
        solves += 1;
    }
    Bound {
        rate: best,
        solves,
        note: if best.is_none() { note } else { None },
    }
}

#[cfg(all(test, feature = "sdp"))]
mod tests {
    use super::*;

    fn system(modes: Vec<DMatrix<f64>>, successors: Vec<Vec<usize>>) -> SwitchedSystem {
        let labels = (0..modes.len()).map(|i| i.to_string()).collect();
        SwitchedSystem::new(modes, labels, successors)
    }

    #[test]
    fn a_single_mode_is_bounded_by_its_spectral_radius() {
        // A non-normal stable matrix: norm 2.x, spectral radius 0.9.
        let m = DMatrix::from_row_slice(2, 2, &[0.9, 2.0, 0.0, 0.5]);
        let s = system(vec![m], vec![vec![0]]);
        let bound = smallest_rate(&s, Lyapunov::Common, 0.9, 2.5, 1e-4);
        let rate = bound.rate.expect("a certificate");
        assert!(
            (0.9 - 1e-9..0.9 * (1.0 + 1e-3)).contains(&rate),
            "{bound:?}"
        );
        assert_eq!(certify(&s, Lyapunov::Common, 0.85), Outcome::Infeasible);
    }

    #[test]
    fn the_graph_function_sees_forbidden_products() {
        // a and b are nilpotent; a b a b ... grows like 2^t, but if a may
        // only follow a and b only b, the system is stable.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 2.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 2.0, 0.0]);
        let s = system(vec![a, b], vec![vec![0], vec![1]]);
        // No common function: the free system has JSR 2.
        assert_eq!(certify(&s, Lyapunov::Common, 1.5), Outcome::Infeasible);
        // The graph one certifies a rate below 1.
        match certify(&s, Lyapunov::Graph, 0.5) {
            Outcome::Certified(rate) => assert!(rate < 0.51, "{rate}"),
            other => panic!("{other:?}"),
        }
    }
}
