//! A recorded session re-simulated as `vtol resim` does it: the session file, aircraft text
//! and overrides the recorder stored in its `session` metadata record (or another aircraft),
//! the baseline run and, with overrides, the what-if run. The MCAP reading is the caller's
//! (the reader lives beside the recorder, in `vtol-bridges`).

use std::collections::BTreeMap;
use std::path::Path;

use vtol_dynamics::model::ActuatorMode;

use crate::resim::report::{Recorded, Report};
use crate::resim::{resimulate, ResimError, Run, Setup, Streams};
use crate::session::Session;

/// What a recording holds for its re-simulation.
pub struct RecordedSession {
    /// The file, as the user named it.
    pub file: String,
    /// The recorder's `session` metadata record.
    pub meta: BTreeMap<String, String>,
    /// The decoded messages.
    pub streams: Streams,
    /// What the report must say about the file (another version recorded it, truncation).
    pub notes: Vec<String>,
}

/// An aircraft flown instead of the recorded one: its name in reports and its file text.
pub struct OtherAircraft {
    /// How reports name it (its path).
    pub name: String,
    /// The file's text.
    pub text: String,
}

/// The baseline re-simulation and, with overrides, the what-if ([`Resimulation::report`]).
pub struct Resimulation {
    /// What was recorded.
    pub recorded: Recorded,
    /// The recorded aircraft's overrides (none for another aircraft).
    pub overrides: Vec<String>,
    /// The what-if's overrides.
    pub set: Vec<String>,
    /// The recorded commands flown by the recorded aircraft (or the other one).
    pub baseline: Run,
    /// The same commands flown with `set` after the overrides.
    pub what_if: Option<Run>,
}

impl RecordedSession {
    fn meta(&self, key: &str) -> Result<&str, ResimError> {
        self.meta.get(key).map(String::as_str).ok_or_else(|| ResimError::Metadata { file: self.file.clone(), key: key.to_string() })
    }
}

impl Resimulation {
    /// Re-simulates `rec` with the node's rules; `set` (PATH=VALUE) makes a what-if run.
    pub fn run(
        rec: &RecordedSession,
        aircraft: Option<OtherAircraft>,
        set: &[String],
        actuators: ActuatorMode,
    ) -> Result<Self, ResimError> {
        let session = Session::parse(rec.meta("session_text")?, Path::new(rec.meta("session_file")?))
            .map_err(|source| ResimError::Session { file: rec.file.clone(), source: Box::new(source) })?;
        let sf = &session.file;
        let (name, text, overrides) = match aircraft {
            Some(a) => (a.name, a.text, Vec::new()),
            None => {
                let set = rec.meta("aircraft_set")?.split_whitespace().map(String::from).collect();
                (format!("{} (stored in the recording)", rec.meta("aircraft_file")?), rec.meta("aircraft_text")?.to_string(), set)
            }
        };
        let setup = Setup::for_session(sf, text, name.clone(), overrides, actuators);
        let mut baseline = resimulate(&setup, &rec.streams)?;
        let mut what_if = match set {
            [] => None,
            set => {
                let mut s = setup.clone();
                s.overrides.extend(set.iter().cloned());
                Some(resimulate(&s, &rec.streams)?)
            }
        };
        for r in std::iter::once(&mut baseline).chain(what_if.as_mut()) {
            r.notes.extend(rec.notes.iter().cloned());
        }
        let recorded = Recorded {
            file: rec.file.clone(),
            aircraft: name,
            pacing: rec.meta.get("pacing").cloned().unwrap_or_else(|| sf.pacing.name().to_string()),
            recorded_version: rec.meta.get("version").cloned().unwrap_or_else(|| "?".into()),
            dt_s: sf.dt_s,
        };
        Ok(Resimulation { recorded, overrides: setup.overrides, set: set.to_vec(), baseline, what_if })
    }

    /// The verdict: the baseline against the recording, or the what-if against the baseline;
    /// `tolerance` relaxes bit for bit to an absolute bound per field.
    pub fn report(&self, tolerance: Option<f64>) -> Report<'_> {
        Report::new(&self.recorded, &self.overrides, &self.set, &self.baseline, self.what_if.as_ref(), tolerance)
    }
}
