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
use super::shift_map::{ShiftMap, axpy, pack, packed_len, unpack};
use crate::generator::ParameterError;
use nalgebra::{DMatrix, DVector};

/// The delay of each packet in samples: `P(τ = k)` for `k = 0, 1, ...`;
/// the mass missing from 1 is lost.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayDistribution {
    mass: Vec<f64>,
    /// `1 - Σ mass`, 0 when that is rounding (below 1e-12).
    lost: f64,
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
        // Six delays of mass 1/6 sum to 1 - 1e-16: no packet is lost.
        let lost = if 1.0 - total <= 1e-12 {
            0.0
        } else {
            1.0 - total
        };
        Ok(DelayDistribution { mass, lost })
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
        self.lost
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
        let last = self.mass.len().saturating_sub(1);
        self.mass
            .iter()
            .enumerate()
            .map(|(l, &p)| {
                let g = if l == last && self.lost == 0.0 {
                    // Whatever rounding left: the last delay takes it all.
                    1.0
                } else if survival > 0.0 {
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
    /// `reaching[c]`: the states from which exactly the ages 0..=c may
    /// still arrive (c capped at the longest delay).
    reaching: Vec<Vec<usize>>,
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
        let mut chain = AgeChain {
            horizon,
            oldest: horizon.max(delays.longest()),
            reaching: vec![Vec::new(); arrival.len()],
            arrival,
            silence,
        };
        for i in 0..chain.len() {
            let c = chain.reach(i);
            chain.reaching[c].push(i);
        }
        chain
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

    /// The candidates of state `i` that have a delay's mass.
    fn reach(&self, i: usize) -> usize {
        self.candidates(i).min(self.arrival.len() - 1)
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
        let reach = self.reach(i);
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

    /// One step of the chain applied to per-state items of `width` values
    /// each, `items` and `out` holding one after the other: `out_j = Σ_i
    /// p_ij item_i`. A new age m has the same probability from every state
    /// that can reach it, so the arrivals share one suffix sum over the
    /// states by reach, held in `suffix`: each step costs `O(states ·
    /// width)`, not `O(states² · width)`. The items of the states marked
    /// in `zero` are known to be zero and skipped.
    fn propagate(
        &self,
        items: &[f64],
        width: usize,
        zero: &[bool],
        out: &mut [f64],
        suffix: &mut Vec<f64>,
    ) {
        let item = |i: usize| &items[i * width..(i + 1) * width];
        suffix.clear();
        suffix.resize(width, 0.0);
        out.fill(0.0);
        for m in (0..self.reaching.len()).rev() {
            for &i in self.reaching[m].iter().filter(|&&i| !zero[i]) {
                axpy(1.0, item(i), suffix);
                let s = self.silent_successor(i);
                axpy(
                    self.silence[m],
                    item(i),
                    &mut out[s * width..(s + 1) * width],
                );
            }
            if self.arrival[m] > 0.0 {
                let j = self.age_index(m);
                axpy(
                    self.arrival[m],
                    suffix,
                    &mut out[j * width..(j + 1) * width],
                );
            }
        }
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
/// linear system over the states of an [`AgeChain`], or with random
/// measurement ages over the pairs of states of two independent chains.
#[derive(Clone, Debug)]
pub struct MarkovLoop {
    model: LoopModel,
    chain: AgeChain,
    /// The chain of the generator's newest measurement's age, when random.
    measurements: Option<AgeChain>,
    /// `maps[m (N + 2) + a]` for measurement map m, ages `a = 0..=N`,
    /// `a = N + 1` the hold.
    maps: Vec<ShiftMap>,
    /// The map of each (measurement state, packet state) pair, the packet
    /// state innermost.
    state_maps: Vec<usize>,
    /// The variance the plant noise adds to y(t+1) each sample.
    noise_variance: f64,
    x0: DVector<f64>,
}

/// The buffers of the second-moment operator, allocated once per use.
struct Workspace {
    /// One packed matrix per chain state (zero off the cyclic states).
    items: Vec<f64>,
    propagated: Vec<f64>,
    /// Between the two chains' steps.
    between: Vec<f64>,
    full: Vec<f64>,
    image: Vec<f64>,
    w: Vec<f64>,
    scratch: Vec<f64>,
    /// The states off every cycle, whose items stay zero.
    acyclic: Vec<bool>,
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
        Self::build(model, horizon, delays, None, noise_variance, x0)
    }

    /// As [`MarkovLoop::new`], the measurements reaching the generator
    /// with the independent delays `measurement_delays`: `model` from
    /// [`LoopModel::with_measurement_ages`] with a map for every age from
    /// f (which ages below f share) up to the oldest B tracked, at least
    /// the longest delay. When measurements are lost the age is unbounded:
    /// ages beyond B (the chain's stale state) take B's map, which is
    /// exact while the chance of an older newest measurement, at most
    /// `p^(B - D + 1)` per sample (every packet of the last B - D + 1
    /// samples lost, D the longest delay), is negligible.
    ///
    /// # Panics
    /// As [`MarkovLoop::new`]; if B is below the longest delay or an age
    /// the chain reaches has no map.
    pub fn with_measurements(
        model: &LoopModel,
        horizon: usize,
        delays: &DelayDistribution,
        measurement_delays: &DelayDistribution,
        noise_variance: f64,
        x0: DVector<f64>,
    ) -> Self {
        let oldest = model.measurement_ages().last().copied().unwrap_or(0);
        assert!(
            oldest >= measurement_delays.longest(),
            "the measurement ages reach the longest delay"
        );
        let chain = AgeChain::new(measurement_delays, oldest);
        Self::build(model, horizon, delays, Some(chain), noise_variance, x0)
    }

    fn build(
        model: &LoopModel,
        horizon: usize,
        delays: &DelayDistribution,
        measurements: Option<AgeChain>,
        noise_variance: f64,
        x0: DVector<f64>,
    ) -> Self {
        assert_eq!(model.max_age(), horizon, "the model holds the ages 0..=N");
        let measured = model.measurement_ages();
        let maps = (0..measured.len())
            .flat_map(|m| {
                (0..=horizon)
                    .map(Mode::Age)
                    .chain([Mode::Hold])
                    .map(move |mode| ShiftMap::new(model.matrix_measured(mode, m)))
            })
            .collect();
        let chain = AgeChain::new(delays, horizon);
        // The map of each measurement state: the age of the newest
        // measurement (none yet at sample t: y up to -1, 0, is known).
        let measurement_maps: Vec<usize> = match &measurements {
            None => vec![0],
            Some(ages) => (0..ages.len())
                .map(|i| {
                    let age = match ages.state(i) {
                        AgeState::Age(b) => b,
                        AgeState::Waiting(t) => t + 1,
                        // Older than B: B's map (see above).
                        AgeState::Stale => measured[measured.len() - 1],
                    };
                    let age = age.max(measured[0]);
                    measured
                        .iter()
                        .position(|&m| m == age)
                        .unwrap_or_else(|| panic!("no map for the measurement age {age}"))
                })
                .collect(),
        };
        let packet_maps: Vec<usize> = (0..chain.len())
            .map(|i| match chain.mode(i) {
                Mode::Age(a) => a,
                Mode::Hold => horizon + 1,
            })
            .collect();
        let state_maps = measurement_maps
            .iter()
            .flat_map(|&m| packet_maps.iter().map(move |&a| m * (horizon + 2) + a))
            .collect();
        MarkovLoop {
            model: model.clone(),
            chain,
            measurements,
            maps,
            state_maps,
            noise_variance,
            x0,
        }
    }

    /// The chain of the applied packet's ages.
    pub fn chain(&self) -> &AgeChain {
        &self.chain
    }

    /// The number of joint states: packet states times measurement states.
    pub fn states(&self) -> usize {
        self.chain.len() * self.measurements.as_ref().map_or(1, AgeChain::len)
    }

    /// The packet chain's state of joint state `state`.
    fn packet_state(&self, state: usize) -> usize {
        state % self.chain.len()
    }

    /// The distribution of the joint state at sample 0.
    fn initial(&self) -> Vec<f64> {
        let packets = self.chain.initial();
        match &self.measurements {
            None => packets,
            Some(ages) => ages
                .initial()
                .iter()
                .flat_map(|&p| packets.iter().map(move |&q| p * q))
                .collect(),
        }
    }

    /// The joint states on cycles: pairs of states on cycles of each chain
    /// (a pair returns after the least common multiple of their cycles).
    fn cyclic_states(&self) -> Vec<usize> {
        let packets = self.chain.cyclic_states();
        match &self.measurements {
            None => packets,
            Some(ages) => {
                let n = self.chain.len();
                ages.cyclic_states()
                    .into_iter()
                    .flat_map(|m| packets.iter().map(move |&i| m * n + i))
                    .collect()
            }
        }
    }

    /// One step of both chains on per-state items of `width` values:
    /// the packet chain within each measurement state, then the
    /// measurement chain over blocks of all packet states (independent
    /// chains: the transition is the product).
    fn propagate(
        &self,
        items: &[f64],
        width: usize,
        zero: &[bool],
        out: &mut [f64],
        suffix: &mut Vec<f64>,
        between: &mut Vec<f64>,
    ) {
        let Some(ages) = &self.measurements else {
            return self.chain.propagate(items, width, zero, out, suffix);
        };
        let n = self.chain.len();
        let block = n * width;
        between.resize(items.len(), 0.0);
        for ((from, to), zero) in items
            .chunks_exact(block)
            .zip(between.chunks_exact_mut(block))
            .zip(zero.chunks_exact(n))
        {
            self.chain.propagate(from, width, zero, to, suffix);
        }
        let blocks_zero: Vec<bool> = zero.chunks_exact(n).map(|z| z.iter().all(|&z| z)).collect();
        ages.propagate(between, block, &blocks_zero, out, suffix);
    }

    fn map_of(&self, state: usize) -> &ShiftMap {
        &self.maps[self.state_maps[state]]
    }

    /// The input `b_j(t)` of state j: the reference's share of the packets.
    fn input(&self, state: usize, t: usize, references: &[Vec<f64>]) -> DVector<f64> {
        let mode = self.chain.mode(self.packet_state(state));
        let (own, now) = match (references.is_empty(), mode) {
            (true, _) => (0.0, 0.0),
            (false, Mode::Age(a)) if a <= t => (
                references[t][0],
                references[t - a][self.model.applied_element(a)],
            ),
            (false, _) => (references[t][0], 0.0),
        };
        self.model.input(mode, own, now)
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
    /// Each sample costs `O(states · n (n + nnz_dense))`: the maps copy
    /// all but three rows.
    ///
    /// # Panics
    /// If `references` is neither empty nor `samples` long.
    pub fn moments(&self, samples: usize, references: &[Vec<f64>]) -> Moments {
        assert!(
            references.is_empty() || references.len() >= samples,
            "a reference packet per sample"
        );
        let n = self.x0.len();
        let nn = n * n;
        let states = self.states();
        let applied = self.model.applied_index();
        let mut pi = self.initial();
        let outer = &self.x0 * self.x0.transpose();
        let mut q = vec![0.0; states * n];
        let mut qq = vec![0.0; states * nn];
        for (j, p) in pi.iter().enumerate() {
            axpy(*p, self.x0.as_slice(), &mut q[j * n..(j + 1) * n]);
            axpy(*p, outer.as_slice(), &mut qq[j * nn..(j + 1) * nn]);
        }
        let (mut mapped, mut congruent) = (vec![0.0; states * n], vec![0.0; states * nn]);
        let mut w = self.congruence_scratch();
        let mut next_pi = vec![0.0; states];
        let (mut scratch, mut between) = (Vec::new(), Vec::new());
        let mut moments = Moments::default();
        for t in 0..samples {
            let mut sums = [0.0; 4];
            for j in 0..states {
                let (qj, qqj) = (&q[j * n..(j + 1) * n], &qq[j * nn..(j + 1) * nn]);
                let mq = &mut mapped[j * n..(j + 1) * n];
                let m = &mut congruent[j * nn..(j + 1) * nn];
                if pi[j] == 0.0 {
                    // Not reached yet: every moment of the state is 0.
                    mq.fill(0.0);
                    m.fill(0.0);
                    continue;
                }
                sums[0] += qj[0];
                sums[1] += qqj[0];
                let map = self.map_of(j);
                map.apply(qj, mq);
                map.congruence(qqj, &mut w, m);
                let b = self.input(j, t, references);
                // u(t) is the applied entry of x(t+1) before the input.
                let (beta, cq) = (b[applied], mq[applied]);
                sums[2] += cq + pi[j] * beta;
                sums[3] += m[applied * n + applied] + 2.0 * beta * cq + pi[j] * beta * beta;
                // M q bᵀ + b qᵀ Mᵀ + π b bᵀ, b nonzero in a few entries.
                let nonzero: Vec<(usize, f64)> = b
                    .iter()
                    .copied()
                    .enumerate()
                    .filter(|(_, v)| *v != 0.0)
                    .collect();
                // Each product is added to both of its entries: Q stays
                // symmetric to the last bit.
                for (i, &(k, bk)) in nonzero.iter().enumerate() {
                    for (c, v) in mq.iter().enumerate() {
                        m[k * n + c] += bk * v;
                        m[c * n + k] += bk * v;
                    }
                    for &(l, bl) in &nonzero[i..] {
                        let v = pi[j] * bk * bl;
                        m[l * n + k] += v;
                        if l != k {
                            m[k * n + l] += v;
                        }
                    }
                }
                m[0] += pi[j] * self.noise_variance;
                axpy(pi[j], b.as_slice(), mq);
            }
            moments.y_mean.push(sums[0]);
            moments.y_square.push(sums[1]);
            moments.u_mean.push(sums[2]);
            moments.u_square.push(sums[3]);
            let unreached: Vec<bool> = pi.iter().map(|p| *p == 0.0).collect();
            let (s, b) = (&mut scratch, &mut between);
            self.propagate(&mapped, n, &unreached, &mut q, s, b);
            self.propagate(&congruent, nn, &unreached, &mut qq, s, b);
            self.propagate(&pi, 1, &unreached, &mut next_pi, s, b);
            std::mem::swap(&mut pi, &mut next_pi);
        }
        moments
    }

    /// The scratch [`ShiftMap::congruence`] needs for any of the maps.
    fn congruence_scratch(&self) -> Vec<f64> {
        let dense = self.maps.iter().map(ShiftMap::dense_rows).max();
        vec![0.0; dense.unwrap_or(0) * self.x0.len()]
    }

    fn workspace(&self, cyclic: &[usize]) -> Workspace {
        let n = self.x0.len();
        let mut acyclic = vec![true; self.states()];
        cyclic.iter().for_each(|&i| acyclic[i] = false);
        let items = vec![0.0; self.states() * packed_len(n)];
        Workspace {
            between: Vec::new(),
            propagated: items.clone(),
            items,
            full: vec![0.0; n * n],
            image: vec![0.0; n * n],
            w: self.congruence_scratch(),
            scratch: Vec::new(),
            acyclic,
        }
    }

    /// The second-moment operator on the stacked `Q_j` of the states
    /// `states` (the others are zero), each packed by [`pack`]:
    /// `T(Q)_j = Σ_i p_ij M_i Q_i M_iᵀ`, into `out` for the same states.
    fn second_moment_operator(
        &self,
        work: &mut Workspace,
        states: &[usize],
        stacked: &[f64],
        out: &mut [f64],
    ) {
        let n = self.x0.len();
        let width = packed_len(n);
        for (&j, q) in states.iter().zip(stacked.chunks_exact(width)) {
            unpack(n, q, &mut work.full);
            self.map_of(j)
                .congruence(&work.full, &mut work.w, &mut work.image);
            pack(n, &work.image, &mut work.items[j * width..(j + 1) * width]);
        }
        self.propagate(
            &work.items,
            width,
            &work.acyclic,
            &mut work.propagated,
            &mut work.scratch,
            &mut work.between,
        );
        for (&j, o) in states.iter().zip(out.chunks_exact_mut(width)) {
            o.copy_from_slice(&work.propagated[j * width..(j + 1) * width]);
        }
    }

    /// The mean-square radius: the square root of the second-moment
    /// operator's spectral radius. From `Q_j = I`, rounds of
    /// [`POWER_STEPS`] power steps, each followed by an Arnoldi space of
    /// [`KRYLOV_DIM`] vectors from the current iterate; the largest real
    /// Ritz value is taken once its pair's relative residual is below
    /// `tolerance`, after at most `max_rounds` rounds.
    ///
    /// The operator maps the positive semi-definite cone into itself, so
    /// its spectral radius is an eigenvalue (Krein-Rutman); but a pair of
    /// complex poles λ gives it the eigenvalues λ² and λ̄² of the same
    /// modulus, on which plain power iteration never settles. The power
    /// steps damp the rest of the spectrum at the rate of its gap; the
    /// small Krylov space then holds the few eigenvalues of the largest
    /// moduli and tells them apart. Its cost is `(POWER_STEPS +
    /// KRYLOV_DIM)` applications and `KRYLOV_DIM²` inner products a round,
    /// both linear in the cyclic states times n².
    pub fn mean_square_radius(&self, tolerance: f64, max_rounds: usize) -> MeanSquareRadius {
        let n = self.x0.len();
        let width = packed_len(n);
        let identity = DMatrix::<f64>::identity(n, n);
        // The operator restricted to the states on cycles has the same
        // nonzero spectrum.
        let states = self.cyclic_states();
        let mut iterate = vec![0.0; states.len() * width];
        for chunk in iterate.chunks_exact_mut(width) {
            pack(n, identity.as_slice(), chunk);
        }
        normalize(&mut iterate);
        let mut work = self.workspace(&states);
        let mut next = iterate.clone();
        let mut result = MeanSquareRadius {
            radius: f64::NAN,
            iterations: 0,
            residual: f64::INFINITY,
        };
        for _ in 0..max_rounds.max(1) {
            for _ in 0..POWER_STEPS {
                self.second_moment_operator(&mut work, &states, &iterate, &mut next);
                std::mem::swap(&mut iterate, &mut next);
                result.iterations += 1;
                if !normalize(&mut iterate) {
                    if iterate.iter().all(|v| *v == 0.0) {
                        // Nilpotent: every moment vanishes.
                        result.radius = 0.0;
                        result.residual = 0.0;
                    }
                    // Else the operator overflowed: no radius (NaN).
                    return result;
                }
            }
            let ritz = self.ritz(&mut work, &states, &iterate);
            result.iterations += ritz.size;
            result.radius = ritz.perron.max(0.0).sqrt();
            result.residual = ritz.residual;
            if ritz.residual < tolerance {
                break;
            }
        }
        result
    }

    /// The Arnoldi process from `start` (unit norm): its largest real Ritz
    /// value (the Perron eigenvalue's approximation) and its pair's
    /// residual. Not the largest modulus: the operator is far from
    /// normal, and Ritz values lie in its field of values, which reaches
    /// beyond its spectrum.
    fn ritz(&self, work: &mut Workspace, states: &[usize], start: &[f64]) -> Ritz {
        let mut basis = vec![start.to_vec()];
        let mut h = DMatrix::<f64>::zeros(KRYLOV_DIM + 1, KRYLOV_DIM);
        let mut size = KRYLOV_DIM;
        for k in 0..KRYLOV_DIM {
            let mut w = vec![0.0; start.len()];
            self.second_moment_operator(work, states, &basis[k], &mut w);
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
        let failed = Ritz {
            perron: f64::NAN,
            residual: f64::INFINITY,
            size,
        };
        if square.iter().any(|v| !v.is_finite()) {
            // The operator overflowed: the QR iteration would not end.
            return failed;
        }
        let eigenvalues = nalgebra::Schur::new(square.clone()).complex_eigenvalues();
        let perron = eigenvalues
            .iter()
            .filter(|z| z.im.abs() <= 1e-9 * z.norm())
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        if !perron.is_finite() {
            // No real Ritz value yet: the space holds a complex pair only.
            return failed;
        }
        // Its Ritz vector's coordinates: the null vector of H - θI, the
        // right singular vector of the smallest singular value.
        let shifted = &square - DMatrix::identity(size, size) * perron;
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.expect("the right singular vectors");
        let smallest = (0..size)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .expect("a nonempty space");
        let y = v_t.row(smallest);
        Ritz {
            perron,
            residual: (h[(size, size - 1)] * y[size - 1]).abs() / perron.abs(),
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
    /// The Krylov space's dimension.
    size: usize,
}

/// The relative residual at which the mean-square radius is taken: the
/// Perron eigenvalue is then good to about 1e-8, the figure printed to six
/// digits.
pub const RADIUS_TOLERANCE: f64 = 1e-7;

/// The Krylov space of each round of the mean-square radius: room for
/// the few eigenvalues of the largest moduli that the power steps leave.
pub const KRYLOV_DIM: usize = 8;

/// Power steps of each round before its Krylov space.
pub const POWER_STEPS: usize = 40;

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
    fn rounding_loses_no_packet() {
        for max in 1..40 {
            let delays = DelayDistribution::uniform(0, max, 0.0).unwrap();
            assert_eq!(delays.probability_lost(), 0.0, "0..{max}");
            assert_eq!(delays.hazards().last(), Some(&1.0), "0..{max}");
        }
        let dropping = DelayDistribution::uniform(0, 5, 0.1).unwrap();
        assert!((dropping.probability_lost() - 0.1).abs() < 1e-15);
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
            let mut next = vec![0.0; p.len()];
            chain.propagate(&p, 1, &vec![false; p.len()], &mut next, &mut Vec::new());
            p = next;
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

    /// Example 1 with N = 4, f = 1 and a plant 30 % off the model (so that
    /// predicted and measured outputs differ), forward delays 0..=4.
    fn mismatched_example() -> (crate::generator::Design, super::super::exact::Plant) {
        let design = dc_motor(4, 1);
        let mut plant = super::super::exact::Plant::of(&design);
        plant.b =
            crate::poly::Poly::new(&plant.b.coeffs().iter().map(|b| b * 1.3).collect::<Vec<_>>());
        (design, plant)
    }

    #[test]
    fn a_constant_measurement_delay_as_a_chain_gives_the_constant_model() {
        // Measurements 3 samples late, as a (trivial) chain over the stored
        // windows' state, against the model that takes the delay 3 as
        // given: the same moments, the waiting samples included.
        let (design, plant) = mismatched_example();
        let forward = DelayDistribution::uniform(0, 4, 0.0).unwrap();
        let backward = DelayDistribution::uniform(3, 3, 0.0).unwrap();
        let constant = LoopModel::with_plant(&design, &plant, 3, 4, true);
        let windows = LoopModel::with_measurement_ages(&design, &plant, &[1, 2, 3], 4, true);
        let expected = MarkovLoop::new(&constant, 4, &forward, 1e-4, constant.initial_state(1.0))
            .moments(60, &[]);
        let chained = MarkovLoop::with_measurements(
            &windows,
            4,
            &forward,
            &backward,
            1e-4,
            windows.initial_state(1.0),
        );
        assert_eq!(chained.states(), chained.chain().len() * 8);
        let found = chained.moments(60, &[]);
        for (name, a, b) in [
            ("E[y]", &found.y_mean, &expected.y_mean),
            ("E[y²]", &found.y_square, &expected.y_square),
            ("E[u]", &found.u_mean, &expected.u_mean),
            ("E[u²]", &found.u_square, &expected.u_square),
        ] {
            for (t, (a, b)) in a.iter().zip(b).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-6),
                    "{name}, t = {t}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn moments_with_random_measurement_ages_are_the_averages_of_simulated_loops() {
        // Measurements delayed 0..=3 against f = 1, packets 0..=4: the
        // joint chain's moments against 4,000 loops whose ages both come
        // from the channels themselves, with plant noise; then with 20 % of
        // the measurements lost, ages followed to 21 (an older one has a
        // chance below 0.2^19 = 5e-14 a sample).
        for (drop, oldest) in [(0.0, 3), (0.2, 21)] {
            random_measurement_ages_against_simulated_loops(drop, oldest);
        }
    }

    fn random_measurement_ages_against_simulated_loops(drop: f64, oldest: usize) {
        let (design, plant) = mismatched_example();
        let horizon = 4;
        let measured: Vec<usize> = (1..=oldest).collect();
        let model = LoopModel::with_measurement_ages(&design, &plant, &measured, horizon, true);
        let (sigma, samples) = (0.05, 30usize);
        let a0 = plant.a.coeff(0);
        let forward = DelayDistribution::uniform(0, 4, 0.0).unwrap();
        let backward = DelayDistribution::uniform(0, 3, drop).unwrap();
        let x0 = model.initial_state(1.0);
        let markov = MarkovLoop::with_measurements(
            &model,
            horizon,
            &forward,
            &backward,
            (sigma / a0).powi(2),
            x0.clone(),
        );
        let exact = markov.moments(samples, &[]);
        let trials = 4000;
        let mut sums = vec![[0.0; 3]; samples];
        let mut seeds = SplitMix64::new(11);
        for trial in 0..trials {
            let seed = seeds.next_u64() as i64;
            let ages = channel_ages(DelayLaw::uniform(0, 4).unwrap(), 0.0, seed, samples as i64);
            let measured = channel_ages(
                DelayLaw::uniform(0, 3).unwrap(),
                drop,
                seed ^ 0x5a5a,
                samples as i64,
            );
            let mut x = x0.clone();
            for (t, sum) in sums.iter_mut().enumerate() {
                let mode = match ages[t] {
                    Some(a) if a <= horizon => Mode::Age(a),
                    _ => Mode::Hold,
                };
                let b = measured[t].unwrap_or(t + 1).clamp(1, oldest);
                let y = LoopModel::output(&x);
                sum[0] += y;
                sum[1] += y * y;
                sum[2] += y.powi(4);
                x = model.matrix_measured(mode, b - 1) * &x;
                x[0] += sigma / a0 * standard_normal(seed ^ trial, t as i64 + 1);
            }
        }
        // 58 comparisons at 4.5 standard errors (per case): a false alarm
        // below 1e-3 for each.
        let n = trials as f64;
        let mut moved = false;
        for (t, sum) in sums.iter().enumerate().skip(1) {
            let [mean, square, fourth] = sum.map(|v| v / n);
            let mean_error = ((square - mean * mean).max(0.0) / n).sqrt();
            let square_error = ((fourth - square * square).max(0.0) / n).sqrt();
            assert!(
                (mean - exact.y_mean[t]).abs() <= 4.5 * mean_error + 1e-12,
                "drop {drop}, t = {t}: E[y] {mean} simulated, {} exact",
                exact.y_mean[t]
            );
            assert!(
                (square - exact.y_square[t]).abs() <= 4.5 * square_error + 1e-12,
                "drop {drop}, t = {t}: E[y²] {square} simulated, {} exact",
                exact.y_square[t]
            );
            moved |= mean_error > 1e-3;
        }
        assert!(moved, "the delays must make the loop random");
    }

    #[test]
    fn an_exact_model_with_random_measurement_ages_has_no_spread() {
        // Measurements 0..=3 late against f = 1, 30 % lost, packets 0..=4,
        // the plant the model, a unit step from rest: the predictor fills
        // every missing output exactly, so each run is the delay-free one
        // and the variance is rounding.
        let design = dc_motor(4, 1);
        let plant = super::super::exact::Plant::of(&design);
        let measured: Vec<usize> = (1..=8).collect();
        let windows = LoopModel::with_measurement_ages(&design, &plant, &measured, 4, true);
        let forward = DelayDistribution::uniform(0, 4, 0.0).unwrap();
        let backward = DelayDistribution::uniform(0, 3, 0.3).unwrap();
        let references = super::super::exact::reference_packets(&design, 5, &[1.0; 40]);
        let x0 = windows.initial_state(0.0);
        let moments = MarkovLoop::with_measurements(&windows, 4, &forward, &backward, 0.0, x0)
            .moments(40, &references);
        let nominal = LoopModel::new(&design, 1, 4);
        let free = nominal.simulate_with_reference(
            &nominal.initial_state(0.0),
            &[Mode::Age(0); 40],
            &references,
        );
        for (t, ((mean, square), free)) in moments
            .y_mean
            .iter()
            .zip(&moments.y_square)
            .zip(&free)
            .enumerate()
        {
            assert!(
                (mean - free).abs() <= 1e-9,
                "t = {t}: {mean} against {free}"
            );
            let variance = square - mean * mean;
            assert!(variance.abs() <= 1e-9, "t = {t}: variance {variance}");
        }
        assert!(
            (free[39] - 1.0).abs() < 0.1,
            "the loop follows the step: {free:?}"
        );
    }
}
