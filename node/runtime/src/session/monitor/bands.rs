//! The flight-envelope bands of a session (`[bands]` of a session file): altitude held,
//! sideslip held, no effector saturated for long, the airspeed commands met. Checked on every
//! state as it arrives (bounded memory: a few numbers per band), reported at the end beside
//! the tracking of the stick commands ([`super::tracking`]).

use serde::{Deserialize, Serialize};
use vtol_control::fcs::wingborne::BLEND_FROM_M_S;
use vtol_control::schedule::{locate, STOPPED_FRACTION};

/// `[bands]` of a session file: each band is checked when it is given.
///
/// ```toml
/// [bands]
/// altitude_m = 5.0       # |altitude − the first state's| at every state
/// sideslip_deg = 3.0     # |β| above the airspeed where the turn is coordinated
/// saturation_s = 0.5     # longest time an effector sits on a limit
/// speed_m_s = 1.0        # |V − V_cmd| from settle_s after each airspeed command on
/// settle_s = 5.0
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bands {
    /// Largest altitude deviation from the start, m.
    pub altitude_m: Option<f64>,
    /// Largest sideslip above [`BLEND_FROM_M_S`], deg (below, a hovering aircraft's β has
    /// no meaning).
    pub sideslip_deg: Option<f64>,
    /// Longest stretch an effector may sit on one of its limits, s; an effector on a limit
    /// where the schedule trims it (within `vtol_control::schedule::STOPPED_FRACTION` of its
    /// range: a lift rotor stopped in cruise, the pusher stopped in hover) is parked there,
    /// not saturated.
    pub saturation_s: Option<f64>,
    /// Band of the airspeed about its command (the speed axis's), m/s.
    pub speed_m_s: Option<f64>,
    /// Time each airspeed command has to enter `speed_m_s`, s (default 5).
    pub settle_s: Option<f64>,
}

/// Default of [`Bands::settle_s`], s.
pub const DEFAULT_SPEED_SETTLE_S: f64 = 5.0;

impl Bands {
    /// Refuses non-positive or non-finite bands, naming the key.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let keys = [
            ("altitude_m", self.altitude_m),
            ("sideslip_deg", self.sideslip_deg),
            ("saturation_s", self.saturation_s),
            ("speed_m_s", self.speed_m_s),
            ("settle_s", self.settle_s),
        ];
        for (k, v) in keys {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err((k, format!("{v} must be a positive number")));
            }
        }
        Ok(())
    }

    /// No band given.
    pub fn is_empty(&self) -> bool {
        *self == Bands::default()
    }
}

/// How the flight stayed in one band.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandReport {
    /// "altitude", "sideslip", "saturation", "speed".
    pub band: String,
    /// The band's limit, in `unit`.
    pub limit: f64,
    /// Unit of `limit` and `worst`.
    pub unit: String,
    /// The worst value seen (deviation, sideslip, saturated stretch, speed error after settling).
    pub worst: f64,
    /// When the worst value was seen, s (the start of a saturated stretch).
    pub at_s: f64,
    /// What the worst value was of (the effector, or the airspeed command).
    pub detail: String,
    /// Within the band throughout.
    pub pass: bool,
}

/// The bands checked one state at a time.
#[derive(Clone, Debug)]
pub struct BandWatch {
    bands: Bands,
    limits: Vec<(f64, f64)>,
    names: Vec<String>,
    /// The schedule's trim effectors at each grid airspeed.
    trims: Vec<(f64, Vec<f64>)>,
    /// Airspeed of the last state, m/s.
    airspeed: f64,
    h0: Option<f64>,
    altitude: (f64, f64),
    sideslip: (f64, f64),
    /// Per effector: since when it sits on a limit.
    on_limit_since: Vec<Option<f64>>,
    saturation: (f64, f64, usize),
    /// The airspeed command in force and since when.
    speed_cmd: Option<(f64, f64)>,
    speed: (f64, f64, f64),
    /// The airspeed command for the plot: (t, m/s), at most one per `plot_dt` s.
    speed_plot: Vec<(f64, f64)>,
    plot_dt: f64,
}

/// Airspeed commands kept for the plot: below twice this many (the spacing doubles).
pub const PLOT_COMMANDS: usize = 2000;

impl BandWatch {
    /// Watches `bands` over effectors with these limits and names; `trims`: the schedule's
    /// trim effector values at each grid airspeed (empty: nothing is parked).
    pub fn new(bands: Bands, limits: Vec<(f64, f64)>, names: Vec<String>, trims: Vec<(f64, Vec<f64>)>) -> BandWatch {
        let n = limits.len();
        BandWatch {
            bands,
            limits,
            names,
            trims,
            airspeed: 0.0,
            h0: None,
            altitude: (0.0, 0.0),
            sideslip: (0.0, 0.0),
            on_limit_since: vec![None; n],
            saturation: (0.0, 0.0, 0),
            speed_cmd: None,
            speed: (0.0, 0.0, f64::NAN),
            speed_plot: Vec::new(),
            plot_dt: 0.05,
        }
    }

    /// The airspeed command (m/s) in force from `t` on (NaN: none).
    pub fn speed_command(&mut self, t: f64, v_cmd: f64) {
        if !v_cmd.is_finite() {
            return;
        }
        if self.speed_cmd.is_none_or(|(c, _)| c.to_bits() != v_cmd.to_bits()) {
            self.speed_cmd = Some((v_cmd, t));
        }
        if self.speed_plot.last().is_none_or(|(t0, _)| t - t0 >= self.plot_dt) {
            self.speed_plot.push((t, v_cmd));
            if self.speed_plot.len() >= 2 * PLOT_COMMANDS {
                let mut k = 0;
                self.speed_plot.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.plot_dt *= 2.0;
            }
        }
    }

    /// The airspeed commands kept for the plot, (t s, m/s).
    pub fn speed_commands(&self) -> &[(f64, f64)] {
        &self.speed_plot
    }

    /// The bands checked.
    pub fn bands(&self) -> &Bands {
        &self.bands
    }

    /// A state at `t`: altitude (m), airspeed (m/s), sideslip (rad).
    pub fn state(&mut self, t: f64, altitude: f64, airspeed: f64, beta: f64) {
        self.airspeed = airspeed;
        let h0 = *self.h0.get_or_insert(altitude);
        let dh = (altitude - h0).abs();
        if dh > self.altitude.0 {
            self.altitude = (dh, t);
        }
        if airspeed > BLEND_FROM_M_S && beta.abs() > self.sideslip.0 {
            self.sideslip = (beta.abs(), t);
        }
        let settle = self.bands.settle_s.unwrap_or(DEFAULT_SPEED_SETTLE_S);
        if let Some((c, since)) = self.speed_cmd {
            let e = (airspeed - c).abs();
            if t - since >= settle && e > self.speed.0 {
                self.speed = (e, t, c);
            }
        }
    }

    /// The schedule's trim of effector `i` at the last state's airspeed (None: no schedule).
    fn trim_of(&self, i: usize) -> Option<f64> {
        let grid: Vec<f64> = self.trims.iter().map(|p| p.0).collect();
        match grid.len() {
            0 => None,
            1 => self.trims[0].1.get(i).copied(),
            _ => {
                let (k, t) = locate(&grid, self.airspeed);
                let (a, b) = (self.trims[k].1.get(i)?, self.trims[k + 1].1.get(i)?);
                Some(a + t * (b - a))
            }
        }
    }

    /// The effector demands of the step at `t` (SI, aircraft order).
    pub fn demand(&mut self, t: f64, values: &[f64]) {
        for (i, v) in values.iter().enumerate().take(self.limits.len()) {
            let (lo, hi) = self.limits[i];
            let tol = 1e-6 * (hi - lo).abs().max(1e-12);
            let near = STOPPED_FRACTION * (hi - lo);
            let trim = self.trim_of(i);
            let parked_lo = trim.is_some_and(|u| u - lo < near);
            let parked_hi = trim.is_some_and(|u| hi - u < near);
            let on = (*v <= lo + tol && !parked_lo) || (*v >= hi - tol && !parked_hi);
            match (on, self.on_limit_since[i]) {
                (true, None) => self.on_limit_since[i] = Some(t),
                (true, Some(since)) if t - since > self.saturation.0 => self.saturation = (t - since, since, i),
                (false, Some(_)) => self.on_limit_since[i] = None,
                _ => {}
            }
        }
    }

    /// The reports of the bands given.
    pub fn reports(&self) -> Vec<BandReport> {
        let b = &self.bands;
        let mut out = Vec::new();
        let mut push = |band: &str, limit: Option<f64>, unit: &str, worst: f64, at_s: f64, detail: String| {
            if let Some(limit) = limit {
                out.push(BandReport { band: band.into(), limit, unit: unit.into(), worst, at_s, detail, pass: worst <= limit });
            }
        };
        push("altitude", b.altitude_m, "m", self.altitude.0, self.altitude.1, "from the start".into());
        push("sideslip", b.sideslip_deg, "deg", self.sideslip.0.to_degrees(), self.sideslip.1, format!("above {BLEND_FROM_M_S} m/s"));
        let name = match self.saturation.0 > 0.0 {
            true => self.names.get(self.saturation.2).cloned().unwrap_or_default(),
            false => "none".into(),
        };
        push("saturation", b.saturation_s, "s", self.saturation.0, self.saturation.1, name);
        let settle = b.settle_s.unwrap_or(DEFAULT_SPEED_SETTLE_S);
        push("speed", b.speed_m_s, "m/s", self.speed.0, self.speed.1, format!("command {:.2} m/s, {settle} s after it", self.speed.2));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Bands {
        Bands { altitude_m: Some(5.0), sideslip_deg: Some(3.0), saturation_s: Some(0.5), speed_m_s: Some(1.0), settle_s: Some(5.0) }
    }

    #[test]
    fn each_band_sees_its_worst_and_a_parked_rotor_is_not_saturated() {
        let limits = vec![(0.0, 100.0), (0.0, 100.0)];
        // The schedule trims lift_1 at 50 in hover, at 2 (parked) at 40 m/s; the pusher at 50.
        let trims = vec![(0.0, vec![50.0, 50.0]), (40.0, vec![2.0, 50.0])];
        let mut w = BandWatch::new(all(), limits, vec!["lift_1".into(), "pusher".into()], trims);
        let dt = 0.01;
        for k in 0..2000 {
            let t = k as f64 * dt;
            // The command steps to 10 m/s at 1 s; the airspeed follows with τ = 1 s.
            let cmd = if t >= 1.0 { 10.0 } else { 0.0 };
            w.speed_command(t, cmd);
            let v = if t >= 1.0 { 10.0 * (1.0 - (-(t - 1.0)).exp()) } else { 0.0 };
            let beta = if v > 12.0 { 0.1 } else { 0.02 };
            // 40 m/s from the point of view of the parking (the airspeed of the last state).
            w.state(t, 50.0 + 2.0 * (t / 20.0), v, beta);
            w.airspeed = 40.0;
            // lift_1 parked at 0 throughout; the pusher on its maximum 0.3 s from 5 s.
            let pusher = if (5.0..5.3).contains(&t) { 100.0 } else { 50.0 };
            w.demand(t, &[0.0, pusher]);
        }
        let r = w.reports();
        let get = |n: &str| r.iter().find(|b| b.band == n).unwrap().clone();
        assert!(get("altitude").pass && (get("altitude").worst - 2.0 * 19.99 / 20.0).abs() < 1e-9);
        // Below 12 m/s the sideslip is not checked.
        assert_eq!(get("sideslip").worst, 0.0);
        let sat = get("saturation");
        assert!(sat.pass && sat.detail == "pusher" && (sat.worst - 0.29).abs() < 1e-6, "{sat:?}");
        // e^(−5) · 10 = 0.067 m/s after 5 s.
        let sp = get("speed");
        assert!(sp.pass && (sp.worst - 10.0 * (-5f64).exp()).abs() < 1e-3, "{sp:?}");
        // A slower response fails the speed band; a longer saturation fails that band.
        let mut slow = BandWatch::new(all(), vec![(0.0, 1.0)], vec!["x".into()], Vec::new());
        for k in 0..2000 {
            let t = k as f64 * dt;
            slow.speed_command(t, 10.0);
            slow.state(t, 50.0, 10.0 * (1.0 - (-t / 3.0).exp()), 0.0);
            slow.demand(t, &[if t < 1.0 { 1.0 } else { 0.5 }]);
        }
        let r = slow.reports();
        assert!(!r.iter().find(|b| b.band == "speed").unwrap().pass);
        assert!(!r.iter().find(|b| b.band == "saturation").unwrap().pass);
        assert!(Bands { settle_s: Some(0.0), ..all() }.check().is_err());
        assert!(all().check().is_ok() && Bands::default().is_empty());
    }
}
