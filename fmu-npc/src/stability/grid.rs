//! The largest closed-loop pole modulus over a grid of constant forward and
//! backward delays (the paper's Fig. 5): eq. (29) at every `(k, f)`, the
//! generator's `f` set to the backward delay and its horizon raised to k
//! where k exceeds it.
//!
//! The grid shares structure that makes it fast: one [`DelayPolynomials`]
//! per backward delay serves every forward delay, and the dominant root of
//! the neighbouring point, or a root of the nominal loop `C A + D B` (a
//! factor of (29) for an exact model), is a Newton seed that the Schur-Cohn
//! certificate usually accepts at once, so most points cost one O(n²) test.

use super::polynomials::DelayPolynomials;
use super::roots::{largest_root_modulus, monic_scaled};
use crate::generator::Design;
use crate::poly::Poly;
use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix};
use std::sync::atomic::{AtomicUsize, Ordering};

/// One grid point: the delays and the largest root modulus of eq. (29).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPoint {
    pub forward: usize,
    pub backward: usize,
    /// The largest root modulus (`|root|`, or the certified upper bound
    /// when no root was polished).
    pub max_modulus: f64,
    /// No root lies outside this radius.
    pub upper: f64,
}

impl GridPoint {
    /// Schur stable: every root strictly inside the unit circle.
    pub fn stable(&self) -> bool {
        self.upper < 1.0 || self.max_modulus < 1.0
    }
}

/// The roots of `C A + D B`, the delay-free loop (errata 9).
pub fn nominal_roots(design: &Design) -> Vec<Complex<f64>> {
    let nominal = &(design.c() * design.a()) + &(design.d() * design.b());
    polynomial_roots(&nominal)
}

/// All roots of a polynomial in z^-1: the eigenvalues of the balanced
/// companion matrix of `p(ρw)`, times ρ, with ρ = `|p_n / p_0|^(1/n)` the
/// geometric mean of the root moduli.
///
/// Why the scaling: an eigenvalue solver is backward stable only normwise,
/// about 1e-16 of the largest coefficient. The coefficients of (29) at large
/// f fall off geometrically to 1e-64, and such an error on them moves
/// hundreds of small roots out past the dominant one (by 2.5e-2 at k = 30,
/// f = 200 for Example 1). In w the first and last coefficients are equal
/// and the fall-off is levelled; balancing then evens out what the scaling
/// makes large.
pub fn polynomial_roots(p: &Poly) -> Vec<Complex<f64>> {
    let c = p.coeffs();
    match p.degree() {
        0 => Vec::new(),
        n => companion_roots(c, root_scale(c[0], c[n], n)),
    }
}

/// `|last / first|^(1/n)`, or 1 when that is zero or not finite.
fn root_scale(first: f64, last: f64, n: usize) -> f64 {
    let rho = (last / first).abs().powf(1.0 / n as f64);
    if rho.is_normal() { rho } else { 1.0 }
}

/// The eigenvalues of the balanced companion matrix of `c(ρw)`, times ρ.
fn companion_roots(c: &[f64], rho: f64) -> Vec<Complex<f64>> {
    let n = c.len() - 1;
    let (log_abs, ln_rho) = (c.iter().map(|x| x.abs().ln()).collect::<Vec<_>>(), rho.ln());
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        m[(0, i)] = -monic_scaled(c, &log_abs, i + 1, ln_rho);
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    balance_parlett_reinsch(&mut m);
    m.complex_eigenvalues().iter().map(|z| z * rho).collect()
}

/// Eq. (29) for every `(k, f)` of `forward x backward`, in that order
/// (forward delays outer), on `threads` threads; `progress(n)` is called
/// with the number of points finished after each backward delay.
pub fn fixed_delay_grid(
    design: &Design,
    forward: &[usize],
    backward: &[usize],
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<GridPoint> {
    let max_forward = forward.iter().copied().max().unwrap_or(0);
    let seeds = nominal_roots(design);
    let done = AtomicUsize::new(0);
    let threads = threads.clamp(1, backward.len().max(1));
    // Rows are dealt out in turn: the cost grows with f, so interleaving
    // balances the threads.
    let rows: Vec<Vec<(usize, Vec<GridPoint>)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|worker| {
                let seeds = &seeds;
                let done = &done;
                scope.spawn(move || {
                    let mut out = Vec::new();
                    let mut previous_row: Vec<Option<Complex<f64>>> = vec![None; forward.len()];
                    for (j, &f) in backward.iter().enumerate().skip(worker).step_by(threads) {
                        let polys =
                            DelayPolynomials::new(&design.with_feedback_delay(f), max_forward);
                        let mut previous: Option<Complex<f64>> = None;
                        let mut row = Vec::with_capacity(forward.len());
                        for (i, &k) in forward.iter().enumerate() {
                            let p = polys.fixed(k);
                            let mut s: Vec<Complex<f64>> = seeds.clone();
                            s.extend(previous);
                            s.extend(previous_row[i]);
                            let r = largest_root_modulus(p.coeffs(), &s);
                            previous = r.root;
                            previous_row[i] = r.root;
                            row.push(GridPoint {
                                forward: k,
                                backward: f,
                                max_modulus: r.value,
                                upper: r.upper,
                            });
                        }
                        out.push((j, row));
                        let n = done.fetch_add(forward.len(), Ordering::Relaxed) + forward.len();
                        progress(n);
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a grid thread panicked"))
            .collect()
    });
    let mut by_backward: Vec<Option<Vec<GridPoint>>> = vec![None; backward.len()];
    for (j, row) in rows.into_iter().flatten() {
        by_backward[j] = Some(row);
    }
    let by_backward: Vec<Vec<GridPoint>> = by_backward
        .into_iter()
        .map(|r| r.expect("every row was computed"))
        .collect();
    let mut points = Vec::with_capacity(forward.len() * backward.len());
    for i in 0..forward.len() {
        for row in &by_backward {
            points.push(row[i]);
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::examples::dc_motor;

    #[test]
    fn grid_points_agree_with_companion_eigenvalues() {
        // A corner of Example 1's Fig. 5 grid, against all roots computed
        // independently from the companion matrix.
        let design = dc_motor(25, 0);
        let forward = [0, 7, 30];
        let backward = [0, 1, 13, 40];
        let points = fixed_delay_grid(&design, &forward, &backward, 2, &|_| {});
        assert_eq!(points.len(), 12);
        for p in &points {
            let poly =
                DelayPolynomials::new(&design.with_feedback_delay(p.backward), 30).fixed(p.forward);
            let expected = polynomial_roots(&poly)
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert!(
                (p.max_modulus - expected).abs() < 1e-7,
                "{p:?}: eigenvalues give {expected}"
            );
            assert!(p.stable() == (expected < 1.0));
        }
        assert_eq!((points[4].forward, points[4].backward), (7, 0));
    }

    #[test]
    fn roots_of_a_graded_polynomial_come_from_the_scaled_companion_matrix() {
        // Example 1 at k = 30, f = 200: coefficients from 1 down to 1e-64.
        let design = dc_motor(25, 200);
        let p = DelayPolynomials::new(&design, 30).fixed(30);
        let c = p.coeffs();
        let certified = largest_root_modulus(c, &nominal_roots(&design));
        let largest = |roots: &[Complex<f64>]| roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let roots = polynomial_roots(&p);
        assert_eq!(roots.len(), p.degree());
        assert!(
            (largest(&roots) - certified.value).abs() < 1e-9,
            "{} against {certified:?}",
            largest(&roots)
        );
        // Each is a root of p with its coefficients perturbed by at most 1e-6
        // of themselves (relative residual |p(z)| / Σ |c_i| |z|^(n-i)); the
        // dominant one to 1e-11.
        let residual = |z: &Complex<f64>| {
            let (value, scale) = c.iter().fold((Complex::new(0.0, 0.0), 0.0), |(v, s), &ci| {
                (v * z + ci, s * z.norm() + ci.abs())
            });
            value.norm() / scale
        };
        assert!(roots.iter().all(|z| residual(z) < 1e-6));
        let dominant = roots
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        assert!(residual(dominant) < 1e-11, "{}", residual(dominant));
        // Unscaled, the eigenvalues put small roots out beyond the dominant one.
        let unscaled = companion_roots(c, 1.0);
        assert!(largest(&unscaled) > certified.upper + 1e-3);
    }
}
