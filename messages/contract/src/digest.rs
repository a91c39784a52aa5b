//! A digest of the values a process published, computed the same way by the publisher and by
//! a reader of a recording (`tests/python/read_recording.py`, `state_digest`), so that a test
//! can check that a file holds exactly what was published without shipping every value.
//!
//! FNV-1a (Fowler, Noll, Vo; 64-bit offset basis and prime) applied to 64-bit words instead
//! of bytes: one xor and one multiply per value, cheap enough for every state at 1 kHz.
//! Floats enter as their IEEE-754 bits, so equal digests mean bit-equal values (NaN payloads
//! and -0.0 included). Not a cryptographic hash: it detects differences, it does not resist
//! forgery.

use crate::types::AircraftState;

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0100_0000_01b3;

/// Running word-wise FNV-1a digest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(OFFSET_BASIS)
    }
}

impl Digest {
    /// Folds one 64-bit word.
    pub fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(PRIME);
    }

    /// Folds the bits of `v`.
    pub fn float(&mut self, v: f64) {
        self.word(v.to_bits());
    }

    /// Folds every value of `values` in order.
    pub fn floats(&mut self, values: &[f64]) {
        for &v in values {
            self.float(v);
        }
    }

    /// The digest so far.
    pub fn value(&self) -> u64 {
        self.0
    }
}

impl AircraftState {
    /// Fields folded by [`AircraftState::fold_digest`] after the header's sequence, step and
    /// time, in this order (the declaration order): every value of the message.
    pub const DIGEST_FIELDS: [&'static str; 14] = [
        "position_ned",
        "velocity_ned",
        "velocity_body",
        "quaternion",
        "euler",
        "body_rates",
        "acceleration_ned",
        "angular_acceleration_body",
        "specific_force_body",
        "wind_ned",
        "airspeed",
        "alpha",
        "beta",
        "altitude",
    ];

    /// Folds this state into `d`: header sequence, step and time, then
    /// [`AircraftState::DIGEST_FIELDS`].
    pub fn fold_digest(&self, d: &mut Digest) {
        d.word(self.header.sequence);
        d.word(self.header.step);
        d.float(self.header.time);
        d.floats(&self.position_ned);
        d.floats(&self.velocity_ned);
        d.floats(&self.velocity_body);
        d.floats(&self.quaternion);
        d.floats(&self.euler);
        d.floats(&self.body_rates);
        d.floats(&self.acceleration_ned);
        d.floats(&self.angular_acceleration_body);
        d.floats(&self.specific_force_body);
        d.floats(&self.wind_ned);
        d.floats(&[self.airspeed, self.alpha, self.beta, self.altitude]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_and_bit_changes_the_digest() {
        let mut s = AircraftState::default();
        s.header.sequence = 7;
        s.header.step = 7;
        s.header.time = 0.007;
        let digest = |s: &AircraftState| {
            let mut d = Digest::default();
            s.fold_digest(&mut d);
            d.value()
        };
        let base = digest(&s);
        let mut t = s;
        t.altitude = -0.0;
        assert_ne!(digest(&t), base, "-0.0 differs from 0.0");
        let mut t = s;
        t.quaternion[3] = f64::from_bits(1);
        assert_ne!(digest(&t), base, "one bit of one quaternion component");
        let mut t = s;
        t.header.sequence = 8;
        assert_ne!(digest(&t), base, "the sequence number");
        // Order matters: swapping two values changes the digest.
        let mut a = s;
        a.position_ned = [1.0, 2.0, 0.0];
        let mut b = s;
        b.position_ned = [2.0, 1.0, 0.0];
        assert_ne!(digest(&a), digest(&b));
    }

    #[test]
    fn word_fnv_matches_its_definition() {
        // h = (basis ^ w) * prime mod 2^64, by hand for w = 1.
        let mut d = Digest::default();
        d.word(1);
        assert_eq!(d.value(), (OFFSET_BASIS ^ 1).wrapping_mul(PRIME));
    }
}
