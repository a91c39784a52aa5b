//! The criterion of the optimal trim as a weighted sum of terms, each the maximum (or, for
//! power, the sum) of one rotor quantity normalised by its value at the minimum-norm trim;
//! the p-norm smooth maximum of the kernel search's gradient stages (module doc of
//! `optimal_trim`).

use crate::rotor::RotorOutput;

/// What the optimal trim minimises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    /// Sum of the rotor shaft powers.
    Power,
    /// Largest rotor thrust (the failure case's sizing criterion, paper section 10).
    MaxThrust,
    /// Largest |rotor torque| (motor sizing).
    MaxTorque,
    /// w_P·P/P₀ + w_T·T_max/T₀ + w_Q·Q_max/Q₀, each term normalised by its value at the
    /// minimum-norm trim.
    Weighted {
        /// Weight of the total shaft power (per W).
        power: f64,
        /// Weight of the largest rotor thrust (per N).
        max_thrust: f64,
        /// Weight of the largest rotor torque (per N·m).
        max_torque: f64,
    },
}

impl Criterion {
    /// The criterion’s name, as in files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Criterion::Power => "power",
            Criterion::MaxThrust => "max rotor thrust",
            Criterion::MaxTorque => "max rotor torque",
            Criterion::Weighted { .. } => "weighted sum",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Quantity {
    Power,
    Thrust,
    Torque,
}

/// Σ weight · max(components of quantity) / scale.
#[derive(Clone, Debug)]
pub(crate) struct Terms {
    pub list: Vec<(Quantity, f64, f64)>,
}

pub(crate) fn components(q: Quantity, rotors: &[RotorOutput], out: &mut Vec<f64>) {
    out.clear();
    match q {
        Quantity::Power => out.push(rotors.iter().map(|r| r.power_w).sum()),
        Quantity::Thrust => out.extend(rotors.iter().map(|r| r.thrust_n)),
        Quantity::Torque => out.extend(rotors.iter().map(|r| r.torque_nm.abs())),
    }
}

pub(super) fn max_of(q: Quantity, rotors: &[RotorOutput]) -> f64 {
    match q {
        Quantity::Power => rotors.iter().map(|r| r.power_w).sum(),
        Quantity::Thrust => rotors.iter().map(|r| r.thrust_n).fold(f64::NEG_INFINITY, f64::max),
        Quantity::Torque => rotors.iter().map(|r| r.torque_nm.abs()).fold(f64::NEG_INFINITY, f64::max),
    }
}

/// max·(Σ (max(c,0)/max)^k)^(1/k): the p-norm, computed without overflow.
fn smooth_max(c: &[f64], k: f64) -> f64 {
    let m = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if c.len() == 1 || !k.is_finite() || m <= 0.0 {
        return m;
    }
    m * c.iter().map(|v| (v.max(0.0) / m).powf(k)).sum::<f64>().powf(1.0 / k)
}

impl Terms {
    pub(super) fn new(criterion: Criterion, reference: &[RotorOutput]) -> Self {
        let scale = |q| max_of(q, reference).abs().max(1e-9);
        let list = match criterion {
            Criterion::Power => vec![(Quantity::Power, 1.0, scale(Quantity::Power))],
            Criterion::MaxThrust => vec![(Quantity::Thrust, 1.0, scale(Quantity::Thrust))],
            Criterion::MaxTorque => vec![(Quantity::Torque, 1.0, scale(Quantity::Torque))],
            Criterion::Weighted { power, max_thrust, max_torque } => {
                [(Quantity::Power, power), (Quantity::Thrust, max_thrust), (Quantity::Torque, max_torque)]
                    .into_iter()
                    .filter(|(_, w)| *w != 0.0)
                    .map(|(q, w)| (q, w, scale(q)))
                    .collect()
            }
        };
        Self { list }
    }

    /// Normalised criterion; `k` infinite for the exact maxima.
    pub fn value(&self, rotors: &[RotorOutput], k: f64, buf: &mut Vec<f64>) -> f64 {
        let mut v = 0.0;
        for &(q, w, s) in &self.list {
            components(q, rotors, buf);
            v += w * smooth_max(buf, k) / s;
        }
        v
    }

    pub fn smooth(&self) -> bool {
        self.list.iter().all(|(q, _, _)| *q == Quantity::Power)
    }

    /// The criterion in its physical unit (undoes the normalisation of a single term).
    pub(super) fn physical(&self, normalised: f64) -> f64 {
        if self.list.len() == 1 {
            normalised * self.list[0].2
        } else {
            normalised
        }
    }
}
