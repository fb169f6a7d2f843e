//! A small binary format for saving and restoring the dynamic state of the
//! algorithms: little-endian fixed-width numbers, length-prefixed arrays.

use std::fmt;

/// Why a saved state could not be read back.
#[derive(Clone, Debug, PartialEq)]
pub struct DecodeError(pub String);

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DecodeError {}

#[derive(Default)]
pub struct Encoder {
    buf: Vec<u8>,
}

impl Encoder {
    pub fn new() -> Self {
        Encoder::default()
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i64(&mut self, v: i64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    pub fn i64s(&mut self, v: &[i64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.i64(x);
        }
    }
    pub fn bools(&mut self, v: &[bool]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.bool(x);
        }
    }
}

pub struct Decoder<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Decoder<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Decoder { buf, pos: 0 }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DecodeError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.buf.len());
        match end {
            Some(end) => {
                let s = &self.buf[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(DecodeError(format!(
                "truncated state: {what} needs {n} bytes at offset {}, only {} left",
                self.pos,
                self.buf.len() - self.pos
            ))),
        }
    }

    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        let b = self.take(8, "an integer")?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    pub fn i64(&mut self) -> Result<i64, DecodeError> {
        Ok(self.u64()? as i64)
    }
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool, DecodeError> {
        match self.take(1, "a boolean")?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(DecodeError(format!("corrupt state: boolean byte {b}"))),
        }
    }
    fn len(&mut self, unit: usize) -> Result<usize, DecodeError> {
        let n = self.u64()?;
        let left = (self.buf.len() - self.pos) as u64;
        if n.saturating_mul(unit as u64) > left {
            return Err(DecodeError(format!(
                "truncated state: an array of {n} items does not fit in the {left} bytes left"
            )));
        }
        Ok(n as usize)
    }
    pub fn bytes(&mut self) -> Result<&'a [u8], DecodeError> {
        let n = self.len(1)?;
        self.take(n, "a byte string")
    }
    /// Reads an array into `dst`, which must have the saved length.
    pub fn f64s_into(&mut self, what: &str, dst: &mut [f64]) -> Result<(), DecodeError> {
        self.expect_len(what, dst.len(), 8)?;
        for x in dst.iter_mut() {
            *x = self.f64()?;
        }
        Ok(())
    }
    pub fn i64s_into(&mut self, what: &str, dst: &mut [i64]) -> Result<(), DecodeError> {
        self.expect_len(what, dst.len(), 8)?;
        for x in dst.iter_mut() {
            *x = self.i64()?;
        }
        Ok(())
    }
    pub fn bools_into(&mut self, what: &str, dst: &mut [bool]) -> Result<(), DecodeError> {
        self.expect_len(what, dst.len(), 1)?;
        for x in dst.iter_mut() {
            *x = self.bool()?;
        }
        Ok(())
    }
    fn expect_len(&mut self, what: &str, want: usize, unit: usize) -> Result<(), DecodeError> {
        let n = self.len(unit)?;
        if n != want {
            return Err(DecodeError(format!(
                "state does not match the parameters: {what} has {n} entries, expected {want}"
            )));
        }
        Ok(())
    }
    pub fn finish(&self) -> Result<(), DecodeError> {
        if self.pos == self.buf.len() {
            Ok(())
        } else {
            Err(DecodeError(format!(
                "corrupt state: {} bytes left over after the end",
                self.buf.len() - self.pos
            )))
        }
    }
}

/// Dynamic state that can be saved and restored into an object built from
/// the same parameters.
pub trait Persist {
    fn save(&self, e: &mut Encoder);
    fn restore(&mut self, d: &mut Decoder) -> Result<(), DecodeError>;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_every_type() {
        let mut e = Encoder::new();
        e.i64(-5);
        e.f64(f64::NEG_INFINITY);
        e.bool(true);
        e.f64s(&[1.5, -2.0]);
        e.bytes(b"abc");
        let bytes = e.into_bytes();
        let mut d = Decoder::new(&bytes);
        assert_eq!(d.i64().unwrap(), -5);
        assert_eq!(d.f64().unwrap(), f64::NEG_INFINITY);
        assert!(d.bool().unwrap());
        let mut v = [0.0; 2];
        d.f64s_into("v", &mut v).unwrap();
        assert_eq!(v, [1.5, -2.0]);
        assert_eq!(d.bytes().unwrap(), b"abc");
        d.finish().unwrap();
    }

    #[test]
    fn rejects_truncation_and_length_mismatch() {
        let mut e = Encoder::new();
        e.f64s(&[1.0, 2.0, 3.0]);
        let bytes = e.into_bytes();
        let mut v = [0.0; 3];
        let err = Decoder::new(&bytes[..bytes.len() - 1])
            .f64s_into("v", &mut v)
            .unwrap_err();
        assert!(err.0.contains("truncated"), "{err}");
        let mut w = [0.0; 2];
        let err = Decoder::new(&bytes).f64s_into("w", &mut w).unwrap_err();
        assert!(err.0.contains("expected 2"), "{err}");
    }
}
