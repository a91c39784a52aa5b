//! What an FMU carries beside its aircraft file: `resources/settings.txt`, written by
//! `vtol fmu` and read when an instance is made. One `key = value` a line; `set` repeats.

use std::fmt::Write as _;

/// The FMU's build-time choices: the aircraft file (in `resources/`), its overrides, and
/// the parameters' start values.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The aircraft file's name inside `resources/`.
    pub aircraft_file: String,
    /// `PATH=VALUE` overrides of the file (the command line's `--set`).
    pub overrides: Vec<String>,
    /// Trim airspeed, m/s.
    pub trim_airspeed_m_s: f64,
    /// Trim climb rate, m/s.
    pub trim_climb_rate_m_s: f64,
    /// Trim altitude, m.
    pub trim_altitude_m: f64,
    /// The engine's fixed step, s.
    pub engine_dt_s: f64,
}

impl Settings {
    /// The text of `settings.txt`.
    pub fn to_text(&self) -> String {
        let mut s = String::from("# Written by `vtol fmu`; read by the FMU's library when it is instantiated.\n");
        let _ = writeln!(s, "aircraft = {}", self.aircraft_file);
        for o in &self.overrides {
            let _ = writeln!(s, "set = {o}");
        }
        let _ = writeln!(s, "trim_airspeed_m_s = {:?}", self.trim_airspeed_m_s);
        let _ = writeln!(s, "trim_climb_rate_m_s = {:?}", self.trim_climb_rate_m_s);
        let _ = writeln!(s, "trim_altitude_m = {:?}", self.trim_altitude_m);
        let _ = writeln!(s, "engine_dt_s = {:?}", self.engine_dt_s);
        s
    }

    /// Reads `settings.txt` (named `source` in messages).
    pub fn parse(text: &str, source: &str) -> Result<Self, String> {
        let mut s = Settings {
            aircraft_file: String::new(),
            overrides: Vec::new(),
            trim_airspeed_m_s: 0.0,
            trim_climb_rate_m_s: 0.0,
            trim_altitude_m: 0.0,
            engine_dt_s: 0.004,
        };
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let Some((key, value)) = line.split_once('=').map(|(k, v)| (k.trim(), v.trim())) else {
                return Err(format!("{source}:{}: expected `key = value`, got `{line}`", n + 1));
            };
            let number = || {
                value
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("{source}:{}: {key}: `{value}` is not a finite number", n + 1))
            };
            match key {
                "aircraft" => s.aircraft_file = value.to_string(),
                "set" => s.overrides.push(value.to_string()),
                "trim_airspeed_m_s" => s.trim_airspeed_m_s = number()?,
                "trim_climb_rate_m_s" => s.trim_climb_rate_m_s = number()?,
                "trim_altitude_m" => s.trim_altitude_m = number()?,
                "engine_dt_s" => s.engine_dt_s = number()?,
                other => return Err(format!("{source}:{}: unknown key `{other}`", n + 1)),
            }
        }
        if s.aircraft_file.is_empty() {
            return Err(format!("{source}: no `aircraft = FILE` line"));
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_read_back_what_they_wrote_and_errors_name_the_line() {
        let s = Settings {
            aircraft_file: "quadrotor.toml".into(),
            overrides: vec!["mass.mass_kg=1.2".into()],
            trim_airspeed_m_s: 0.1 + 0.2,
            trim_climb_rate_m_s: -1.0,
            trim_altitude_m: 100.0,
            engine_dt_s: 0.004,
        };
        assert_eq!(Settings::parse(&s.to_text(), "settings.txt"), Ok(s));
        let e = Settings::parse("aircraft = a.toml\nengine_dt_s = fast\n", "settings.txt").unwrap_err();
        assert!(e.contains("settings.txt:2") && e.contains("engine_dt_s"), "{e}");
        assert!(Settings::parse("trim_altitude_m = 1\n", "s").unwrap_err().contains("aircraft"));
    }
}
