//! What a waypoint flight ([`super::flight::fly`]) shows: a text summary, a failure given
//! as `EFFECTOR@TIME`, and the curves of its plots (plan track, altitude, commands and
//! achieved effectors as fractions of their ranges) for a plotting crate to draw.

use vtol_dynamics::simulation::EffectorHealth;

use super::flight::{FailureEvent, FlightReport};
use super::Limits;

impl FailureEvent {
    /// `EFFECTOR@TIME` (the effector fails: a rotor stops) or `EFFECTOR@TIME:stuck`.
    pub fn parse(spec: &str) -> Result<FailureEvent, String> {
        let (name, rest) = spec.split_once('@').ok_or_else(|| format!("`{spec}`: expected EFFECTOR@TIME[:stuck]"))?;
        let (time, health) = match rest.split_once(':') {
            Some((t, "stuck")) => (t, EffectorHealth::Stuck),
            Some((_, other)) => return Err(format!("`{spec}`: `{other}` is not `stuck`")),
            None => (rest, EffectorHealth::Failed),
        };
        let at_s: f64 = time.parse().map_err(|_| format!("`{spec}`: `{time}` is not a time in seconds"))?;
        let at_s = vtol_dynamics::limits::TIMEOUT_S.check_or_zero("failure time", at_s).map_err(|e| e.to_string())?;
        Ok(FailureEvent { effector: name.to_string(), at_s, health })
    }
}

/// One curve: name and (x, y) points.
pub type Curve = (String, Vec<(f64, f64)>);

/// One panel of the time-history plot.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelCurves {
    /// Panel title.
    pub title: String,
    /// Y axis label.
    pub y_label: String,
    /// Its curves.
    pub curves: Vec<Curve>,
}

impl FlightReport {
    /// One line per waypoint and the verdict.
    pub fn summary(&self) -> String {
        let mut out = format!(
            "{} on \"{}\": {} in {:.1} s ({} controller steps, {} outside the effector ranges)\n",
            self.controller,
            self.trajectory,
            if self.completed { "every waypoint reached" } else { "NOT every waypoint reached" },
            self.end_time_s,
            self.controller_steps,
            self.steps_outside_limits
        );
        for (i, w) in self.waypoints.iter().enumerate() {
            let when = w.reached_at_s.map_or("not reached".to_string(), |t| format!("reached at {t:.1} s"));
            out.push_str(&format!("  waypoint {i}: {when}, closest {:.2} m (tolerance {:.1} m)\n", w.closest_m, w.tolerance_m));
        }
        if self.design_airspeeds_m_s.len() > 1 {
            let at: Vec<String> = self.design_airspeeds_m_s.iter().map(|v| format!("{v}")).collect();
            out.push_str(&format!("  designs at {} m/s, {} switches\n", at.join(", "), self.switches.len()));
            for s in &self.switches {
                out.push_str(&format!(
                    "    at {:.1} s (airspeed {:.1} m/s): {} → {} m/s design\n",
                    s.at_s, s.airspeed_m_s, s.from_m_s, s.to_m_s
                ));
            }
        }
        if let Some(q) = &self.qp {
            out.push_str(&format!("  mpc: {} QPs solved, {} iterations at most\n", q.solves, q.max_iterations));
        }
        if let Some(c) = &self.lmi_certificate {
            out.push_str(&format!(
                "  lmi certificate: λmin(P) = {:.3e}, λmax(Lyapunov) = {:.3e}\n",
                c.p_min_eigenvalue, c.lyapunov_max_eigenvalue
            ));
        }
        out
    }

    /// The plan track (east, north) of the aircraft and of the reference, m.
    pub fn track(&self) -> Vec<Curve> {
        let flown = self.samples.iter().map(|s| (s.position_ned[1], s.position_ned[0])).collect();
        let reference = self.samples.iter().map(|s| (s.reference.position_ned[1], s.reference.position_ned[0])).collect();
        vec![("flown".into(), flown), ("reference".into(), reference)]
    }

    /// Altitude, then commands and achieved effectors as fractions of their ranges
    /// (0 at the minimum, 1 at the maximum), against time.
    pub fn panels(&self, limits: &Limits) -> Vec<PanelCurves> {
        let t = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> { self.samples.iter().enumerate().map(|(i, s)| (s.t_s, f(i))).collect() };
        let altitude = vec![
            ("altitude".to_string(), t(&|i| -self.samples[i].position_ned[2])),
            ("reference".to_string(), t(&|i| -self.samples[i].reference.position_ned[2])),
        ];
        let fraction = |v: f64, j: usize| (v - limits.min[j]) / (limits.max[j] - limits.min[j]);
        let per_effector = |commands: bool| -> Vec<Curve> {
            (0..self.effector_names.len())
                .map(|j| {
                    let pick = |i: usize| {
                        let s = &self.samples[i];
                        fraction(if commands { s.commands[j] } else { s.effectors[j] }, j)
                    };
                    (self.effector_names[j].clone(), t(&pick))
                })
                .collect()
        };
        vec![
            PanelCurves { title: "altitude".into(), y_label: "m".into(), curves: altitude },
            PanelCurves { title: "commands".into(), y_label: "fraction of range".into(), curves: per_effector(true) },
            PanelCurves { title: "effectors (achieved)".into(), y_label: "fraction of range".into(), curves: per_effector(false) },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_specs() {
        let f = FailureEvent::parse("lift_1@10").unwrap();
        assert_eq!((f.effector.as_str(), f.at_s, f.health), ("lift_1", 10.0, EffectorHealth::Failed));
        assert_eq!(FailureEvent::parse("rudder@2.5:stuck").unwrap().health, EffectorHealth::Stuck);
        assert!(FailureEvent::parse("lift_1").is_err());
        assert!(FailureEvent::parse("lift_1@x").is_err());
    }
}
