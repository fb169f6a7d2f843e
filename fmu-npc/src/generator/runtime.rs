//! The control prediction generator at run time: the histories it keeps, the
//! measurements it accepts, and eq. (21) evaluated once per sample.

use super::closed_form::ClosedForm;
use super::design::Design;
use crate::packet::{MEASUREMENTS, Verdict, classify};
use crate::ring::Ring;
use state_codec::{DecodeError, Decoder, Encoder, Persist};

/// The largest preview of the reference, in samples.
pub const MAX_PREVIEW: usize = 100_000;
/// Extra history kept beyond what eq. (21) reads, so that gaps left by lost
/// measurement packets can be re-predicted when a later packet fills them.
const HISTORY_MARGIN: usize = 64;

/// A measurement packet: `outputs[j] = y(stamp - j)`.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    pub stamp: i64,
    pub outputs: &'a [f64],
}

/// Generates, at each sample t, the packet `u(t|t) ... u(t+N|t)` of eq. (21).
///
/// The predictor uses the output of sample `t - f`. Outputs that no packet
/// has delivered are replaced by the model's own prediction, so backward
/// delays up to `f` are compensated exactly; samples before 0 read 0.
/// The reference input at sample t is `r(t + preview)`; references further
/// ahead are held at that newest value.
#[derive(Clone, Debug)]
pub struct ControlPredictionGenerator {
    form: ClosedForm,
    a: Vec<f64>,
    b: Vec<f64>,
    plant_delay: i64,
    feedback_delay: i64,
    horizon: i64,
    preview: i64,
    sample: i64,
    newest_stamp: i64,
    controls: Ring<f64>,
    references: Ring<f64>,
    measured: Ring<f64>,
    is_measured: Ring<bool>,
    effective: Ring<f64>,
    /// `effective` holds y(τ) for every τ up to here.
    effective_upto: i64,
    window: Vec<f64>,
    scratch: Vec<f64>,
}

impl ControlPredictionGenerator {
    /// # Panics
    /// If `preview > MAX_PREVIEW` (the FMU validates it first).
    pub fn new(design: &Design, preview: usize) -> Self {
        assert!(preview <= MAX_PREVIEW, "preview {preview} > {MAX_PREVIEW}");
        let form = ClosedForm::new(design);
        let (lp, lq, ls) = form.window_len();
        let n = design.a().degree();
        let m = design.b().degree();
        let f = design.feedback_delay();
        let d = design.plant_delay();
        let output_history = f + lq + n + MEASUREMENTS + HISTORY_MARGIN;
        let control_history = ls.max(output_history + d + m) + 1;
        let reference_history = preview + lp + 1;
        let window = vec![0.0; form.padded_window_len()];
        ControlPredictionGenerator {
            a: design.a().coeffs().to_vec(),
            b: design.b().coeffs().to_vec(),
            plant_delay: d as i64,
            feedback_delay: f as i64,
            horizon: design.horizon() as i64,
            preview: preview as i64,
            sample: 0,
            newest_stamp: -1,
            controls: Ring::new(control_history),
            references: Ring::new(reference_history),
            measured: Ring::new(output_history),
            is_measured: Ring::new(output_history),
            effective: Ring::new(output_history),
            effective_upto: -1,
            window,
            scratch: Vec::with_capacity(output_history),
            form,
        }
    }

    /// The sample the next packet is for.
    pub fn sample(&self) -> i64 {
        self.sample
    }

    /// The newest measurement stamp accepted so far, -1 before any.
    pub fn newest_stamp(&self) -> i64 {
        self.newest_stamp
    }

    pub fn closed_form(&self) -> &ClosedForm {
        &self.form
    }

    /// How the generator treats `packet` at the current sample.
    pub fn verdict(&self, packet: &Measurement) -> Verdict {
        classify(packet.stamp, packet.outputs, self.newest_stamp, self.sample)
    }

    /// The packet `u(t+i|t)`, `i = 0..=N`, for the current sample t, written to
    /// `out[..=N]`, given the newest measurement packet received and the
    /// reference `r(t + preview)`. The committed state is unchanged: call
    /// [`ControlPredictionGenerator::commit`] to end the sample.
    pub fn predict(&mut self, packet: Option<Measurement>, reference: f64, out: &mut [f64]) {
        let t = self.sample;
        let (lp, lq, ls) = self.form.window_len();
        let packet = packet.filter(|p| self.verdict(p) == Verdict::New);

        let newest_used = t - self.feedback_delay;
        let mut scratch = std::mem::take(&mut self.scratch);
        let (base, _) = self.effective_outputs(packet.as_ref(), newest_used, &mut scratch);
        let from = (newest_used - lq as i64 + 1 - base) as usize;
        self.window[lp..lp + lq].copy_from_slice(&scratch[from..from + lq]);
        self.scratch = scratch;

        let newest_reference = t + self.plant_delay + self.horizon;
        for k in 0..lp {
            let tau = newest_reference - (lp - 1 - k) as i64;
            let known = (tau - self.preview).min(t);
            self.window[k] = if known == t {
                reference
            } else if known < 0 {
                0.0
            } else {
                self.references.at(known)
            };
        }
        for k in 0..ls {
            self.window[lp + lq + k] = self.control(t - (ls - k) as i64);
        }
        self.form.apply(&self.window, &mut out[..self.form.rows()]);
    }

    /// Ends the current sample: stores the packet's outputs, the reference
    /// and `u(t|t)`, which must be `out[0]` of [`ControlPredictionGenerator::predict`]
    /// called with the same inputs.
    pub fn commit(&mut self, packet: Option<Measurement>, reference: f64, control_now: f64) {
        let t = self.sample;
        let packet = packet.filter(|p| self.verdict(p) == Verdict::New);
        if let Some(p) = packet {
            for (j, &y) in p.outputs.iter().enumerate() {
                let tau = p.stamp - j as i64;
                if tau >= 0 && tau >= self.oldest_kept() {
                    self.measured.set(tau, y);
                    self.is_measured.set(tau, true);
                }
            }
            self.newest_stamp = p.stamp;
        }
        let newest_used = t - self.feedback_delay;
        let mut scratch = std::mem::take(&mut self.scratch);
        let (base, changed) = self.effective_outputs(packet.as_ref(), newest_used, &mut scratch);
        for tau in changed..=newest_used {
            self.effective.set(tau, scratch[(tau - base) as usize]);
        }
        self.scratch = scratch;
        self.effective_upto = newest_used.max(-1);
        self.controls.set(t, control_now);
        self.references.set(t, reference);
        self.sample += 1;
        // The slot now holds a sample that left the history; the new one has
        // no measurement yet.
        self.is_measured.set(self.sample, false);
    }

    fn control(&self, tau: i64) -> f64 {
        if tau < 0 { 0.0 } else { self.controls.at(tau) }
    }

    /// The oldest sample whose output is kept, with room for the model's
    /// `deg A` predecessors.
    fn oldest_kept(&self) -> i64 {
        self.sample - self.measured.capacity() as i64 + 1 + (self.a.len() as i64)
    }

    /// Fills `dst` with y(τ) for `τ = base ..= newest_used` and returns
    /// `(base, changed)`: samples from `changed` on were recomputed (the
    /// packet's, then model predictions where nothing was measured).
    fn effective_outputs(
        &self,
        packet: Option<&Measurement>,
        newest_used: i64,
        dst: &mut Vec<f64>,
    ) -> (i64, i64) {
        let n = self.a.len() as i64 - 1;
        let lq = self.form.window_len().1 as i64;
        let packet_span = packet.map(|p| ((p.stamp - p.outputs.len() as i64 + 1).max(0), p.stamp));
        let mut changed = self.effective_upto + 1;
        if let Some((lo, _)) = packet_span {
            changed = changed.min(lo);
        }
        let changed = changed.max(self.oldest_kept()).max(0);
        let base = changed.min(newest_used - lq + 1) - n;
        dst.clear();
        for tau in base..=newest_used {
            let y = if tau < 0 {
                0.0
            } else if tau < changed {
                self.effective.at(tau)
            } else if let Some(v) = packet_span
                .filter(|&(lo, hi)| (lo..=hi).contains(&tau))
                .and_then(|(_, hi)| packet.map(|p| p.outputs[(hi - tau) as usize]))
            {
                v
            } else if self.is_measured.at(tau) {
                self.measured.at(tau)
            } else {
                self.model_prediction(tau, &dst[(tau - base - n) as usize..])
            };
            dst.push(y);
        }
        (base, changed)
    }

    /// One step of eq. (1): y(τ) from y(τ-n..τ-1) (`previous`, oldest first)
    /// and the committed controls.
    fn model_prediction(&self, tau: i64, previous: &[f64]) -> f64 {
        let n = self.a.len() - 1;
        let mut acc = 0.0;
        for (j, bj) in self.b.iter().enumerate() {
            acc += bj * self.control(tau - self.plant_delay - j as i64);
        }
        for j in 1..=n {
            acc -= self.a[j] * previous[n - j];
        }
        acc / self.a[0]
    }
}

impl Persist for ControlPredictionGenerator {
    fn save(&self, e: &mut Encoder) {
        e.i64(self.sample);
        e.i64(self.newest_stamp);
        e.i64(self.effective_upto);
        e.f64s(self.controls.slots());
        e.f64s(self.references.slots());
        e.f64s(self.measured.slots());
        e.bools(self.is_measured.slots());
        e.f64s(self.effective.slots());
    }

    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError> {
        self.sample = d.i64()?;
        self.newest_stamp = d.i64()?;
        self.effective_upto = d.i64()?;
        d.f64s_into("controls", self.controls.slots_mut())?;
        d.f64s_into("references", self.references.slots_mut())?;
        d.f64s_into("measured outputs", self.measured.slots_mut())?;
        d.bools_into("measured flags", self.is_measured.slots_mut())?;
        d.f64s_into("effective outputs", self.effective.slots_mut())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::rollout::{Histories, rollout};
    use crate::rng::SplitMix64;

    /// The generator's knowledge at sample t, recomputed from scratch from
    /// the definition: newest accepted packet wins, model prediction elsewhere.
    struct Reference {
        accepted: Vec<(i64, Vec<f64>)>,
        controls: Vec<f64>,
        references: Vec<f64>,
    }

    impl Reference {
        fn effective_outputs(&self, design: &Design, upto: i64) -> Vec<f64> {
            let (a, b) = (design.a(), design.b());
            let d = design.plant_delay() as i64;
            let mut y: Vec<f64> = Vec::new();
            let at = |v: &[f64], i: i64| if i < 0 { 0.0 } else { v[i as usize] };
            for tau in 0..=upto {
                let measured = self.accepted.iter().rev().find_map(|(s, v)| {
                    let j = s - tau;
                    (0..v.len() as i64).contains(&j).then(|| v[j as usize])
                });
                let value = measured.unwrap_or_else(|| {
                    let mut acc = 0.0;
                    for j in 0..=b.degree() as i64 {
                        acc += b.coeff(j as usize) * at(&self.controls, tau - d - j);
                    }
                    for j in 1..=a.degree() as i64 {
                        acc -= a.coeff(j as usize) * at(&y, tau - j);
                    }
                    acc / a.coeff(0)
                });
                y.push(value);
            }
            y
        }
    }

    #[test]
    fn predict_matches_the_rollout_on_the_definitions_of_the_histories() {
        let mut rng = SplitMix64::new(77);
        for trial in 0..20 {
            let f = (trial % 5) as i64;
            let preview = (trial % 4) as usize;
            let design = Design::new(
                &[1.0, -1.5, 0.7],
                &[0.5, 0.25],
                1 + (trial % 3) as i64,
                &[1.0, -0.4],
                &[0.8, -0.2, 0.1],
                (trial % 9) as i64,
                f,
            )
            .unwrap();
            let mut generator = ControlPredictionGenerator::new(&design, preview);
            let mut model = Reference {
                accepted: Vec::new(),
                controls: Vec::new(),
                references: Vec::new(),
            };
            let mut newest = -1;
            let mut out = vec![0.0; design.horizon() + 1];
            for t in 0..150i64 {
                // A packet with a random age (some stale, some future, some none);
                // its values depend on the stamp so "newest wins" is visible.
                let age = (rng.next_u64() % 14) as i64 - 2;
                let stamp = t - age;
                let values: Vec<f64> = (0..MEASUREMENTS as i64)
                    .map(|j| ((stamp - j) as f64 * 0.3).sin() + 0.01 * stamp as f64)
                    .collect();
                let packet = (rng.next_f64() < 0.7).then_some(Measurement {
                    stamp,
                    outputs: &values,
                });
                let reference = rng.next_f64();
                generator.predict(packet, reference, &mut out);

                let accepted = packet.filter(|p| p.stamp >= 0 && p.stamp <= t && p.stamp > newest);
                if let Some(p) = accepted {
                    model.accepted.push((p.stamp, p.outputs.to_vec()));
                    newest = p.stamp;
                }
                model.references.push(reference);
                let y = model.effective_outputs(&design, t - f);
                let output = |tau: i64| if tau < 0 { 0.0 } else { y[tau as usize] };
                let control = |tau: i64| {
                    if tau < 0 {
                        0.0
                    } else {
                        model.controls[tau as usize]
                    }
                };
                let refs = &model.references;
                let reference_at = |tau: i64| {
                    let k = (tau - preview as i64).min(t);
                    if k < 0 { 0.0 } else { refs[k as usize] }
                };
                let expected = rollout(
                    &design,
                    t,
                    &Histories {
                        output: &output,
                        control: &control,
                        reference: &reference_at,
                    },
                );
                for (i, (x, e)) in out.iter().zip(&expected).enumerate() {
                    assert!(
                        (x - e).abs() <= 1e-9 * (1.0 + e.abs()),
                        "trial {trial}, t={t}, i={i}: {x} vs {e}"
                    );
                }
                generator.commit(packet, reference, out[0]);
                model.controls.push(out[0]);
                assert_eq!(generator.newest_stamp(), newest);
            }
        }
    }

    #[test]
    fn a_restored_state_continues_identically() {
        let design = Design::new(&[1.0, -0.9], &[1.0], 2, &[1.0], &[0.5], 4, 3).unwrap();
        let mut g = ControlPredictionGenerator::new(&design, 2);
        let mut out = [0.0; 5];
        let drive = |g: &mut ControlPredictionGenerator, t: i64, out: &mut [f64; 5]| {
            let v = [(t as f64).cos(); 8];
            let p = Measurement {
                stamp: t - 3,
                outputs: &v,
            };
            g.predict(Some(p), 1.0, out);
            g.commit(Some(p), 1.0, out[0]);
        };
        for t in 0..30 {
            drive(&mut g, t, &mut out);
        }
        let mut e = Encoder::new();
        g.save(&mut e);
        let bytes = e.into_bytes();
        let mut copy = ControlPredictionGenerator::new(&design, 2);
        let mut d = Decoder::new(&bytes);
        copy.restore(&mut d).unwrap();
        d.finish().unwrap();
        let mut out2 = [0.0; 5];
        for t in 30..60 {
            drive(&mut g, t, &mut out);
            drive(&mut copy, t, &mut out2);
            assert_eq!(out, out2);
        }
    }
}
