//! Constrained switched linear systems `x(t+1) = M_σ(t) x(t)`, where the
//! mode sequence σ must follow the edges of a graph, and the paper's model
//! (35) of the random forward delay.
//!
//! The joint spectral radius under the constraint,
//! `ρ̂ = lim_L max ||M_σ(L-1) ... M_σ(0)||^(1/L)` over admissible sequences,
//! decides stability: the system is stable for every admissible sequence iff
//! ρ̂ < 1. Every closed walk (cycle) of the graph gives the lower bound
//! `ρ(M_σ(L-1) ... M_σ(0))^(1/L) <= ρ̂`: the periodic sequence grows at
//! that rate, so a cycle with a rate above 1 is an instability certificate.
//! A mode with a self-loop is a cycle of length 1 (a constant delay).

use super::polynomials::DelayPolynomials;
use crate::rng::SplitMix64;
use nalgebra::DMatrix;
use std::collections::VecDeque;
use std::ops::RangeInclusive;

/// Modes, their names and the admissible transitions between them.
#[derive(Clone, Debug)]
pub struct SwitchedSystem {
    modes: Vec<DMatrix<f64>>,
    labels: Vec<String>,
    successors: Vec<Vec<usize>>,
}

/// A closed walk of modes and the growth rate of its periodic sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Cycle {
    /// Mode indices in the order they are applied.
    pub modes: Vec<usize>,
    /// `ρ(M_last ... M_first)^(1 / len)`.
    pub rate: f64,
}

impl SwitchedSystem {
    /// # Panics
    /// If the matrices are not square of one size, or the labels,
    /// successor lists and modes differ in number, or a successor is out of
    /// range.
    pub fn new(modes: Vec<DMatrix<f64>>, labels: Vec<String>, successors: Vec<Vec<usize>>) -> Self {
        let n = modes.first().map_or(0, |m| m.nrows());
        assert!(
            modes.iter().all(|m| m.nrows() == n && m.ncols() == n),
            "every mode is an n x n matrix"
        );
        assert_eq!(modes.len(), labels.len(), "one label per mode");
        assert_eq!(modes.len(), successors.len(), "one successor list per mode");
        assert!(
            successors.iter().flatten().all(|&s| s < modes.len()),
            "successors name modes"
        );
        SwitchedSystem {
            modes,
            labels,
            successors,
        }
    }

    pub fn modes(&self) -> &[DMatrix<f64>] {
        &self.modes
    }

    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// `successors()[i]`: the modes that may follow mode i.
    pub fn successors(&self) -> &[Vec<usize>] {
        &self.successors
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.modes.first().map_or(0, |m| m.nrows())
    }

    /// The number of admissible transitions.
    pub fn edges(&self) -> usize {
        self.successors.iter().map(Vec::len).sum()
    }

    /// The spectral radius of every mode.
    pub fn spectral_radii(&self) -> Vec<f64> {
        self.modes.iter().map(spectral_radius).collect()
    }

    /// The best cycle found: every cycle of up to `max_len` modes (each
    /// counted once, from its lowest mode), as far as `budget` matrix
    /// products allow, then `random` random cycles of up to `4 max_len`
    /// modes (a random walk closed by a shortest path back), from `seed`.
    pub fn jsr_lower_bound(
        &self,
        max_len: usize,
        budget: usize,
        random: usize,
        seed: u64,
    ) -> Cycle {
        let mut best = Cycle {
            modes: Vec::new(),
            rate: 0.0,
        };
        let mut consider = |modes: &[usize], product: &Scaled| {
            let rate = product.rate(modes.len());
            // A NaN rate (no convergence) proves nothing and is skipped.
            if rate > best.rate {
                best = Cycle {
                    modes: modes.to_vec(),
                    rate,
                };
            }
        };
        let mut products = 0usize;
        for start in 0..self.modes.len() {
            let mut path = vec![start];
            let mut prefix = vec![Scaled::new(&self.modes[start])];
            // Depth-first over walks start -> ... whose other modes exceed
            // `start`; `next[depth]` is the next successor to try.
            let mut next = vec![0usize];
            while let Some(&last) = path.last() {
                let depth = path.len() - 1;
                let succ = &self.successors[last];
                if next[depth] >= succ.len() {
                    path.pop();
                    prefix.pop();
                    next.pop();
                    continue;
                }
                let s = succ[next[depth]];
                next[depth] += 1;
                if s == start {
                    consider(&path, &prefix[depth]);
                } else if s > start && path.len() < max_len && products < budget {
                    products += 1;
                    let product = prefix[depth].then(&self.modes[s]);
                    path.push(s);
                    prefix.push(product);
                    next.push(0);
                }
            }
        }
        let mut rng = SplitMix64::new(seed);
        for _ in 0..random {
            let start = (rng.next_u64() % self.modes.len() as u64) as usize;
            let len = 1 + (rng.next_u64() % (4 * max_len.max(1)) as u64) as usize;
            let mut walk = vec![start];
            for _ in 1..len {
                let succ = &self.successors[*walk.last().expect("walk is not empty")];
                if succ.is_empty() {
                    break;
                }
                walk.push(succ[(rng.next_u64() % succ.len() as u64) as usize]);
            }
            let last = *walk.last().expect("walk is not empty");
            let Some(back) = self.path_back(last, start) else {
                continue;
            };
            walk.extend(back);
            let mut product = Scaled::new(&self.modes[walk[0]]);
            for &m in &walk[1..] {
                product = product.then(&self.modes[m]);
            }
            consider(&walk, &product);
        }
        best
    }

    /// The modes after `from` on a shortest walk to a mode followed by
    /// `to`, so that `walk ++ path` closes into a cycle through `to`.
    fn path_back(&self, from: usize, to: usize) -> Option<Vec<usize>> {
        let n = self.modes.len();
        let mut parent = vec![usize::MAX; n];
        let mut queue = VecDeque::from([from]);
        parent[from] = from;
        while let Some(v) = queue.pop_front() {
            if self.successors[v].contains(&to) {
                let mut path = Vec::new();
                let mut w = v;
                while w != from {
                    path.push(w);
                    w = parent[w];
                }
                path.reverse();
                return Some(path);
            }
            for &s in &self.successors[v] {
                if parent[s] == usize::MAX {
                    parent[s] = v;
                    queue.push_back(s);
                }
            }
        }
        None
    }
}

/// The split of a switched system along the largest subspace V on which
/// every mode acts alike and which every mode maps into itself.
///
/// In an orthonormal basis `[W_o | W_v]` (W_v spanning V) every mode is
/// block triangular, `[[E_σ, 0], [*, A_V]]`, with the same `A_V`, so the
/// joint spectral radius is `max(ρ(A_V), JSR{E_σ})`: the quotient system
/// `E_σ = W_o^T M_σ W_o` decides everything but the common part.
#[derive(Clone, Debug)]
pub struct CommonSplit {
    /// The quotient system on V's orthogonal complement.
    pub quotient: SwitchedSystem,
    /// `A_V`, the common restriction to V.
    pub common: DMatrix<f64>,
    /// `max_σ ||W_o^T M_σ W_v||`: how far V is from invariant in floating
    /// point (0 in exact arithmetic).
    pub residual: f64,
}

impl SwitchedSystem {
    /// V is found by the invariant-subspace recursion `V_0 = ∩ ker(M_σ - M_0)`,
    /// `V_(j+1) = {x in V_j : M_0 x in V_j}`, each step a null space by SVD
    /// (singular values below `1e-9 ||M_0||` count as zero), until it stops
    /// shrinking.
    pub fn common_split(&self) -> CommonSplit {
        let n = self.dim();
        let m0 = &self.modes[0];
        let scale = m0.norm().max(1.0);
        // Orthonormal basis of the null space of `a` (n columns).
        let null_space = |a: &DMatrix<f64>| -> DMatrix<f64> {
            let cols = a.ncols();
            // Pad to at least `cols` rows so the SVD has cols singular values.
            let mut padded = DMatrix::<f64>::zeros(a.nrows().max(cols), cols);
            padded.view_mut((0, 0), (a.nrows(), cols)).copy_from(a);
            let svd = padded.svd(false, true);
            let v_t = svd.v_t.expect("requested");
            let keep: Vec<usize> = (0..cols)
                .filter(|&i| svd.singular_values[i] <= 1e-9 * scale)
                .collect();
            DMatrix::from_fn(cols, keep.len(), |r, c| v_t[(keep[c], r)])
        };
        let differences: Vec<DMatrix<f64>> = self.modes[1..].iter().map(|m| m - m0).collect();
        let total: usize = differences.iter().map(|d| d.nrows()).sum();
        let mut stacked = DMatrix::<f64>::zeros(total, n);
        let mut row = 0;
        for d in &differences {
            stacked.view_mut((row, 0), (d.nrows(), n)).copy_from(d);
            row += d.nrows();
        }
        let mut w_v = null_space(&stacked);
        loop {
            if w_v.ncols() == 0 {
                break;
            }
            let image = m0 * &w_v;
            let outside = &image - &w_v * (w_v.transpose() * &image);
            let xi = null_space(&outside);
            if xi.ncols() == w_v.ncols() {
                break;
            }
            w_v = &w_v * xi;
        }
        // W_o: the orthogonal complement of W_v.
        let projector = DMatrix::<f64>::identity(n, n) - &w_v * w_v.transpose();
        let svd = projector.svd(true, false);
        let u = svd.u.expect("requested");
        let keep: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] > 0.5).collect();
        let w_o = DMatrix::from_fn(n, keep.len(), |r, c| u[(r, keep[c])]);
        let residual = self
            .modes
            .iter()
            .map(|m| (w_o.transpose() * m * &w_v).norm())
            .fold(0.0, f64::max);
        let quotient = SwitchedSystem::new(
            self.modes
                .iter()
                .map(|m| w_o.transpose() * m * &w_o)
                .collect(),
            self.labels.clone(),
            self.successors.clone(),
        );
        CommonSplit {
            quotient,
            common: w_v.transpose() * m0 * &w_v,
            residual,
        }
    }
}

/// An upper bound on the constrained JSR without semi-definite programming:
/// a quadratic norm `||x||_P = sqrt(x^T P x)` and the products along
/// admissible walks.
#[derive(Clone, Debug, PartialEq)]
pub struct NormBound {
    /// `max ||M_w(L) ... M_w(1)||_P^(1/L)` over the admissible walks of
    /// length L: an upper bound on the constrained JSR for every L.
    pub rate: f64,
    /// The walk length that gave it.
    pub len: usize,
    /// Products evaluated.
    pub products: usize,
}

impl SwitchedSystem {
    /// The mean-square Lyapunov matrix `P = I + (1/(m γ²)) Σ_σ M_σ^T P M_σ`
    /// of i.i.d. uniform switching among all m modes, discounted by the
    /// rate γ, by fixed-point iteration; `None` when the iteration does not
    /// settle (the switched system is not mean-square stable at rate γ).
    /// The smaller γ, the more the norm weighs long products, and the
    /// closer `||.||_P` comes to an extremal norm.
    pub fn mean_square_lyapunov(&self, gamma: f64) -> Option<DMatrix<f64>> {
        let n = self.dim();
        let m = self.modes.len() as f64 * gamma * gamma;
        let mut p = DMatrix::<f64>::identity(n, n);
        // The increments of a converging fixed-point iteration shrink
        // geometrically; increments that do not shrink over 100 iterations
        // mean it diverges.
        let mut changes: Vec<f64> = Vec::new();
        for _ in 0..20_000 {
            let mut next = DMatrix::<f64>::identity(n, n);
            for mode in &self.modes {
                next += mode.transpose() * &p * mode / m;
            }
            let change = (&next - &p).norm() / next.norm();
            p = next;
            if change < 1e-12 {
                return Some((&p + p.transpose()) * 0.5);
            }
            if !change.is_finite() || changes.len() >= 100 && change >= changes[changes.len() - 100]
            {
                return None;
            }
            changes.push(change);
        }
        None
    }

    /// [`NormBound`] for walk lengths `1..=max_len`, within `budget`
    /// products per length, the best length kept.
    pub fn norm_bound(&self, p: &DMatrix<f64>, max_len: usize, budget: usize) -> Option<NormBound> {
        let chol = p.clone().cholesky()?;
        let l = chol.l();
        let l_inv = l.clone().try_inverse()?;
        // ||M||_P = ||L^T M L^-T||_2 for P = L L^T.
        let scaled: Vec<DMatrix<f64>> = self
            .modes
            .iter()
            .map(|m| l.transpose() * m * l_inv.transpose())
            .collect();
        let norm = |m: &DMatrix<f64>| {
            if m.nrows() == 0 {
                0.0
            } else {
                m.singular_values().max()
            }
        };
        let mut best: Option<NormBound> = None;
        // Walks of the current length, ending in each mode: their products.
        let mut walks: Vec<(usize, DMatrix<f64>)> = scaled.iter().cloned().enumerate().collect();
        for len in 1..=max_len {
            if len > 1 {
                let mut next = Vec::new();
                for (last, product) in &walks {
                    for &s in &self.successors[*last] {
                        next.push((s, &scaled[s] * product));
                    }
                }
                if next.len() > budget {
                    break;
                }
                walks = next;
            }
            let rate = walks
                .iter()
                .map(|(_, w)| norm(w))
                .fold(0.0, f64::max)
                .powf(1.0 / len as f64);
            if best.as_ref().is_none_or(|b| rate < b.rate) {
                best = Some(NormBound {
                    rate,
                    len,
                    products: walks.len(),
                });
            }
        }
        best
    }
}

/// The largest modulus among the eigenvalues of `m`; NaN when `m` is not
/// finite or its Schur iteration does not converge.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    if m.nrows() == 0 {
        return 0.0;
    }
    if !m.iter().all(|v| v.is_finite()) {
        return f64::NAN;
    }
    match nalgebra::Schur::try_new(m.clone(), f64::EPSILON, 100 * m.nrows()) {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max),
        None => f64::NAN,
    }
}

/// A product of modes kept at unit norm, with the logarithm of its scale,
/// so that long products neither overflow nor underflow.
#[derive(Clone)]
struct Scaled {
    matrix: DMatrix<f64>,
    log_scale: f64,
}

impl Scaled {
    fn new(m: &DMatrix<f64>) -> Self {
        Scaled {
            matrix: m.clone(),
            log_scale: 0.0,
        }
        .normalised()
    }

    fn then(&self, m: &DMatrix<f64>) -> Self {
        Scaled {
            matrix: m * &self.matrix,
            log_scale: self.log_scale,
        }
        .normalised()
    }

    fn normalised(mut self) -> Self {
        let norm = self.matrix.norm();
        if norm > 0.0 && norm.is_finite() {
            self.matrix /= norm;
            self.log_scale += norm.ln();
        }
        self
    }

    /// `ρ(product)^(1/len)`.
    fn rate(&self, len: usize) -> f64 {
        let rho = spectral_radius(&self.matrix);
        if rho > 0.0 {
            ((rho.ln() + self.log_scale) / len as f64).exp()
        } else {
            rho
        }
    }
}

/// Every delay tuple `(k_0, ..., k_m)` of eq. (31) with ages in `ages`
/// and `k_i <= k_(i+1) + 1`, in lexicographic order.
pub fn delay_tuples(ages: &RangeInclusive<usize>, len: usize) -> Vec<Vec<usize>> {
    let (min_age, max_age) = (*ages.start(), *ages.end());
    let mut out = Vec::new();
    let mut tuple = vec![min_age; len];
    loop {
        if tuple.windows(2).all(|w| w[0] <= w[1] + 1) {
            out.push(tuple.clone());
        }
        // Next tuple in lexicographic order (last index fastest).
        let mut i = len;
        loop {
            if i == 0 {
                return out;
            }
            i -= 1;
            if tuple[i] < max_age {
                tuple[i] += 1;
                for t in &mut tuple[i + 1..] {
                    *t = min_age;
                }
                break;
            }
        }
    }
}

/// The companion matrix T of eq. (35) for `p(z^-1)` (coefficients in z^-1,
/// `p[0] != 0`), of dimension `dim >= deg p` (padding adds zero roots):
/// `x(t) = [w(t-dim+1), ..., w(t)]` and `x(t+1) = T x(t)` runs
/// `p_0 w(t+1) = -p_1 w(t) - ... - p_dim w(t+1-dim)`.
///
/// # Panics
/// If `dim` is below the degree of p or `p[0] == 0`.
pub fn companion(p: &[f64], dim: usize) -> DMatrix<f64> {
    let degree = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    assert!(
        dim >= degree,
        "companion of dimension {dim} < degree {degree}"
    );
    assert!(p[0] != 0.0, "p_0 must be nonzero");
    let mut t = DMatrix::<f64>::zeros(dim, dim);
    for i in 0..dim.saturating_sub(1) {
        t[(i, i + 1)] = 1.0;
    }
    for j in 1..=degree {
        t[(dim - 1, dim - j)] = -p[j] / p[0];
    }
    t
}

/// The paper's switched model (35) for forward delays in `ages` (`0..=K`;
/// from 3 on in the decoupled timing, whose packets are never younger):
/// one mode per delay tuple (eq. (31)), whose matrix is the companion of its
/// polynomial (34), all padded to the largest degree. Tuple
/// `(k_0, ..., k_m)` at t may be followed by `(k', k_0, ..., k_(m-1))` with
/// `k' <= k_0 + 1`: the ages slide by one sample.
///
/// # Panics
/// If the largest age exceeds `polys.max_forward()`.
pub fn paper_model(
    polys: &DelayPolynomials,
    ages: &RangeInclusive<usize>,
    len: usize,
) -> SwitchedSystem {
    let tuples = delay_tuples(ages, len);
    let polynomials: Vec<_> = tuples.iter().map(|t| polys.tuple(t)).collect();
    let dim = polynomials.iter().map(|p| p.degree()).max().unwrap_or(0);
    let modes = polynomials
        .iter()
        .map(|p| companion(p.coeffs(), dim))
        .collect();
    let labels = tuples.iter().map(|t| format!("{t:?}")).collect();
    let successors = tuples
        .iter()
        .map(|t| {
            tuples
                .iter()
                .enumerate()
                .filter(|(_, u)| u[0] <= t[0] + 1 && u[1..] == t[..len - 1])
                .map(|(j, _)| j)
                .collect()
        })
        .collect();
    SwitchedSystem::new(modes, labels, successors)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::roots::largest_root_modulus;

    #[test]
    fn the_common_split_finds_a_hidden_block_triangular_form() {
        // Modes [[E_σ, 0], [B_σ, A]] with a common A, in a rotated basis.
        let mut rng = SplitMix64::new(5);
        let mut r = || rng.next_f64() - 0.5;
        let a = DMatrix::from_fn(2, 2, |_, _| r());
        let modes: Vec<DMatrix<f64>> = (0..3)
            .map(|_| {
                let mut m = DMatrix::<f64>::zeros(5, 5);
                m.view_mut((0, 0), (3, 3))
                    .copy_from(&DMatrix::from_fn(3, 3, |_, _| r()));
                m.view_mut((3, 0), (2, 3))
                    .copy_from(&DMatrix::from_fn(2, 3, |_, _| r()));
                m.view_mut((3, 3), (2, 2)).copy_from(&a);
                m
            })
            .collect();
        let q = DMatrix::from_fn(5, 5, |_, _| r()).qr().q();
        let rotated: Vec<DMatrix<f64>> = modes.iter().map(|m| q.transpose() * m * &q).collect();
        let system = SwitchedSystem::new(
            rotated,
            vec!["0".into(), "1".into(), "2".into()],
            vec![vec![0, 1, 2]; 3],
        );
        let split = system.common_split();
        assert_eq!(split.common.nrows(), 2);
        assert_eq!(split.quotient.dim(), 3);
        assert!(split.residual < 1e-12, "{}", split.residual);
        assert!((spectral_radius(&split.common) - spectral_radius(&a)).abs() < 1e-12);
        for (m, e) in modes.iter().zip(split.quotient.modes()) {
            let expected = spectral_radius(&m.view((0, 0), (3, 3)).into_owned());
            assert!((spectral_radius(e) - expected).abs() < 1e-10);
        }
    }

    #[test]
    fn the_norm_bound_is_an_upper_bound_that_tightens_with_longer_walks() {
        // Two stable modes whose alternation grows slower than either norm
        // suggests: the bound over longer walks approaches the JSR from
        // above, and never falls below the best cycle.
        let a = DMatrix::from_row_slice(2, 2, &[0.25, 0.5, 0.0, 0.25]);
        let b = DMatrix::from_row_slice(2, 2, &[0.25, 0.0, 0.5, 0.25]);
        let s = SwitchedSystem::new(
            vec![a, b],
            vec!["a".into(), "b".into()],
            vec![vec![0, 1], vec![0, 1]],
        );
        let lower = s.jsr_lower_bound(8, 10_000, 0, 1).rate;
        let p = s.mean_square_lyapunov(1.0).expect("mean-square stable");
        let one = s.norm_bound(&p, 1, 1000).unwrap();
        let six = s.norm_bound(&p, 6, 1000).unwrap();
        assert!(
            six.rate <= one.rate && six.rate >= lower - 1e-12,
            "{lower} {one:?} {six:?}"
        );
        // The cycle a, b: A B = [[0.3125, 0.125], [0.125, 0.0625]], with
        // eigenvalues (0.375 ± sqrt(0.125)) / 2.
        let ab = (0.375 + 0.125f64.sqrt()) / 2.0;
        assert!(lower >= ab.sqrt() - 1e-12, "{lower}");
        // The mean-square equation has no solution when i.i.d. switching
        // grows in mean square.
        let big = SwitchedSystem::new(
            vec![DMatrix::from_element(1, 1, 1.2)],
            vec!["x".into()],
            vec![vec![0]],
        );
        assert!(big.mean_square_lyapunov(1.0).is_none());
    }

    #[test]
    fn tuples_follow_the_constraint_and_are_all_there() {
        let tuples = delay_tuples(&(0..=2), 2);
        // (k0, k1) with k0 <= k1 + 1 over 0..=2: all 9 pairs but (2, 0).
        assert_eq!(tuples.len(), 8);
        assert!(!tuples.contains(&vec![2, 0]));
        // Counted independently: the number of length-3 words over 0..=3
        // with each letter at most one above the next.
        let mut count = 0;
        for a in 0..=3usize {
            for b in 0..=3usize {
                for c in 0..=3usize {
                    if a <= b + 1 && b <= c + 1 {
                        count += 1;
                    }
                }
            }
        }
        assert_eq!(delay_tuples(&(0..=3), 3).len(), count);
        // Ages from 3 on (the decoupled timing): the same words, shifted.
        let shifted: Vec<Vec<usize>> = delay_tuples(&(0..=3), 3)
            .into_iter()
            .map(|t| t.iter().map(|a| a + 3).collect())
            .collect();
        assert_eq!(delay_tuples(&(3..=6), 3), shifted);
    }

    #[test]
    fn companion_eigenvalues_are_the_roots_and_it_runs_the_recursion() {
        let p = [2.0, -1.0, 0.3, 0.1];
        let t = companion(&p, 5);
        let expected = largest_root_modulus(&p, &[]).value;
        assert!((spectral_radius(&t) - expected).abs() < 1e-12);
        // One step of x(t+1) = T x(t) is 2 w(t+1) = w(t) - 0.3 w(t-1) - 0.1 w(t-2).
        let x = nalgebra::DVector::from_vec(vec![0.0, 0.5, -1.0, 2.0, 3.0]);
        let next = &t * &x;
        assert_eq!(next[3], 3.0);
        assert!((next[4] - (3.0 - 0.3 * 2.0 + 0.1) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn cycle_search_finds_the_growing_alternation() {
        // Each mode alone is stable (nilpotent), their product is not.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 2.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 2.0, 0.0]);
        let free = SwitchedSystem::new(
            vec![a.clone(), b.clone()],
            vec!["a".into(), "b".into()],
            vec![vec![0, 1], vec![0, 1]],
        );
        assert_eq!(free.spectral_radii(), vec![0.0, 0.0]);
        let best = free.jsr_lower_bound(4, 1000, 0, 1);
        // (B A) = diag(0, 4): rate 4^(1/2) = 2, the JSR.
        assert!((best.rate - 2.0).abs() < 1e-12, "{best:?}");
        // Forbidding a -> b and b -> a leaves the two stable modes alone.
        let constrained = SwitchedSystem::new(
            vec![a, b],
            vec!["a".into(), "b".into()],
            vec![vec![0], vec![1]],
        );
        assert_eq!(constrained.jsr_lower_bound(6, 1000, 50, 1).rate, 0.0);
    }

    #[test]
    fn the_paper_model_repeats_only_constant_tuples() {
        let design = crate::generator::examples::pendulum(2, 1);
        let polys = DelayPolynomials::new(&design, 2);
        let model = paper_model(&polys, &(0..=2), 2);
        assert_eq!(model.modes().len(), 8);
        for (i, succ) in model.successors().iter().enumerate() {
            let self_loop = succ.contains(&i);
            let label = &model.labels()[i];
            let constant = label == "[0, 0]" || label == "[1, 1]" || label == "[2, 2]";
            assert_eq!(self_loop, constant, "{label}");
        }
        // A constant tuple's companion has the roots of (29).
        let k = model.labels().iter().position(|l| l == "[2, 2]").unwrap();
        let expected = largest_root_modulus(polys.fixed(2).coeffs(), &[]).value;
        assert!((model.spectral_radii()[k] - expected).abs() < 1e-9);
    }
}
