//! The actuator models: per effector, the aircraft file's actuator (motor lag, servo rate
//! and position limits), and failures (failed, stuck). The actuators bridge of
//! `vtol-bridges` runs the bank on the bus (failure injection from `SimControl`,
//! `EffectorCommand` and `EffectorStatus` out).
//!
//! ## The model ([`ActuatorBank`])
//! Each effector `[[effectors]]` of the aircraft file carries an actuator
//! (`vtol_dynamics::model::Actuator`): the ODE
//!
//! ```text
//! x' = clamp((u − x)/τ, ±r),   u = clamp(demand, min, max)
//! ```
//!
//! (first-order lag of time constant τ, rate limit r, range [min, max]), the same ODE the
//! engine integrates when it runs its actuators internally (`node/dynamics/src/dynamics.rs`
//! `actuator_rate`, integrated by RK4 inside the state vector). With the demand held over a
//! step (zero-order hold, as the node holds its command) the ODE has a closed-form solution,
//! which [`ActuatorBank::step`] uses, so the bank has no integration error of its own:
//! with e = u − x at the start of the step,
//! - |e| ≤ rτ (unsaturated): x(dt) = u − e·exp(−dt/τ), i.e. x + (u − x)(1 − exp(−dt/τ));
//! - |e| > rτ: x moves at the rate limit for t₁ = (|e| − rτ)/r, then lags exponentially from
//!   the error rτ: x(dt) = x + sign(e)·r·dt if dt ≤ t₁, else u − sign(e)·rτ·exp(−(dt − t₁)/τ).
//!
//! Hence |Δx| ≤ r·dt always. Last the value is clamped to [min, max] (a no-op for a state that
//! starts in range, kept as a guard). The engine's RK4 on the same ODE differs from this by
//! its truncation error, O((dt/τ)⁵) per step on the lag and O(dt) once per rate-limit switch
//! (the right-hand side has a kink there); test `matches_engine_internal_actuators`.
//!
//! ## Failures
//! - `Failed`: the effector gives nothing: its demand is replaced by the failed value (SI;
//!   by default a rotor speed or thrust goes to 0, or its minimum when 0 is out of range;
//!   other kinds stay where they are), and the actuator *lags* to it: a failed motor spins
//!   down with its rotor's time constant rather than stopping at once, as the engine does
//!   with internal actuators (the node replaces the command, its actuator states lag).
//! - `Stuck`: frozen at the value at once (a jammed servo), whatever the demand.
//! - `Healthy`: tracks the demand again from where it is.

use serde::{Deserialize, Serialize};
use vtol_dynamics::description::EffectorKind;
use vtol_dynamics::model::Aircraft;

use crate::state::EffectorHealth;

/// `[actuators]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorOptions {}

/// One effector's actuator, SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorModel {
    /// Lag time constant τ, s (> 0).
    pub time_constant_s: f64,
    /// Rate limit r, SI units per second (infinite: none).
    pub rate_limit: f64,
    /// Range, SI.
    pub min: f64,
    /// Range, SI.
    pub max: f64,
    /// What it drives (sets the default failed value).
    pub kind: EffectorKind,
}

impl ActuatorModel {
    /// The exact zero-order-hold solution of x' = clamp((u − x)/τ, ±r) over `dt` from `x`
    /// towards `u` (see the module doc), then clamped to the range.
    pub fn advance(&self, x: f64, u: f64, dt: f64) -> f64 {
        let (tau, r) = (self.time_constant_s, self.rate_limit);
        let e = u - x;
        let next = if !(r.is_finite()) || e.abs() <= r * tau {
            u - e * (-dt / tau).exp()
        } else {
            let t1 = (e.abs() - r * tau) / r;
            if dt <= t1 {
                x + e.signum() * r * dt
            } else {
                u - e.signum() * r * tau * (-(dt - t1) / tau).exp()
            }
        };
        next.clamp(self.min, self.max)
    }

    /// The value a failed effector goes to when the failure names none: a rotor speed or a
    /// thrust to 0 (its minimum when 0 is out of range), anything else where it is (`now`).
    pub fn default_failed_value(&self, now: f64) -> f64 {
        match self.kind {
            EffectorKind::RotorSpeed | EffectorKind::Thrust => 0.0f64.clamp(self.min, self.max),
            _ => now,
        }
    }
}

/// Why the bank refused something.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActuatorError {
    /// A value array of the wrong length.
    #[error("{what}: {got} values for {want} effectors")]
    Count {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The effector count.
        want: usize,
    },
    /// An effector index out of range.
    #[error("effector index {0} out of range")]
    Index(usize),
    /// A model with τ ≤ 0, a negative or NaN rate limit, or min > max.
    #[error("effector {0}: invalid actuator model (needs τ > 0, rate limit > 0, min ≤ max)")]
    Model(usize),
    /// A failure value outside the effector's range or not finite.
    #[error("effector {index}: value {value} outside [{min}, {max}]")]
    Value {
        /// Effector.
        index: usize,
        /// Refused value.
        value: f64,
        /// Range, SI.
        min: f64,
        /// Range, SI.
        max: f64,
    },
}

/// The actuators of every effector (aircraft file order): state, health, held values.
#[derive(Clone, Debug)]
pub struct ActuatorBank {
    models: Vec<ActuatorModel>,
    x: Vec<f64>,
    health: Vec<EffectorHealth>,
    held: Vec<f64>,
}

impl ActuatorBank {
    /// A bank for `aircraft`'s effectors starting at `initial_values` (SI, clamped to each
    /// range), every effector healthy.
    pub fn new(aircraft: &Aircraft, initial_values: &[f64]) -> Result<ActuatorBank, ActuatorError> {
        let models = aircraft
            .effectors
            .iter()
            .map(|e| ActuatorModel {
                time_constant_s: e.actuator.time_constant_s,
                rate_limit: e.actuator.rate_limit,
                min: e.min,
                max: e.max,
                kind: e.kind,
            })
            .collect();
        ActuatorBank::from_models(models, initial_values)
    }

    /// A bank of explicit models (tests, other tools).
    pub fn from_models(models: Vec<ActuatorModel>, initial_values: &[f64]) -> Result<ActuatorBank, ActuatorError> {
        let n = models.len();
        for (i, m) in models.iter().enumerate() {
            let ok = m.time_constant_s.is_finite() && m.time_constant_s > 0.0 && m.rate_limit > 0.0 && m.min <= m.max;
            if !ok || !m.min.is_finite() || !m.max.is_finite() {
                return Err(ActuatorError::Model(i));
            }
        }
        let mut bank = ActuatorBank { models, x: vec![0.0; n], health: vec![EffectorHealth::Healthy; n], held: vec![0.0; n] };
        bank.reset(initial_values)?;
        Ok(bank)
    }

    /// Restarts from `values` (SI, clamped), every effector healthy (a new trim point).
    pub fn reset(&mut self, values: &[f64]) -> Result<(), ActuatorError> {
        self.check_len("initial values", values)?;
        for ((x, m), &v) in self.x.iter_mut().zip(&self.models).zip(values) {
            *x = if v.is_finite() { v.clamp(m.min, m.max) } else { 0.0f64.clamp(m.min, m.max) };
        }
        self.health.fill(EffectorHealth::Healthy);
        self.held.fill(0.0);
        Ok(())
    }

    /// Restarts from `values` (SI, clamped) keeping every effector's health: stuck ones
    /// stay at their value, failed ones lag again from the new value to their failed value.
    pub fn set_values(&mut self, values: &[f64]) -> Result<(), ActuatorError> {
        self.check_len("values", values)?;
        for ((((x, m), h), held), &v) in self.x.iter_mut().zip(&self.models).zip(&self.health).zip(&self.held).zip(values) {
            *x = match h {
                EffectorHealth::Stuck => *held,
                _ if v.is_finite() => v.clamp(m.min, m.max),
                _ => 0.0f64.clamp(m.min, m.max),
            };
        }
        Ok(())
    }

    fn check_len(&self, what: &'static str, v: &[f64]) -> Result<(), ActuatorError> {
        if v.len() != self.models.len() {
            return Err(ActuatorError::Count { what, got: v.len(), want: self.models.len() });
        }
        Ok(())
    }

    /// Number of effectors.
    pub fn len(&self) -> usize {
        self.models.len()
    }

    /// True for an aircraft with no effectors.
    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    /// The models.
    pub fn models(&self) -> &[ActuatorModel] {
        &self.models
    }

    /// The achieved values, SI.
    pub fn values(&self) -> &[f64] {
        &self.x
    }

    /// Health of effector `i` (Healthy for an index out of range).
    pub fn health(&self, i: usize) -> EffectorHealth {
        self.health.get(i).copied().unwrap_or(EffectorHealth::Healthy)
    }

    /// The value a failed or stuck effector is held at (0 when healthy), SI.
    pub fn held_value(&self, i: usize) -> f64 {
        match self.health(i) {
            EffectorHealth::Healthy => 0.0,
            _ => self.held.get(i).copied().unwrap_or(0.0),
        }
    }

    /// Number of values of `demand` outside their effector's range (they are clamped by
    /// [`ActuatorBank::step`]); non-finite values count too.
    pub fn out_of_limits(&self, demand: &[f64]) -> usize {
        demand.iter().zip(&self.models).filter(|(v, m)| !(**v >= m.min && **v <= m.max)).count()
    }

    /// Sets the health of effector `i`. `value` (SI, within range) is the failed or stuck
    /// value; `None` = [`ActuatorModel::default_failed_value`] for a failure, the present
    /// value for a stuck effector. Ignored for `Healthy`.
    pub fn set_health(&mut self, i: usize, health: EffectorHealth, value: Option<f64>) -> Result<(), ActuatorError> {
        let m = *self.models.get(i).ok_or(ActuatorError::Index(i))?;
        let now = self.x[i];
        let held = match (health, value) {
            (EffectorHealth::Healthy, _) => 0.0,
            (_, Some(v)) if !(v.is_finite() && v >= m.min && v <= m.max) => {
                return Err(ActuatorError::Value { index: i, value: v, min: m.min, max: m.max })
            }
            (_, Some(v)) => v,
            (EffectorHealth::Failed, None) => m.default_failed_value(now),
            (EffectorHealth::Stuck, None) => now,
        };
        self.health[i] = health;
        self.held[i] = held;
        if health == EffectorHealth::Stuck {
            self.x[i] = held;
        }
        Ok(())
    }

    /// Advances every actuator by `dt` with `demand` (SI, aircraft order) held: healthy
    /// effectors towards the demand clamped to their range, failed ones towards their failed
    /// value, stuck ones not at all (module doc). Returns the achieved values. A demand of
    /// the wrong length is refused.
    pub fn step(&mut self, demand: &[f64], dt: f64) -> Result<&[f64], ActuatorError> {
        self.check_len("demand", demand)?;
        for ((((x, m), h), &held), &d) in self.x.iter_mut().zip(&self.models).zip(&self.health).zip(&self.held).zip(demand) {
            *x = match h {
                EffectorHealth::Healthy => {
                    let u = if d.is_finite() { d.clamp(m.min, m.max) } else { *x };
                    m.advance(*x, u, dt)
                }
                EffectorHealth::Failed => m.advance(*x, held, dt),
                EffectorHealth::Stuck => held,
            };
        }
        Ok(&self.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lag(tau: f64, rate: f64, min: f64, max: f64) -> ActuatorModel {
        ActuatorModel { time_constant_s: tau, rate_limit: rate, min, max, kind: EffectorKind::RotorSpeed }
    }

    #[test]
    fn lag_step_response_is_exact() {
        // The closed form has no integration error: only rounding (a few ulp of 1 per step
        // over 1000 steps: 1e-12 is far above it and far below any modelling effect).
        let tau = 0.2;
        let dt = 1e-3;
        let mut bank = ActuatorBank::from_models(vec![lag(tau, f64::INFINITY, 0.0, 10.0)], &[0.0]).unwrap();
        for k in 1..=1000 {
            let x = bank.step(&[1.0], dt).unwrap()[0];
            if k % 50 == 0 {
                let t = k as f64 * dt;
                let want = 1.0 - (-t / tau).exp();
                assert!((x - want).abs() < 1e-12, "t = {t}: {x} vs {want}");
            }
        }
    }

    #[test]
    fn rate_limit_bounds_every_step_then_lags() {
        // τ = 0.08 s, r = 1 rad/s: from 0 to 1 the rate limit holds until |e| = rτ = 0.08,
        // i.e. for t₁ = 0.92 s, then the exponential from 0.08.
        let (tau, r, dt) = (0.08, 1.0, 1e-3);
        let mut bank = ActuatorBank::from_models(vec![lag(tau, r, -2.0, 2.0)], &[0.0]).unwrap();
        let mut prev = 0.0;
        for k in 1..=2000 {
            let x = bank.step(&[1.0], dt).unwrap()[0];
            assert!(x - prev <= r * dt + 1e-15, "step {k}: {}", x - prev);
            assert!(x >= prev - 1e-15);
            let t = k as f64 * dt;
            let want = if t <= 0.92 { r * t } else { 1.0 - r * tau * (-(t - 0.92) / tau).exp() };
            assert!((x - want).abs() < 1e-12, "t = {t}: {x} vs {want}");
            prev = x;
        }
    }

    #[test]
    fn range_clamps_the_demand() {
        let mut bank = ActuatorBank::from_models(vec![lag(0.01, f64::INFINITY, 0.0, 100.0)], &[50.0]).unwrap();
        assert_eq!(bank.out_of_limits(&[150.0]), 1);
        assert_eq!(bank.out_of_limits(&[f64::NAN]), 1);
        assert_eq!(bank.out_of_limits(&[100.0]), 0);
        for _ in 0..2000 {
            bank.step(&[150.0], 1e-3).unwrap();
        }
        let x = bank.values()[0];
        assert!(x <= 100.0 && x > 100.0 - 1e-9, "{x}");
        // A NaN demand holds the present target instead of poisoning the state.
        bank.step(&[f64::NAN], 1e-3).unwrap();
        assert!(bank.values()[0].is_finite());
        assert!(bank.step(&[1.0, 2.0], 1e-3).is_err());
        assert!(ActuatorBank::from_models(vec![lag(0.0, 1.0, 0.0, 1.0)], &[0.0]).is_err());
        assert!(ActuatorBank::from_models(vec![lag(0.1, 1.0, 1.0, 0.0)], &[0.0]).is_err());
    }

    #[test]
    fn failed_rotor_spins_down_with_its_lag_and_stuck_freezes() {
        let tau = 0.2;
        let rotor = lag(tau, f64::INFINITY, 0.0, 180.0);
        let servo = ActuatorModel { kind: EffectorKind::Deflection, ..lag(0.05, 1.0, -0.5, 0.5) };
        let mut bank = ActuatorBank::from_models(vec![rotor, servo], &[150.0, 0.1]).unwrap();
        bank.set_health(0, EffectorHealth::Failed, None).unwrap();
        bank.set_health(1, EffectorHealth::Stuck, None).unwrap();
        assert_eq!(bank.held_value(0), 0.0);
        assert_eq!(bank.held_value(1), 0.1);
        for _ in 0..200 {
            bank.step(&[150.0, -0.4], 1e-3).unwrap();
        }
        // 0.2 s = one τ: 150·e⁻¹ left, whatever the demand.
        assert!((bank.values()[0] - 150.0 * (-1.0f64).exp()).abs() < 1e-9, "{}", bank.values()[0]);
        assert_eq!(bank.values()[1], 0.1);
        // Stuck at a given value: at once.
        bank.set_health(1, EffectorHealth::Stuck, Some(-0.3)).unwrap();
        assert_eq!(bank.values()[1], -0.3);
        assert!(bank.set_health(1, EffectorHealth::Stuck, Some(0.9)).is_err());
        assert!(bank.set_health(5, EffectorHealth::Failed, None).is_err());
        // Cleared: tracks the demand again from where it is.
        bank.set_health(0, EffectorHealth::Healthy, None).unwrap();
        assert_eq!(bank.held_value(0), 0.0);
        let before = bank.values()[0];
        bank.step(&[150.0, -0.4], 1e-3).unwrap();
        assert!(bank.values()[0] > before);
        // A reset heals everything.
        bank.reset(&[10.0, 0.0]).unwrap();
        assert_eq!(bank.health(1), EffectorHealth::Healthy);
    }

    #[test]
    fn matches_engine_internal_actuators() {
        use vtol_dynamics::dynamics::Environment;
        use vtol_dynamics::integrate::Rk4;
        use vtol_dynamics::model::ActuatorMode;
        use vtol_dynamics::state::{RigidBody, ACTUATORS};
        let loaded = crate::aircraft::example("lift_cruise.toml", ActuatorMode::Internal);
        let ac = &loaded.aircraft;
        let n = ac.n_effectors();
        let initial: Vec<f64> = ac.effectors.iter().map(|e| e.clamp(0.5 * (e.min + e.max))).collect();
        // Demand: each effector towards 90 % of its range (rotors from mid-range: unsaturated
        // lag; the 60 °/s servos by 0.4 of their range: rate-limited, then the lag).
        let demand: Vec<f64> = ac.effectors.iter().map(|e| e.min + 0.9 * (e.max - e.min)).collect();
        let mut x = vec![0.0; ac.n_states()];
        RigidBody::at_rest().write(&mut x);
        x[ACTUATORS..ACTUATORS + n].copy_from_slice(&initial);
        let mut bank = ActuatorBank::new(ac, &initial).unwrap();
        let mut rk4 = Rk4::for_aircraft(ac);
        let env = Environment::default();
        let dt = 1e-3;
        let mut worst = vec![0.0f64; n];
        for _ in 0..400 {
            rk4.step(ac, &mut x, &demand, &env, dt);
            let b = bank.step(&demand, dt).unwrap();
            for i in 0..n {
                let range = ac.effectors[i].max - ac.effectors[i].min;
                worst[i] = worst[i].max((x[ACTUATORS + i] - b[i]).abs() / range);
            }
        }
        // Stated bounds, relative to each range. Unsaturated lags (the rotors) agree to
        // 1e-11: RK4's error on a linear lag is (dt/τ)⁵/120 per step ≈ 3e-11 of the error at
        // dt/τ = 1/200, shrinking with it (measured 7.7e-13). Rate-limited servos (60 °/s,
        // τ = 0.08 s, 0.4 of their range to go) differ by RK4's error across the one kink
        // where the rate limit releases, O(r·dt²/τ): bound 1e-8 (measured 1.1e-9).
        for (i, e) in ac.effectors.iter().enumerate() {
            let bound = if e.actuator.rate_limit.is_finite() { 1e-8 } else { 1e-11 };
            assert!(worst[i] < bound, "{}: {:e}", e.name, worst[i]);
        }
        let servo = ac.effectors.iter().position(|e| e.actuator.rate_limit.is_finite()).unwrap();
        let e = &ac.effectors[servo];
        assert!(0.4 * (e.max - e.min) > e.actuator.rate_limit * e.actuator.time_constant_s, "the servo case must saturate");
        eprintln!("bank vs engine RK4, worst |Δ|/range per effector: {worst:?}");
    }
}
