//! Random packet delays as a Markov chain of the applied packet's age, and
//! the loop under it as a Markov jump linear system (Costa, Fragoso and
//! Marques, *Discrete-Time Markov Jump Linear Systems*, 2005): the exact
//! mean and second moment of the state at each sample, and the mean-square
//! stability radius.
//!
//! Each packet's delay is drawn independently from one distribution (some
//! of the mass may be lost). The compensator applies the newest packet that
//! has arrived; its age `a(t)` is then a Markov chain. Given `a(t) = a`, the
//! packets younger than the newest are exactly those known not to have
//! arrived yet, so a packet that is `l` samples old at `t + 1` arrives with
//! the hazard `g_l = P(τ = l | τ >= l)`, independently of the rest, and
//!
//! ```text
//! P(a(t+1) = m     | a(t) = a) = g_m Π_{l<m} (1 - g_l)      m <= a
//! P(a(t+1) = a + 1 | a(t) = a) = Π_{l<=a} (1 - g_l)
//! ```
//!
//! The probability of a new age m does not depend on the state it comes
//! from (only whether m is reachable), which keeps every step linear in the
//! number of states. Before the first packet arrives the loop waits; a
//! packet older than the horizon N, or no packet at all, makes the
//! compensator hold its last control.
//!
//! With `x(t+1) = M_θ(t) x(t) + b w(t+1)` (the plant's white noise w), the
//! mode-conditioned moments `q_j = E[x 1{θ=j}]`, `Q_j = E[x xᵀ 1{θ=j}]` obey
//!
//! ```text
//! q_j(t+1) = Σ_i p_ij M_i q_i(t)
//! Q_j(t+1) = Σ_i p_ij (M_i Q_i(t) M_iᵀ + π_i(t) b bᵀ)
//! ```
//!
//! and the loop is mean-square stable iff the spectral radius of
//! `Q ↦ (Σ_i p_ij M_i Q_i M_iᵀ)_j` is below 1. The radius reported here is
//! the square root of that spectral radius, a rate of the state itself: for
//! a constant delay k it is the spectral radius of `M_k`, the largest root
//! modulus of (29).

use super::exact::{LoopModel, Mode};
use crate::generator::ParameterError;
use nalgebra::{DMatrix, DVector};

/// The delay of each packet in samples: `P(τ = k)` for `k = 0, 1, ...`;
/// the mass missing from 1 is lost.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayDistribution {
    mass: Vec<f64>,
}

impl DelayDistribution {
    /// The distribution with `P(τ = k) = mass[k]`: each finite and >= 0,
    /// their sum at most 1.
    pub fn new(mass: Vec<f64>) -> Result<Self, ParameterError> {
        if let Some((k, p)) = mass
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.is_finite() && **p >= 0.0))
        {
            return Err(ParameterError::new(
                format!("P(delay = {k})"),
                format!("is {p}: a probability must be finite and >= 0"),
            ));
        }
        let total: f64 = mass.iter().sum();
        if total > 1.0 + 1e-12 {
            return Err(ParameterError::new(
                "the delay distribution",
                format!("sums to {total}: the probabilities of the delays sum to at most 1"),
            ));
        }
        let mut mass = mass;
        while mass.last() == Some(&0.0) {
            mass.pop();
        }
        Ok(DelayDistribution { mass })
    }

    /// Uniform on `min..=max`, each packet lost with `drop_probability`
    /// (the NetworkDelay's `delayMin`, `delayMax`, `dropProbability`).
    pub fn uniform(min: usize, max: usize, drop_probability: f64) -> Result<Self, ParameterError> {
        if min > max {
            return Err(ParameterError::new(
                "delayMin",
                format!("is {min}, above delayMax = {max}: delayMin must not exceed delayMax"),
            ));
        }
        if !(0.0..=1.0).contains(&drop_probability) {
            return Err(ParameterError::new(
                "dropProbability",
                format!("is {drop_probability}: a probability must be in [0, 1]"),
            ));
        }
        let each = (1.0 - drop_probability) / (max - min + 1) as f64;
        let mut mass = vec![0.0; max + 1];
        mass[min..].fill(each);
        Self::new(mass)
    }

    /// The empirical distribution of a trace's entries (`None` lost), each
    /// packet also lost with `drop_probability`.
    pub fn empirical(
        entries: &[Option<usize>],
        drop_probability: f64,
    ) -> Result<Self, ParameterError> {
        if entries.is_empty() {
            return Err(ParameterError::new("trace", "holds no entries"));
        }
        let longest = entries.iter().flatten().copied().max().unwrap_or(0);
        let each = (1.0 - drop_probability) / entries.len() as f64;
        let mut mass = vec![0.0; longest + 1];
        for k in entries.iter().flatten() {
            mass[*k] += each;
        }
        Self::new(mass)
    }

    /// Every delay `samples` longer (the ages a timing adds to the network's).
    pub fn shifted(&self, samples: usize) -> Self {
        let mut mass = vec![0.0; samples];
        mass.extend_from_slice(&self.mass);
        DelayDistribution::new(mass).expect("a shift keeps a distribution")
    }

    /// The probability that a packet never arrives.
    pub fn probability_lost(&self) -> f64 {
        (1.0 - self.mass.iter().sum::<f64>()).max(0.0)
    }

    /// The longest delay a packet can have (0 when every packet is lost).
    pub fn longest(&self) -> usize {
        self.mass.len().saturating_sub(1)
    }

    /// `P(τ = k)`.
    pub fn probability(&self, k: usize) -> f64 {
        self.mass.get(k).copied().unwrap_or(0.0)
    }

    /// `g_l = P(τ = l | τ >= l)`, `l = 0..=longest`: a packet that has not
    /// arrived in `l` samples arrives now.
    fn hazards(&self) -> Vec<f64> {
        let mut survival = 1.0;
        self.mass
            .iter()
            .map(|&p| {
                let g = if survival > 0.0 {
                    (p / survival).min(1.0)
                } else {
                    0.0
                };
                survival -= p;
                g
            })
            .collect()
    }
}

/// A state of the chain of packet ages at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AgeState {
    /// The newest packet that has arrived is `a` samples old.
    Age(usize),
    /// The newest packet is older than every delay and the horizon.
    Stale,
    /// No packet has arrived by sample t (t < N: the loop could not yet
    /// apply an older one).
    Waiting(usize),
}

/// The ages of the applied packet as a Markov chain.
#[derive(Clone, Debug)]
pub struct AgeChain {
    horizon: usize,
    /// The largest age kept apart: max(N, longest delay).
    oldest: usize,
    /// `w_m = g_m Π_{l<m} (1 - g_l)`: the next newest packet is m old.
    arrival: Vec<f64>,
    /// `z_c = Π_{l<=c} (1 - g_l)`: none of the packets of ages 0..=c arrives.
    silence: Vec<f64>,
}

impl AgeChain {
    /// The chain of a compensator of horizon `horizon` fed through a
    /// channel of the delay distribution `delays`.
    pub fn new(delays: &DelayDistribution, horizon: usize) -> Self {
        let hazards = delays.hazards();
        let mut arrival = Vec::with_capacity(hazards.len());
        let mut silence = Vec::with_capacity(hazards.len());
        let mut none_yet = 1.0;
        for g in hazards {
            arrival.push(none_yet * g);
            none_yet *= 1.0 - g;
            silence.push(none_yet);
        }
        if arrival.is_empty() {
            // Every packet is lost.
            arrival.push(0.0);
            silence.push(1.0);
        }
        AgeChain {
            horizon,
            oldest: horizon.max(delays.longest()),
            arrival,
            silence,
        }
    }

    /// The number of states.
    pub fn len(&self) -> usize {
        self.oldest + 2 + self.horizon
    }

    /// Never empty: there is always the stale state.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The state of index `i`.
    pub fn state(&self, i: usize) -> AgeState {
        match i {
            i if i <= self.oldest => AgeState::Age(i),
            i if i == self.oldest + 1 => AgeState::Stale,
            i => AgeState::Waiting(i - self.oldest - 2),
        }
    }

    fn age_index(&self, age: usize) -> usize {
        age.min(self.oldest + 1)
    }

    /// The index of waiting at sample t: like a packet t + 1 samples old
    /// once that age could not be applied anyway.
    fn waiting_index(&self, t: usize) -> usize {
        if t < self.horizon {
            self.oldest + 2 + t
        } else {
            self.age_index(t + 1)
        }
    }

    /// What the compensator applies in state `i`.
    pub fn mode(&self, i: usize) -> Mode {
        match self.state(i) {
            AgeState::Age(a) if a <= self.horizon => Mode::Age(a),
            _ => Mode::Hold,
        }
    }

    /// How many packets younger than the newest may still arrive.
    fn candidates(&self, i: usize) -> usize {
        match self.state(i) {
            AgeState::Age(a) => a,
            AgeState::Stale => self.oldest + 1,
            AgeState::Waiting(t) => t + 1,
        }
    }

    /// The state that follows `i` when no packet arrives.
    fn silent_successor(&self, i: usize) -> usize {
        match self.state(i) {
            AgeState::Age(a) => self.age_index(a + 1),
            AgeState::Stale => i,
            AgeState::Waiting(t) => self.waiting_index(t + 1),
        }
    }

    /// `(next state, probability)` from state `i`, the probabilities summing to 1.
    pub fn transitions(&self, i: usize) -> Vec<(usize, f64)> {
        let reach = self.candidates(i).min(self.arrival.len() - 1);
        let mut next: Vec<(usize, f64)> = (0..=reach)
            .filter(|&m| self.arrival[m] > 0.0)
            .map(|m| (self.age_index(m), self.arrival[m]))
            .collect();
        next.push((self.silent_successor(i), self.silence[reach]));
        next
    }

    /// The states that lie on a cycle of the transitions: the others are
    /// passed at most once, so they add only zero eigenvalues to the
    /// second-moment operator (which is block triangular over the strongly
    /// connected components).
    pub fn cyclic_states(&self) -> Vec<usize> {
        let n = self.len();
        let next: Vec<Vec<usize>> = (0..n)
            .map(|i| {
                self.transitions(i)
                    .into_iter()
                    .filter(|&(_, p)| p > 0.0)
                    .map(|(j, _)| j)
                    .collect()
            })
            .collect();
        let mut previous = vec![Vec::new(); n];
        for (i, js) in next.iter().enumerate() {
            for &j in js {
                previous[j].push(i);
            }
        }
        // Kosaraju: the finishing order of a depth-first search, then the
        // components of the reversed graph in reverse finishing order.
        let mut order = Vec::with_capacity(n);
        let mut seen = vec![false; n];
        for root in 0..n {
            if seen[root] {
                continue;
            }
            seen[root] = true;
            let mut stack = vec![(root, 0)];
            while let Some((i, k)) = stack.pop() {
                if let Some(&j) = next[i].get(k) {
                    stack.push((i, k + 1));
                    if !seen[j] {
                        seen[j] = true;
                        stack.push((j, 0));
                    }
                } else {
                    order.push(i);
                }
            }
        }
        let mut component = vec![usize::MAX; n];
        let mut sizes = Vec::new();
        for &root in order.iter().rev() {
            if component[root] != usize::MAX {
                continue;
            }
            let id = sizes.len();
            component[root] = id;
            let mut size = 0;
            let mut stack = vec![root];
            while let Some(i) = stack.pop() {
                size += 1;
                for &j in &previous[i] {
                    if component[j] == usize::MAX {
                        component[j] = id;
                        stack.push(j);
                    }
                }
            }
            sizes.push(size);
        }
        (0..n)
            .filter(|&i| sizes[component[i]] > 1 || next[i].contains(&i))
            .collect()
    }

    /// The distribution of the state at sample 0.
    pub fn initial(&self) -> Vec<f64> {
        let mut p = vec![0.0; self.len()];
        p[self.age_index(0)] += self.arrival[0];
        p[self.waiting_index(0)] += 1.0 - self.arrival[0];
        p
    }

    /// One step of the chain applied to per-state items: `out_j =
    /// Σ_i p_ij item_i`, where `add(out, item, p)` does `out += p item`.
    /// The arrivals share one suffix sum over the candidate counts.
    fn propagate<T: Clone>(&self, items: &[T], zero: &T, add: impl Fn(&mut T, &T, f64)) -> Vec<T> {
        let n = self.len();
        let reach = self.arrival.len() - 1;
        // by_reach[c]: the sum of the items whose states reach ages 0..=c.
        let mut by_reach = vec![zero.clone(); reach + 1];
        let mut out = vec![zero.clone(); n];
        for (i, item) in items.iter().enumerate() {
            let c = self.candidates(i).min(reach);
            add(&mut by_reach[c], item, 1.0);
            add(&mut out[self.silent_successor(i)], item, self.silence[c]);
        }
        let mut suffix = zero.clone();
        for m in (0..=reach).rev() {
            add(&mut suffix, &by_reach[m], 1.0);
            if self.arrival[m] > 0.0 {
                add(&mut out[self.age_index(m)], &suffix, self.arrival[m]);
            }
        }
        out
    }
}

/// A matrix kept as its nonzero entries, row by row: the loop's maps are
/// shifts but for a few rows, so products cost O(n) per column, not O(n²).
#[derive(Clone, Debug)]
struct SparseMatrix {
    rows: Vec<Vec<(usize, f64)>>,
}

impl SparseMatrix {
    fn new(m: &DMatrix<f64>) -> Self {
        SparseMatrix {
            rows: m
                .row_iter()
                .map(|r| {
                    r.iter()
                        .enumerate()
                        .filter(|(_, v)| **v != 0.0)
                        .map(|(c, v)| (c, *v))
                        .collect()
                })
                .collect(),
        }
    }

    fn times(&self, x: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.rows.len(),
            self.rows
                .iter()
                .map(|r| r.iter().map(|&(c, v)| v * x[c]).sum()),
        )
    }

    /// `Q Mᵀ`, column r of it being `Σ_c M_rc Q_{:,c}`.
    fn right_transposed(&self, q: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = DMatrix::zeros(q.nrows(), self.rows.len());
        for (r, row) in self.rows.iter().enumerate() {
            let mut column = out.column_mut(r);
            for &(c, v) in row {
                column.axpy(v, &q.column(c), 1.0);
            }
        }
        out
    }

    /// `M Q Mᵀ` for a symmetric Q: `((Q Mᵀ)ᵀ Mᵀ)`.
    fn congruence(&self, q: &DMatrix<f64>) -> DMatrix<f64> {
        self.right_transposed(&self.right_transposed(q).transpose())
    }
}

/// The per-sample moments of the loop's signals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Moments {
    /// E[y(t)], the plant output.
    pub y_mean: Vec<f64>,
    /// E[y(t)²].
    pub y_square: Vec<f64>,
    /// E[u(t)], the applied control.
    pub u_mean: Vec<f64>,
    /// E[u(t)²].
    pub u_square: Vec<f64>,
}

impl Moments {
    /// Keeps the first `samples` samples.
    pub fn truncate(&mut self, samples: usize) {
        for v in [
            &mut self.y_mean,
            &mut self.y_square,
            &mut self.u_mean,
            &mut self.u_square,
        ] {
            v.truncate(samples);
        }
    }

    /// The standard deviation of y(t) (0 where rounding makes the variance negative).
    pub fn y_std(&self) -> Vec<f64> {
        std_of(&self.y_mean, &self.y_square)
    }

    /// The standard deviation of u(t).
    pub fn u_std(&self) -> Vec<f64> {
        std_of(&self.u_mean, &self.u_square)
    }
}

/// `out += p x`, in place.
fn add_scaled(out: &mut DMatrix<f64>, x: &DMatrix<f64>, p: f64) {
    out.zip_apply(x, |o, v| *o += p * v);
}

fn std_of(mean: &[f64], square: &[f64]) -> Vec<f64> {
    mean.iter()
        .zip(square)
        .map(|(m, s)| (s - m * m).max(0.0).sqrt())
        .collect()
}

/// The mean-square radius found by power iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanSquareRadius {
    /// The square root of the second-moment operator's spectral radius.
    pub radius: f64,
    /// Applications of the operator.
    pub iterations: usize,
    /// The relative residual `|T v - θ v| / |θ|` of the Perron Ritz pair
    /// (below the tolerance when it settled).
    pub residual: f64,
}

/// The loop of a [`LoopModel`] under random forward delays: a Markov jump
/// linear system over the states of an [`AgeChain`].
#[derive(Clone, Debug)]
pub struct MarkovLoop {
    model: LoopModel,
    chain: AgeChain,
    /// `maps[a]` for ages `0..=N`, `maps[N + 1]` the hold.
    maps: Vec<SparseMatrix>,
    /// The applied control u(t) as a functional of x(t), per map.
    controls: Vec<DVector<f64>>,
    /// The variance the plant noise adds to y(t+1) each sample.
    noise_variance: f64,
    x0: DVector<f64>,
}

impl MarkovLoop {
    /// The loop of `model` (ages up to the horizon N), its packets delayed
    /// by `delays`, with plant noise of variance `noise_variance` entering
    /// y(t+1) and the state `x0` at sample 0.
    ///
    /// `horizon` is the oldest age the compensator applies: N, or for a
    /// compensator without compensation every age the model holds.
    ///
    /// # Panics
    /// If `model` does not hold every age up to `horizon`.
    pub fn new(
        model: &LoopModel,
        horizon: usize,
        delays: &DelayDistribution,
        noise_variance: f64,
        x0: DVector<f64>,
    ) -> Self {
        assert_eq!(model.max_age(), horizon, "the model holds the ages 0..=N");
        let modes = (0..=horizon).map(Mode::Age).chain([Mode::Hold]);
        let (maps, controls) = modes
            .map(|mode| {
                let m = model.matrix(mode);
                (
                    SparseMatrix::new(m),
                    m.row(model.applied_index()).transpose(),
                )
            })
            .unzip();
        MarkovLoop {
            model: model.clone(),
            chain: AgeChain::new(delays, horizon),
            maps,
            controls,
            noise_variance,
            x0,
        }
    }

    /// The chain of the applied packet's ages.
    pub fn chain(&self) -> &AgeChain {
        &self.chain
    }

    fn map_index(&self, state: usize) -> usize {
        match self.chain.mode(state) {
            Mode::Age(a) => a,
            Mode::Hold => self.maps.len() - 1,
        }
    }

    /// The exact moments of y(t) and u(t) for `t = 0..samples`, with the
    /// reference's shares of the packets `references` (from
    /// [`reference_packets`](super::exact::reference_packets); empty for
    /// a reference of 0). With the input `b_j(t)` of mode j,
    ///
    /// ```text
    /// q_j(t+1) = Σ_i p_ij (M_i q_i + π_i b_i)
    /// Q_j(t+1) = Σ_i p_ij (M_i Q_i M_iᵀ + M_i q_i b_iᵀ + b_i q_iᵀ M_iᵀ + π_i (b_i b_iᵀ + σ² e_0 e_0ᵀ))
    /// ```
    ///
    /// # Panics
    /// If `references` is neither empty nor `samples` long.
    pub fn moments(&self, samples: usize, references: &[Vec<f64>]) -> Moments {
        assert!(
            references.is_empty() || references.len() >= samples,
            "a reference packet per sample"
        );
        let n = self.x0.len();
        let states = self.chain.len();
        let mut pi = self.chain.initial();
        let mut q: Vec<DVector<f64>> = pi.iter().map(|p| &self.x0 * *p).collect();
        let outer = &self.x0 * self.x0.transpose();
        let mut qq: Vec<DMatrix<f64>> = pi.iter().map(|p| &outer * *p).collect();
        let mut moments = Moments::default();
        let zero_v = DVector::zeros(n);
        let zero_m = DMatrix::zeros(n, n);
        let applied = self.model.applied_index();
        for t in 0..samples {
            let inputs: Vec<DVector<f64>> = (0..states)
                .map(|j| {
                    let mode = self.chain.mode(j);
                    let (own, now) = match (references.is_empty(), mode) {
                        (true, _) => (0.0, 0.0),
                        (false, Mode::Age(a)) if a <= t => (
                            references[t][0],
                            references[t - a][self.model.applied_element(a)],
                        ),
                        (false, _) => (references[t][0], 0.0),
                    };
                    self.model.input(mode, own, now)
                })
                .collect();
            let mut sums = [0.0; 4];
            for j in 0..states {
                let c = &self.controls[self.map_index(j)];
                let beta = inputs[j][applied];
                let cq = c.dot(&q[j]);
                sums[0] += q[j][0];
                sums[1] += qq[j][(0, 0)];
                sums[2] += cq + pi[j] * beta;
                sums[3] += (c.transpose() * &qq[j] * c)[0] + 2.0 * beta * cq + pi[j] * beta * beta;
            }
            moments.y_mean.push(sums[0]);
            moments.y_square.push(sums[1]);
            moments.u_mean.push(sums[2]);
            moments.u_square.push(sums[3]);
            let mapped: Vec<DVector<f64>> = (0..states)
                .map(|j| self.maps[self.map_index(j)].times(&q[j]))
                .collect();
            let congruent: Vec<DMatrix<f64>> = (0..states)
                .map(|j| {
                    if pi[j] == 0.0 {
                        // Not reached yet: every moment of the state is 0.
                        return zero_m.clone();
                    }
                    let mut m = self.maps[self.map_index(j)].congruence(&qq[j]);
                    // M q bᵀ + b qᵀ Mᵀ + π b bᵀ, b nonzero in a few entries.
                    let (mq, b) = (&mapped[j], &inputs[j]);
                    let nonzero: Vec<(usize, f64)> = b
                        .iter()
                        .copied()
                        .enumerate()
                        .filter(|(_, v)| *v != 0.0)
                        .collect();
                    for &(k, bk) in &nonzero {
                        m.column_mut(k).axpy(bk, mq, 1.0);
                        for (c, v) in mq.iter().enumerate() {
                            m[(k, c)] += bk * v;
                        }
                        for &(l, bl) in &nonzero {
                            m[(k, l)] += pi[j] * bk * bl;
                        }
                    }
                    m[(0, 0)] += pi[j] * self.noise_variance;
                    m
                })
                .collect();
            let means: Vec<DVector<f64>> = (0..states)
                .map(|j| &mapped[j] + &inputs[j] * pi[j])
                .collect();
            q = self
                .chain
                .propagate(&means, &zero_v, |o, x, p| o.axpy(p, x, 1.0));
            qq = self.chain.propagate(&congruent, &zero_m, add_scaled);
            pi = self.chain.propagate(&pi, &0.0, |o, x, p| *o += p * x);
        }
        moments
    }

    /// The second-moment operator on the stacked `Q_j` (column-major,
    /// `n²` values per state): `T(Q)_j = Σ_i p_ij M_i Q_i M_iᵀ`, for
    /// symmetric `Q_i`.
    ///
    /// `stacked` holds the states `states` only (the others are zero) and
    /// so does the result, each matrix packed by [`pack`].
    fn second_moment_operator(&self, states: &[usize], stacked: &[f64]) -> Vec<f64> {
        let n = self.x0.len();
        let zero = DMatrix::zeros(n, n);
        let mut congruent = vec![zero.clone(); self.chain.len()];
        for (&j, q) in states.iter().zip(stacked.chunks(packed_len(n))) {
            congruent[j] = self.maps[self.map_index(j)].congruence(&unpack(n, q));
        }
        let out = self.chain.propagate(&congruent, &zero, add_scaled);
        let mut packed = Vec::with_capacity(states.len() * packed_len(n));
        for &j in states {
            pack(&out[j], &mut packed);
        }
        packed
    }

    /// The mean-square radius: the square root of the second-moment
    /// operator's spectral radius, the largest real Ritz value of a Krylov
    /// space of [`KRYLOV_DIM`] vectors, started from `Q_j = I` after
    /// [`SMOOTHING_STEPS`] power steps and restarted from the Ritz vector
    /// of its largest real Ritz value until that pair's relative residual
    /// is below `tolerance`, at most `max_restarts` times.
    ///
    /// The operator maps the positive semi-definite cone into itself, so
    /// its spectral radius is an eigenvalue; but a pair of complex poles
    /// λ gives it the eigenvalues λ² and λ̄² of the same modulus, on which
    /// plain power iteration never settles. The Krylov space holds them
    /// all.
    pub fn mean_square_radius(&self, tolerance: f64, max_restarts: usize) -> MeanSquareRadius {
        let n = self.x0.len();
        let identity = DMatrix::<f64>::identity(n, n);
        // The operator restricted to the states on cycles has the same
        // nonzero spectrum.
        let states = self.chain.cyclic_states();
        let mut start = Vec::with_capacity(states.len() * packed_len(n));
        for _ in &states {
            pack(&identity, &mut start);
        }
        let mut result = MeanSquareRadius {
            radius: f64::NAN,
            iterations: 0,
            residual: f64::INFINITY,
        };
        for _ in 0..SMOOTHING_STEPS {
            start = self.second_moment_operator(&states, &start);
            result.iterations += 1;
            if !normalize(&mut start) {
                // Nilpotent: every moment vanishes.
                result.radius = 0.0;
                result.residual = 0.0;
                return result;
            }
        }
        for _ in 0..max_restarts.max(1) {
            let ritz = self.ritz(&states, &start);
            result.iterations += ritz.size;
            result.radius = ritz.perron.max(0.0).sqrt();
            result.residual = ritz.residual;
            if ritz.residual < tolerance {
                break;
            }
            start = ritz.vector;
        }
        result
    }

    /// The Arnoldi process from `start` (unit norm): its largest real Ritz
    /// value (the Perron eigenvalue's approximation), with its Ritz vector
    /// and residual. Not the largest modulus: the operator is far from
    /// normal, and Ritz values lie in its field of values, which reaches
    /// beyond its spectrum.
    fn ritz(&self, states: &[usize], start: &[f64]) -> Ritz {
        let mut basis = vec![start.to_vec()];
        let mut h = DMatrix::<f64>::zeros(KRYLOV_DIM + 1, KRYLOV_DIM);
        let mut size = KRYLOV_DIM;
        for k in 0..KRYLOV_DIM {
            let mut w = self.second_moment_operator(states, &basis[k]);
            // Modified Gram-Schmidt, again when the vector lost most of its
            // norm to it (cancellation: "twice is enough").
            let before = dot(&w, &w).sqrt();
            for pass in 0..2 {
                for (i, v) in basis.iter().enumerate() {
                    let c = dot(&w, v);
                    h[(i, k)] += c;
                    w.iter_mut().zip(v).for_each(|(x, y)| *x -= c * y);
                }
                if pass == 0 && dot(&w, &w).sqrt() > 0.5 * before {
                    break;
                }
            }
            let norm = dot(&w, &w).sqrt();
            h[(k + 1, k)] = norm;
            if norm <= 1e-14 * h.column(k).norm() || !normalize(&mut w) {
                // The space is invariant: its Ritz values are eigenvalues.
                h[(k + 1, k)] = 0.0;
                size = k + 1;
                break;
            }
            basis.push(w);
        }
        let square = h.view((0, 0), (size, size)).into_owned();
        let eigenvalues = nalgebra::Schur::new(square.clone()).complex_eigenvalues();
        let perron = eigenvalues
            .iter()
            .filter(|z| z.im.abs() <= 1e-9 * z.norm())
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        // Its Ritz vector: the null vector of H - θI, the right singular
        // vector of the smallest singular value.
        let shifted = &square - DMatrix::identity(size, size) * perron;
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.expect("the right singular vectors");
        let smallest = (0..size)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .expect("a nonempty space");
        let y = v_t.row(smallest);
        let mut vector = vec![0.0; start.len()];
        for (v, c) in basis.iter().zip(y.iter()) {
            vector.iter_mut().zip(v).for_each(|(x, b)| *x += c * b);
        }
        normalize(&mut vector);
        Ritz {
            perron,
            residual: (h[(size, size - 1)] * y[size - 1]).abs() / perron.abs(),
            vector,
            size,
        }
    }
}

/// A Ritz pair of the second-moment operator.
struct Ritz {
    /// The largest real Ritz value.
    perron: f64,
    /// The Perron pair's relative residual.
    residual: f64,
    vector: Vec<f64>,
    /// The Krylov space's dimension.
    size: usize,
}

/// The relative residual at which the mean-square radius is taken: the
/// Perron eigenvalue is then good to about 1e-8, the figure printed to six
/// digits.
pub const RADIUS_TOLERANCE: f64 = 1e-7;

/// The Krylov space of the mean-square radius.
pub const KRYLOV_DIM: usize = 40;

/// Power steps before the first Krylov space: they damp the small
/// eigenvalues so that the space is spent on the large ones.
pub const SMOOTHING_STEPS: usize = 40;

/// The values a packed symmetric n x n matrix takes.
fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Appends the upper triangle of the symmetric `m`, column by column, the
/// entries off the diagonal times √2: the Euclidean inner product of two
/// packed matrices is then their Frobenius inner product, so the operator
/// keeps its spectrum on the half as many values.
fn pack(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    for c in 0..m.ncols() {
        for r in 0..c {
            out.push(m[(r, c)] * std::f64::consts::SQRT_2);
        }
        out.push(m[(c, c)]);
    }
}

/// The symmetric matrix of [`pack`]'s values.
fn unpack(n: usize, packed: &[f64]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut values = packed.iter();
    for c in 0..n {
        for r in 0..c {
            let v = values.next().expect("a packed matrix") / std::f64::consts::SQRT_2;
            m[(r, c)] = v;
            m[(c, r)] = v;
        }
        m[(c, c)] = *values.next().expect("a packed matrix");
    }
    m
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Scales `v` to unit norm; false when it is zero or not finite.
fn normalize(v: &mut [f64]) -> bool {
    let norm = dot(v, v).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return false;
    }
    v.iter_mut().for_each(|x| *x /= norm);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::examples::{dc_motor, pendulum};
    use crate::network::{Channel, DelayLaw, Packet};
    use crate::packet::WIDTH;
    use crate::rng::{SplitMix64, standard_normal};
    use crate::stability::switched::spectral_radius;

    /// The age of the newest packet the compensator holds at each sample,
    /// `None` before the first, from the channel itself.
    fn channel_ages(law: DelayLaw, drop: f64, seed: i64, samples: i64) -> Vec<Option<usize>> {
        let mut channel = Channel::new(law, drop, seed).unwrap();
        let mut newest = -1i64;
        (0..samples)
            .map(|t| {
                let values = [0.0];
                let packet = Some(Packet {
                    stamp: t,
                    values: &values,
                });
                let mut out = [0.0; WIDTH];
                let delivery = channel.evaluate(packet, &mut out);
                channel.commit(packet);
                if delivery.arrived {
                    newest = newest.max(delivery.stamp);
                }
                (newest >= 0).then(|| (t - newest) as usize)
            })
            .collect()
    }

    fn state_of(chain: &AgeChain, t: usize, age: Option<usize>) -> usize {
        match age {
            Some(a) => chain.age_index(a),
            None => chain.waiting_index(t),
        }
    }

    #[test]
    fn transitions_are_the_frequencies_of_the_channel() {
        // Uniform delays with drops: the chain's probabilities against
        // the counted transitions of 200,000 samples of the real channel.
        let (min, max, drop) = (1, 4, 0.2);
        let chain = AgeChain::new(&DelayDistribution::uniform(min, max, drop).unwrap(), 3);
        let ages = channel_ages(
            DelayLaw::uniform(min as i64, max as i64).unwrap(),
            drop,
            7,
            200_000,
        );
        let mut counts = vec![vec![0usize; chain.len()]; chain.len()];
        for t in 0..ages.len() - 1 {
            let (i, j) = (
                state_of(&chain, t, ages[t]),
                state_of(&chain, t + 1, ages[t + 1]),
            );
            counts[i][j] += 1;
        }
        let mut checked = 0;
        for (i, row) in counts.iter().enumerate() {
            let total: usize = row.iter().sum();
            let expected = chain.transitions(i);
            assert!((expected.iter().map(|e| e.1).sum::<f64>() - 1.0).abs() < 1e-12);
            if total < 5000 {
                continue;
            }
            for (j, &count) in row.iter().enumerate() {
                let p: f64 = expected.iter().filter(|e| e.0 == j).map(|e| e.1).sum();
                let observed = count as f64 / total as f64;
                let sigma = (p * (1.0 - p) / total as f64).sqrt();
                assert!(
                    (observed - p).abs() <= 5.0 * sigma + 1e-12,
                    "{:?} -> {:?}: {observed} counted, {p} expected",
                    chain.state(i),
                    chain.state(j)
                );
            }
            checked += 1;
        }
        assert!(checked >= 5, "only {checked} states visited often");
    }

    #[test]
    fn the_first_samples_wait_for_the_first_packet() {
        // Constant delay 2: two samples of waiting, then age 2 for ever.
        let chain = AgeChain::new(&DelayDistribution::uniform(2, 2, 0.0).unwrap(), 3);
        let mut p = chain.initial();
        let mut states = Vec::new();
        for _ in 0..5 {
            let (i, _) = p.iter().enumerate().find(|(_, v)| **v == 1.0).unwrap();
            states.push(chain.state(i));
            p = chain.propagate(&p, &0.0, |o, x, w| *o += w * x);
        }
        use AgeState::*;
        assert_eq!(states, [Waiting(0), Waiting(1), Age(2), Age(2), Age(2)]);
    }

    #[test]
    fn a_constant_delay_has_the_radius_of_its_map() {
        let design = pendulum(3, 1);
        let model = LoopModel::new(&design, 1, 3);
        for k in 0..=3 {
            let delays = DelayDistribution::uniform(k, k, 0.0).unwrap();
            let markov = MarkovLoop::new(&model, 3, &delays, 0.0, model.initial_state(0.0));
            let found = markov.mean_square_radius(1e-10, 50);
            assert!(found.residual < 1e-10, "{found:?}");
            assert!(found.residual < 1e-10, "k = {k}: {found:?}");
            let expected = spectral_radius(model.matrix(Mode::Age(k)));
            assert!(
                (found.radius - expected).abs() < 1e-6 * expected,
                "k = {k}: {found:?}, spectral radius {expected}"
            );
        }
    }

    /// The second-moment operator as one dense matrix of Kronecker
    /// products, `Σ p_ij (M_i ⊗ M_i)` in block (j, i).
    fn kronecker_radius(markov: &MarkovLoop, model: &LoopModel) -> f64 {
        let chain = markov.chain();
        let n = model.dim();
        let mut big = DMatrix::<f64>::zeros(chain.len() * n * n, chain.len() * n * n);
        for i in 0..chain.len() {
            let m = model.matrix(chain.mode(i));
            let k = m.kronecker(m);
            for (j, p) in chain.transitions(i) {
                let mut block = big.view_mut((j * n * n, i * n * n), (n * n, n * n));
                block += &k * p;
            }
        }
        spectral_radius(&big).sqrt()
    }

    #[test]
    fn the_radius_is_that_of_the_kronecker_form() {
        // Example 1 with N = 0, delays 0..=1 and drops: three states (age
        // 0, then holding), small enough for a dense eigenvalue solver.
        let design = dc_motor(0, 0);
        let model = LoopModel::new(&design, 0, 0);
        let delays = DelayDistribution::uniform(0, 1, 0.3).unwrap();
        let markov = MarkovLoop::new(&model, 0, &delays, 0.0, model.initial_state(0.0));
        assert_eq!((markov.chain().len(), model.dim()), (3, 10));
        let found = markov.mean_square_radius(1e-10, 50);
        assert!(found.residual < 1e-10, "{found:?}");
        let expected = kronecker_radius(&markov, &model);
        assert!(
            (found.radius - expected).abs() < 1e-6 * expected,
            "{found:?}, Kronecker form {expected}"
        );
    }

    #[test]
    fn moments_are_the_averages_of_simulated_loops() {
        // Example 1 with N = 4, delays 0..=6 with drops (starved samples),
        // plant noise and y(0) = 1: the exact moments against 4,000 loops
        // whose ages come from the channel itself.
        let (horizon, f) = (4usize, 1usize);
        let design = dc_motor(horizon as i64, f as i64);
        let model = LoopModel::new(&design, f, horizon);
        let (sigma, drop, samples) = (0.05, 0.1, 40usize);
        let a0 = design.a().coeff(0);
        let delays = DelayDistribution::uniform(0, 6, drop).unwrap();
        let x0 = model.initial_state(1.0);
        let markov = MarkovLoop::new(&model, horizon, &delays, (sigma / a0).powi(2), x0.clone());
        let exact = markov.moments(samples, &[]);
        let trials = 4000;
        // Per sample: Σy, Σy², Σy⁴, Σu, Σu², Σu⁴.
        let mut sums = vec![[0.0; 6]; samples];
        let mut seeds = SplitMix64::new(3);
        for trial in 0..trials {
            let seed = seeds.next_u64() as i64;
            let ages = channel_ages(DelayLaw::uniform(0, 6).unwrap(), drop, seed, samples as i64);
            let mut x = x0.clone();
            for (t, sum) in sums.iter_mut().enumerate() {
                let mode = match ages[t] {
                    Some(a) if a <= horizon => Mode::Age(a),
                    _ => Mode::Hold,
                };
                let next = model.matrix(mode) * &x;
                let (y, u) = (LoopModel::output(&x), next[model.applied_index()]);
                for (k, v) in [y, u].into_iter().enumerate() {
                    sum[3 * k] += v;
                    sum[3 * k + 1] += v * v;
                    sum[3 * k + 2] += v.powi(4);
                }
                x = next;
                x[0] += sigma / a0 * standard_normal(seed ^ trial, t as i64 + 1);
            }
        }
        // 156 comparisons at 4.8 standard errors each: a false alarm has a
        // probability below 1e-3 (Bonferroni).
        let n = trials as f64;
        for (t, sum) in sums.iter().enumerate().skip(1) {
            let exact = [
                ("y", exact.y_mean[t], exact.y_square[t]),
                ("u", exact.u_mean[t], exact.u_square[t]),
            ];
            for (k, (name, exact_mean, exact_square)) in exact.into_iter().enumerate() {
                let [mean, square, fourth] = [0, 1, 2].map(|i| sum[3 * k + i] / n);
                let mean_error = ((square - mean * mean).max(0.0) / n).sqrt();
                assert!(
                    (mean - exact_mean).abs() <= 4.8 * mean_error + 1e-12,
                    "t = {t}: E[{name}] {mean} simulated, {exact_mean} exact"
                );
                let square_error = ((fourth - square * square).max(0.0) / n).sqrt();
                assert!(
                    (square - exact_square).abs() <= 4.8 * square_error + 1e-12,
                    "t = {t}: E[{name}²] {square} simulated, {exact_square} exact"
                );
            }
        }
    }
}
