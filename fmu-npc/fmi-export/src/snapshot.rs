//! FMU states: what a state handle holds, and its serialized form.
//!
//! A serialized state is `magic, GUID, phase, start time, time, steps, the
//! fixed step, values, flags, model state`, then an FNV-1a checksum of all
//! of it, so corrupted bytes are rejected rather than restored. The phase is the calling FMI
//! version's state-machine state ([`Phase`]).

use crate::clock::FixedStep;
use crate::core::Data;
use crate::model::{Environment, Model};
use crate::variables::{Table, Values};
use state_codec::{DecodeError, Decoder, Encoder};
use std::fmt;

/// Magic bytes at the start of a serialized FMU state.
const STATE_MAGIC: &[u8; 8] = b"NPCFMUS2";

/// The state of an FMI version's state machine, as an FMU state saves it.
pub trait Phase: Copy + fmt::Display {
    fn code(self) -> i64;
    /// The phase saved as `code`, if a state may hold it.
    fn from_saved_code(code: i64) -> Option<Self>;
    /// Whether the model must have been configured in this phase.
    fn needs_model(self) -> bool;
}

/// What an FMU state handle holds: the version's phase and the instance's data.
pub struct Snapshot<M, P> {
    pub phase: P,
    pub data: Data<M>,
}

impl<M: Clone, P: Copy> Clone for Snapshot<M, P> {
    fn clone(&self) -> Self {
        Snapshot {
            phase: self.phase,
            data: self.data.clone(),
        }
    }
}

/// FNV-1a over a serialized state.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The bytes of `s`, tagged with `token`, the identifier of the model as
/// the instance's FMI version names it.
pub fn encode<M: Model, P: Phase>(s: &Snapshot<M, P>, token: &str) -> Vec<u8> {
    let d = &s.data;
    let mut e = Encoder::new();
    e.bytes(STATE_MAGIC);
    e.bytes(token.as_bytes());
    e.i64(s.phase.code());
    e.f64(d.start_time);
    e.f64(d.time);
    e.i64(d.steps);
    e.bool(d.fixed_step.is_some());
    e.f64(d.fixed_step.map_or(0.0, |s| s.size));
    encode_values(&mut e, &d.values);
    encode_values(&mut e, &d.instant);
    e.bool(d.parameters_changed);
    e.bool(d.outputs_fresh);
    e.bool(d.model.is_some());
    if let Some(m) = &d.model {
        m.save(&mut e);
    }
    let mut bytes = e.into_bytes();
    let sum = checksum(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// The snapshot of model `M` (whose table is `table`) in `bytes`, tagged
/// with `token`, or why not.
pub fn decode<M: Model, P: Phase>(
    bytes: &[u8],
    token: &str,
    table: &Table,
    vars: &M::Vars,
    environment: &Environment,
) -> Result<Snapshot<M, P>, String> {
    let bad = |e: DecodeError| e.to_string();
    let Some(split) = bytes.len().checked_sub(8) else {
        return Err(format!("truncated state: {} bytes", bytes.len()));
    };
    let (bytes, sum) = bytes.split_at(split);
    if checksum(bytes).to_le_bytes() != sum {
        return Err("corrupt or truncated state: its checksum does not match".into());
    }
    let mut d = Decoder::new(bytes);
    if d.bytes().map_err(bad)? != STATE_MAGIC {
        return Err("not a serialized state of these FMUs (wrong magic bytes)".into());
    }
    let tag = d.bytes().map_err(bad)?;
    if tag != token.as_bytes() {
        return Err(format!(
            "the state was serialized by another model or version (identifier {}, this is {} {token})",
            String::from_utf8_lossy(tag),
            M::IDENTIFIER,
        ));
    }
    let code = d.i64().map_err(bad)?;
    let phase = P::from_saved_code(code).ok_or(format!("corrupt state: state code {code}"))?;
    let start_time = d.f64().map_err(bad)?;
    let time = d.f64().map_err(bad)?;
    let steps = d.i64().map_err(bad)?;
    if !(start_time.is_finite() && time.is_finite() && steps >= 0) {
        return Err(format!(
            "corrupt state: start time {start_time}, time {time}, {steps} steps"
        ));
    }
    let has_fixed_step = d.bool().map_err(bad)?;
    let step_size = d.f64().map_err(bad)?;
    let values = decode_values(&mut d, table)?;
    let instant = decode_values(&mut d, table)?;
    let parameters_changed = d.bool().map_err(bad)?;
    let outputs_fresh = d.bool().map_err(bad)?;
    let model = if d.bool().map_err(bad)? {
        let mut m = M::configure(vars, &values, environment)
            .map_err(|e| format!("the state's parameters are invalid: {e}"))?;
        m.restore(&mut d).map_err(bad)?;
        Some(m)
    } else {
        None
    };
    d.finish().map_err(bad)?;
    let fixed_step = match (has_fixed_step, table.sample_period()) {
        (false, _) => None,
        (true, Some(ts)) => Some(
            FixedStep::new(step_size, values.get(ts)).map_err(|e| format!("corrupt state: {e}"))?,
        ),
        (true, None) => {
            return Err("corrupt state: a fixed step for a continuous-time model".into());
        }
    };
    if model.is_none() && phase.needs_model() {
        return Err(format!(
            "inconsistent state: {phase} without a configured model"
        ));
    }
    Ok(Snapshot {
        phase,
        data: Data {
            start_time,
            time,
            steps,
            fixed_step,
            values,
            instant,
            model,
            parameters_changed,
            outputs_fresh,
        },
    })
}

fn encode_values(e: &mut Encoder, values: &Values) {
    e.f64s(&values.real);
    let integers: Vec<i64> = values.integer.iter().map(|&v| i64::from(v)).collect();
    e.i64s(&integers);
    e.bools(&values.boolean);
    e.u64(values.string.len() as u64);
    for v in &values.string {
        e.bytes(v.as_bytes());
    }
}

/// Values of the shape of `table`'s, as [`encode_values`] wrote them.
fn decode_values(d: &mut Decoder, table: &Table) -> Result<Values, String> {
    let bad = |e: DecodeError| e.to_string();
    let mut values = table.start_values();
    d.f64s_into("real values", &mut values.real).map_err(bad)?;
    let mut ints = vec![0i64; values.integer.len()];
    d.i64s_into("integer values", &mut ints).map_err(bad)?;
    for (dst, src) in values.integer.iter_mut().zip(ints) {
        *dst = i32::try_from(src).map_err(|_| format!("corrupt state: integer {src}"))?;
    }
    d.bools_into("boolean values", &mut values.boolean)
        .map_err(bad)?;
    let strings = d.u64().map_err(bad)?;
    if strings != values.string.len() as u64 {
        return Err(format!(
            "corrupt state: {strings} strings, expected {}",
            values.string.len()
        ));
    }
    for v in values.string.iter_mut() {
        *v = String::from_utf8(d.bytes().map_err(bad)?.to_vec())
            .map_err(|_| "corrupt state: a string is not UTF-8".to_string())?;
    }
    Ok(values)
}
