//! The exact switched state-space model of the implemented loop: plant,
//! generator and compensator buffer as docs/semantics.md defines them, with
//! an exact model, reference 0 and a constant backward delay.
//!
//! The paper's model (35) takes the characteristic polynomial (34) of each
//! delay tuple, derived as if the tuple were constant, and switches between
//! their companion forms. Here instead the state holds the signals the loop
//! really keeps, and one sample is one linear map chosen by the age `a(t)`
//! of the packet the compensator applies:
//!
//! ```text
//! x(t) = [ y(t) .. y(t-ly+1) | U(t-1) .. U(t-lU) | u(t-1) .. u(t-lu) ]
//! ```
//!
//! with y the plant output, `U(τ) = u(τ|τ)` the generator's own first
//! controls (errata 10) and u the applied controls. At sample t:
//!
//! 1. the generator's effective outputs `Y_s(τ)`, `τ <= s - f`, are the
//!    measured `y(τ)` for `τ <= s - f_b` (`f_b` the backward delay) and the
//!    model's predictions from them and U beyond;
//! 2. the packet of sample s is `u(s+i|s) = -Q_i Y_s(s-f) - S_i U(s-1)`
//!    (eq. (21) with r = 0), and `U(t) = u(t|t)`;
//! 3. the compensator applies `u(t) = u(t|t-a)` for `a <= N`; when starved
//!    (no packet, or one older than N) it holds `u(t) = u(t-1)` (fallback 0);
//! 4. the plant gives `y(t+1)` from `A y = z^-d B u`.
//!
//! The ages of successive samples satisfy `a(t+1) <= a(t) + 1` (the buffered
//! packet ages by one sample unless a newer one arrives), the constraint of
//! eq. (31). For constant `a = k <= N` and `f_b = f` the nonzero eigenvalues
//! are the roots of (29); under switching the two models differ, and this one
//! is the loop the FMUs compute (it is checked sample by sample against them
//! in `tests/stability.rs`).

use super::switched::SwitchedSystem;
use crate::generator::{ClosedForm, Design};
use crate::poly::Poly;
use nalgebra::{DMatrix, DVector};

/// The plant `A(z^-1) y(t) = z^-d B(z^-1) u(t)` the loop runs, which may
/// differ from the generator's model (model error).
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub a: Poly,
    pub b: Poly,
    /// `d >= 1`.
    pub delay: usize,
}

impl Plant {
    /// The generator's own model: no model error.
    pub fn of(design: &Design) -> Self {
        Plant {
            a: design.a().clone(),
            b: design.b().clone(),
            delay: design.plant_delay(),
        }
    }
}

/// What the compensator applies at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// `u(t) = u(t|t-a)`: the buffered packet is `a` samples old, `a <= N`.
    Age(usize),
    /// Fallback 0: no usable packet, `u(t) = u(t-1)`.
    Hold,
}

/// The maps `x(t+1) = M x(t)` of the implemented loop, one per mode and
/// measurement age.
#[derive(Clone, Debug)]
pub struct LoopModel {
    ly: usize,
    lu_own: usize,
    lu_applied: usize,
    /// Stored windows of effective outputs (0: the packets are recomputed
    /// from the histories; see [`LoopModel::with_measurement_ages`]).
    windows: usize,
    window_len: usize,
    /// The measurement ages with maps of their own, ascending.
    measured: Vec<usize>,
    /// `ages[b][a]`: measurement age `measured[b]`, packet age a.
    ages: Vec<Vec<DMatrix<f64>>>,
    hold: Vec<DMatrix<f64>>,
    compensate: bool,
    /// How y(t+1) depends on u(t): `b_0 / a_0` when d = 1, else 0.
    output_from_control: f64,
}

/// Linear functionals over the state, built by following the semantics.
struct Builder<'a> {
    design: &'a Design,
    plant: &'a Plant,
    compensate: bool,
    form: ClosedForm,
    ly: usize,
    lu_own: usize,
    lu_applied: usize,
    /// Stored windows `W_{t-1} .. W_{t-windows}`, each `window_len` long.
    windows: usize,
    window_len: usize,
}

type Row = DVector<f64>;

impl Builder<'_> {
    fn dim(&self) -> usize {
        self.ly + self.lu_own + self.lu_applied + self.windows * self.window_len
    }

    /// Entry j of the stored window of the packet `age >= 1` samples old:
    /// `Y_s(s - f - j)`, `s = t - age`.
    fn stored(&self, age: usize, j: usize) -> Row {
        assert!(
            (1..=self.windows).contains(&age),
            "W(t-{age}) is beyond the state"
        );
        self.unit(self.ly + self.lu_own + self.lu_applied + (age - 1) * self.window_len + j)
    }

    fn unit(&self, index: usize) -> Row {
        let mut r = Row::zeros(self.dim());
        r[index] = 1.0;
        r
    }

    /// y(t - back), `back >= 0`.
    fn y(&self, back: usize) -> Row {
        assert!(back < self.ly, "y(t-{back}) is beyond the state");
        self.unit(back)
    }

    /// U(t - back), `back >= 1`.
    fn own(&self, back: usize) -> Row {
        assert!(
            (1..=self.lu_own).contains(&back),
            "U(t-{back}) is beyond the state"
        );
        self.unit(self.ly + back - 1)
    }

    /// u(t - back), `back >= 1`.
    fn applied(&self, back: usize) -> Row {
        assert!(
            (1..=self.lu_applied).contains(&back),
            "u(t-{back}) is beyond the state"
        );
        self.unit(self.ly + self.lu_own + back - 1)
    }

    /// The window `Y_s(s - f - j)`, `j = 0..lq`, of the packet of
    /// `s = t - age` computed from the histories, its newest measurement
    /// `fb` samples old at s.
    fn window(&self, age: usize, fb: usize) -> Vec<Row> {
        let f = self.design.feedback_delay();
        let a = self.design.a();
        let b = self.design.b();
        let d = self.design.plant_delay();
        // Y_s(s - f - j) for j = 0..lq, as functionals; `back` counts from t.
        // Predicted outputs s - fb + 1 ..= s - f, oldest first.
        let newest_measured = age + fb; // s - fb = t - (age + fb)
        let newest_used = age + f; // s - f
        let mut predicted: Vec<Row> = Vec::new();
        let effective = |back: usize, predicted: &[Row]| -> Row {
            if back >= newest_measured {
                self.y(back)
            } else {
                // predicted[0] is t - (newest_measured - 1).
                predicted[newest_measured - 1 - back].clone()
            }
        };
        if newest_measured > newest_used {
            for back in (newest_used..newest_measured).rev() {
                // Y(τ) = (Σ b_j U(τ-d-j) - Σ_{j>=1} a_j Y(τ-j)) / a0, τ = t - back.
                let mut acc = Row::zeros(self.dim());
                for (j, &bj) in b.coeffs().iter().enumerate() {
                    acc += self.own(back + d + j) * bj;
                }
                for j in 1..=a.degree() {
                    acc -= effective(back + j, &predicted) * a.coeff(j);
                }
                predicted.push(acc / a.coeff(0));
            }
        }
        (0..self.window_len)
            .map(|j| effective(newest_used + j, &predicted))
            .collect()
    }

    /// `u(s+i|s)` for `s = t - age`: the packet element i, its window
    /// stored or, for the packet of now and without stored windows,
    /// computed with the measurement age `fb`.
    fn packet(&self, age: usize, i: usize, fb: usize) -> Row {
        let window = if age > 0 && self.windows > 0 {
            (0..self.window_len).map(|j| self.stored(age, j)).collect()
        } else {
            self.window(age, fb)
        };
        let mut row = Row::zeros(self.dim());
        for (w, &qj) in window.iter().zip(self.form.q(i)) {
            row -= w * qj;
        }
        for (j, &sj) in self.form.s(i).iter().enumerate() {
            // U(s - 1 - j) = U(t - (age + 1 + j)).
            row -= self.own(age + 1 + j) * sj;
        }
        row
    }

    /// The map of one sample in `mode`, the generator's newest measurement
    /// `fb` samples old.
    fn matrix(&self, mode: Mode, fb: usize) -> DMatrix<f64> {
        let n = self.dim();
        let own_now = self.packet(0, 0, fb);
        let u_now = match mode {
            Mode::Age(a) => self.packet(a, applied_element(self.compensate, a), fb),
            Mode::Hold => self.applied(1),
        };
        // y(t+1) = (Σ_j b_j u(t+1-d-j) - Σ_{j>=1} a_j y(t+1-j)) / a0.
        let (a, b) = (&self.plant.a, &self.plant.b);
        let d = self.plant.delay;
        let mut y_next = Row::zeros(n);
        for (j, &bj) in b.coeffs().iter().enumerate() {
            let back = d + j - 1; // u(t - back)
            y_next += if back == 0 {
                u_now.clone()
            } else {
                self.applied(back)
            } * bj;
        }
        for j in 1..=a.degree() {
            y_next -= self.y(j - 1) * a.coeff(j);
        }
        y_next /= a.coeff(0);

        let mut m = DMatrix::<f64>::zeros(n, n);
        m.set_row(0, &y_next.transpose());
        for i in 1..self.ly {
            m[(i, i - 1)] = 1.0;
        }
        m.set_row(self.ly, &own_now.transpose());
        for i in 1..self.lu_own {
            m[(self.ly + i, self.ly + i - 1)] = 1.0;
        }
        let base = self.ly + self.lu_own;
        m.set_row(base, &u_now.transpose());
        for i in 1..self.lu_applied {
            m[(base + i, base + i - 1)] = 1.0;
        }
        if self.windows > 0 {
            // W_t becomes W_{(t+1)-1}; the others age by one.
            let stored = base + self.lu_applied;
            for (j, row) in self.window(0, fb).iter().enumerate() {
                m.set_row(stored + j, &row.transpose());
            }
            for i in self.window_len..self.windows * self.window_len {
                m[(stored + i, stored + i - self.window_len)] = 1.0;
            }
        }
        m
    }
}

/// The lengths of the state's three histories (y, U, u) when the packets
/// of ages up to `recomputed` are computed from them.
fn lengths(
    design: &Design,
    form: &ClosedForm,
    plant: &Plant,
    backward_delay: usize,
    max_age: usize,
    recomputed: usize,
) -> (usize, usize, usize) {
    let (_, lq, ls) = form.window_len();
    let n = design.a().degree();
    let m = design.b().degree();
    let d = design.plant_delay();
    let f = design.feedback_delay();
    let fb = backward_delay;
    // Oldest samples read: the packet of t - max_age reads y back to
    // s - f - lq + 1 and, for predictions, s - fb - n + 1; U back to
    // s - ls and s - fb - d - m + 1; the plant reads u back to t + 1 - d - m.
    let (plant_n, plant_m) = (plant.a.degree(), plant.b.degree());
    let ly = n.max(plant_n).max(recomputed + (f + lq).max(fb + n) + 1);
    let lu_own = (max_age + ls).max(recomputed + fb + d + m) + 1;
    let lu_applied = (plant.delay + plant_m).max(2) - 1;
    (ly, lu_own, lu_applied)
}

fn applied_element(compensate: bool, age: usize) -> usize {
    if compensate { age } else { 0 }
}

/// The reference's share of each packet, `packets[s][i]` of `u(s+i|s)`,
/// `i = 0..=N`, for the generator inputs `inputs[s]` (the value on its `r`
/// at sample s, which stands for `r(s + preview)`). The loop is linear, so
/// these shares add to what [`LoopModel::matrix`] gives from the state; they
/// are eq. (21) evaluated with the outputs and controls zero, the window of
/// references filled as the generator fills it: `r(τ)` is the input of
/// sample `min(τ - preview, s)`, 0 before sample 0.
pub fn reference_packets(design: &Design, preview: usize, inputs: &[f64]) -> Vec<Vec<f64>> {
    let form = ClosedForm::new(design);
    let (lp, _, _) = form.window_len();
    let mut window = vec![0.0; form.padded_window_len()];
    let newest_ahead = (design.plant_delay() + design.horizon()) as i64;
    (0..inputs.len() as i64)
        .map(|s| {
            for (k, w) in window[..lp].iter_mut().enumerate() {
                let tau = s + newest_ahead - (lp - 1 - k) as i64;
                let known = (tau - preview as i64).min(s);
                *w = if known < 0 {
                    0.0
                } else {
                    inputs[known as usize]
                };
            }
            let mut packet = vec![0.0; form.rows()];
            form.apply(&window, &mut packet);
            packet
        })
        .collect()
}

impl LoopModel {
    /// The loop of `design` (exact model; the generator's `f` is
    /// `design.feedback_delay()`) with the constant backward delay
    /// `backward_delay`, for packet ages `0..=max_age`.
    ///
    /// # Panics
    /// If `max_age > design.horizon()`: the compensator holds instead.
    pub fn new(design: &Design, backward_delay: usize, max_age: usize) -> Self {
        Self::with_plant(design, &Plant::of(design), backward_delay, max_age, true)
    }

    /// As [`LoopModel::new`], the loop running `plant` rather than the
    /// generator's model; without `compensate` (the compensator's baseline,
    /// plain networked control) it applies the newest packet's first
    /// control `u(t-a|t-a)` whatever its age, so ages beyond N are modes.
    ///
    /// # Panics
    /// If `compensate` and `max_age > design.horizon()`, or the plant's
    /// delay is 0.
    pub fn with_plant(
        design: &Design,
        plant: &Plant,
        backward_delay: usize,
        max_age: usize,
        compensate: bool,
    ) -> Self {
        Self::build(design, plant, &[backward_delay], max_age, compensate, false)
    }

    /// The loop of [`LoopModel::with_plant`] when the generator's newest
    /// measurement is of a random age: one map per packet age and per
    /// measurement age in `measured` (ascending; an age up to f maps like
    /// f, as the generator reads y(t - f)). The packet of each sample then
    /// depends on the measurement age of its own sample, so the state also
    /// holds the window of effective outputs `Y_s(s - f - j)`, `j < lq`, of
    /// every packet the compensator may still apply, `W_{t-1} ..
    /// W_{t-max_age}`: the applied control is `-Q_a W_{t-a} - S_a U`, and
    /// with the age of the packet and of the measurement the loop is a
    /// Markov jump system.
    ///
    /// # Panics
    /// As [`LoopModel::with_plant`]; if `measured` is empty.
    pub fn with_measurement_ages(
        design: &Design,
        plant: &Plant,
        measured: &[usize],
        max_age: usize,
        compensate: bool,
    ) -> Self {
        Self::build(design, plant, measured, max_age, compensate, true)
    }

    fn build(
        design: &Design,
        plant: &Plant,
        measured: &[usize],
        max_age: usize,
        compensate: bool,
        stores_windows: bool,
    ) -> Self {
        assert!(plant.delay >= 1, "the plant's delay is at least one sample");
        assert!(
            !compensate || max_age <= design.horizon(),
            "ages beyond N = {} are the hold mode",
            design.horizon()
        );
        let longest = *measured.iter().max().expect("a measurement age");
        let form = ClosedForm::new(design);
        let recomputed = if stores_windows { 0 } else { max_age };
        let (ly, lu_own, lu_applied) = lengths(design, &form, plant, longest, max_age, recomputed);
        let windows = if stores_windows { max_age } else { 0 };
        let window_len = form.window_len().1;
        let builder = Builder {
            design,
            plant,
            compensate,
            form,
            ly,
            lu_own,
            lu_applied,
            windows,
            window_len,
        };
        LoopModel {
            ages: measured
                .iter()
                .map(|&fb| {
                    (0..=max_age)
                        .map(|a| builder.matrix(Mode::Age(a), fb))
                        .collect()
                })
                .collect(),
            hold: measured
                .iter()
                .map(|&fb| builder.matrix(Mode::Hold, fb))
                .collect(),
            measured: measured.to_vec(),
            compensate,
            output_from_control: if plant.delay == 1 {
                plant.b.coeff(0) / plant.a.coeff(0)
            } else {
                0.0
            },
            ly,
            lu_own,
            lu_applied,
            windows,
            window_len,
        }
    }

    /// The state dimension [`LoopModel::with_plant`] would give, without
    /// building its maps.
    pub fn dimension(
        design: &Design,
        plant: &Plant,
        backward_delay: usize,
        max_age: usize,
    ) -> usize {
        let (ly, lu_own, lu_applied) = lengths(
            design,
            &ClosedForm::new(design),
            plant,
            backward_delay,
            max_age,
            max_age,
        );
        ly + lu_own + lu_applied
    }

    /// The state dimension [`LoopModel::with_measurement_ages`] would
    /// give, its oldest measurement age `longest`.
    pub fn dimension_with_windows(
        design: &Design,
        plant: &Plant,
        longest: usize,
        max_age: usize,
    ) -> usize {
        let form = ClosedForm::new(design);
        let (ly, lu_own, lu_applied) = lengths(design, &form, plant, longest, max_age, 0);
        ly + lu_own + lu_applied + max_age * form.window_len().1
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.ly + self.lu_own + self.lu_applied + self.windows * self.window_len
    }

    /// The measurement ages with maps of their own, ascending.
    pub fn measurement_ages(&self) -> &[usize] {
        &self.measured
    }

    /// The index in x(t+1) of the control u(t) applied at sample t.
    pub fn applied_index(&self) -> usize {
        self.ly + self.lu_own
    }

    /// The element of a packet `age` samples old that the compensator
    /// applies: `age` (eq. (23)), or 0 without compensation.
    pub fn applied_element(&self, age: usize) -> usize {
        applied_element(self.compensate, age)
    }

    /// The part of x(t+1) the reference adds in `mode` at sample t:
    /// `own` is the reference's share of `u(t|t)` and `applied` its share
    /// of the control applied now, `u(t|t-a)` (unused when holding). See
    /// [`reference_packets`].
    pub fn input(&self, mode: Mode, own: f64, applied: f64) -> DVector<f64> {
        let mut b = DVector::zeros(self.dim());
        b[self.ly] = own;
        if let Mode::Age(_) = mode {
            b[self.applied_index()] = applied;
            b[0] = self.output_from_control * applied;
        }
        b
    }

    /// The largest age modelled.
    pub fn max_age(&self) -> usize {
        self.ages[0].len() - 1
    }

    /// The map of one sample in `mode` (the first measurement age).
    ///
    /// # Panics
    /// If the age exceeds [`LoopModel::max_age`].
    pub fn matrix(&self, mode: Mode) -> &DMatrix<f64> {
        self.matrix_measured(mode, 0)
    }

    /// The map of one sample in `mode`, the newest measurement
    /// `measurement_ages()[measured]` samples old.
    pub fn matrix_measured(&self, mode: Mode, measured: usize) -> &DMatrix<f64> {
        match mode {
            Mode::Age(a) => &self.ages[measured][a],
            Mode::Hold => &self.hold[measured],
        }
    }

    /// The state at sample 0 of a loop at rest but for the plant output
    /// `y(0) = y0` (the ArxPlant's `y0[0]`, with `y0[1..] = 0`).
    pub fn initial_state(&self, y0: f64) -> DVector<f64> {
        let mut x = DVector::zeros(self.dim());
        x[0] = y0;
        x
    }

    /// The plant output y(t) of the state x(t).
    pub fn output(x: &DVector<f64>) -> f64 {
        x[0]
    }

    /// y(0), y(1), ... from `x0` under the given modes (one per sample).
    pub fn simulate(&self, x0: &DVector<f64>, modes: &[Mode]) -> Vec<f64> {
        self.simulate_with_reference(x0, modes, &[])
    }

    /// As [`LoopModel::simulate`], with the reference's shares of the
    /// packets `references` ([`reference_packets`]; empty for 0).
    pub fn simulate_with_reference(
        &self,
        x0: &DVector<f64>,
        modes: &[Mode],
        references: &[Vec<f64>],
    ) -> Vec<f64> {
        let mut x = x0.clone();
        let mut y = Vec::with_capacity(modes.len());
        for (t, &mode) in modes.iter().enumerate() {
            y.push(Self::output(&x));
            x = self.matrix(mode) * &x;
            if !references.is_empty() {
                let applied = match mode {
                    Mode::Age(a) => references[t - a][self.applied_element(a)],
                    Mode::Hold => 0.0,
                };
                x += self.input(mode, references[t][0], applied);
            }
        }
        y
    }

    /// The switched system of ages `0..=max_age` with the transitions
    /// `a -> a'` for `a' <= a + 1` (eq. (31)'s constraint on the ages).
    pub fn switched_system(&self) -> SwitchedSystem {
        self.switched_system_from(0)
    }

    /// The switched system of ages `min_age..=max_age` (from 3 in the
    /// decoupled timing, whose packets are never younger), transitions as
    /// in [`Self::switched_system`].
    ///
    /// # Panics
    /// If `min_age` exceeds the largest age modelled.
    pub fn switched_system_from(&self, min_age: usize) -> SwitchedSystem {
        let k = self.max_age();
        assert!(min_age <= k, "no age from {min_age} to {k}");
        SwitchedSystem::new(
            self.ages[0][min_age..].to_vec(),
            (min_age..=k).map(|a| format!("age {a}")).collect(),
            (min_age..=k)
                .map(|a| (0..=(a + 1).min(k) - min_age).collect())
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::examples::pendulum;
    use crate::stability::polynomials::DelayPolynomials;
    use crate::stability::roots::largest_root_modulus;
    use crate::stability::switched::spectral_radius;

    #[test]
    fn constant_ages_have_the_roots_of_eq_29() {
        for f in 0..=4usize {
            let design = pendulum(4, f as i64);
            let model = LoopModel::new(&design, f, 4);
            let polys = DelayPolynomials::new(&design, 4);
            for k in 0..=4 {
                let expected = largest_root_modulus(polys.fixed(k).coeffs(), &[]).value;
                let radius = spectral_radius(model.matrix(Mode::Age(k)));
                assert!(
                    (radius - expected).abs() < 1e-8 * expected,
                    "k = {k}, f = {f}: state space {radius}, eq. (29) {expected}"
                );
            }
        }
    }

    #[test]
    fn a_backward_delay_within_f_changes_nothing() {
        // The generator uses y(t - f); measurements that arrive earlier are
        // not used earlier.
        let design = pendulum(3, 3);
        let reference = LoopModel::new(&design, 3, 3);
        for fb in 0..3 {
            let model = LoopModel::new(&design, fb, 3);
            let modes = [
                Mode::Hold,
                Mode::Age(1),
                Mode::Age(2),
                Mode::Age(0),
                Mode::Age(1),
            ];
            let x0 = model.initial_state(0.1);
            let y = model.simulate(&x0, &modes.repeat(10));
            let y_ref = reference.simulate(&reference.initial_state(0.1), &modes.repeat(10));
            for (t, (a, b)) in y.iter().zip(&y_ref).enumerate() {
                assert!((a - b).abs() < 1e-14, "fb = {fb}, t = {t}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn stored_windows_give_the_loop_of_recomputed_packets() {
        // One measurement age, within f and beyond it, with a plant 30 %
        // off the model so that predicted and measured outputs differ: the
        // two states (histories only, or histories and the windows of the
        // buffered packets) give the same outputs sample by sample.
        let design = pendulum(3, 1);
        let mut plant = Plant::of(&design);
        plant.b = Poly::new(&plant.b.coeffs().iter().map(|b| b * 1.3).collect::<Vec<_>>());
        let modes = [
            Mode::Hold,
            Mode::Age(1),
            Mode::Age(2),
            Mode::Age(0),
            Mode::Age(3),
            Mode::Age(1),
        ];
        for fb in [1, 3] {
            let recomputed = LoopModel::with_plant(&design, &plant, fb, 3, true);
            let stored = LoopModel::with_measurement_ages(&design, &plant, &[fb], 3, true);
            assert!(stored.dim() > recomputed.dim());
            let y = recomputed.simulate(&recomputed.initial_state(0.1), &modes.repeat(8));
            let y_stored = stored.simulate(&stored.initial_state(0.1), &modes.repeat(8));
            for (t, (a, b)) in y.iter().zip(&y_stored).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs().max(1e-3),
                    "fb = {fb}, t = {t}: {a} vs {b}"
                );
            }
            assert!(y.iter().any(|v| v.abs() > 1e-3));
        }
    }
}
