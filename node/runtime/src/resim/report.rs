//! The report of a re-simulation: the verdict of a verification (the recomputed stream
//! against the recorded one; a lockstep recording must reproduce bit for bit, DESIGN.md
//! "Pacing") or the answer of a what-if (the perturbed run against the baseline), as text
//! and as JSON.

use serde::Serialize;

use super::{Comparison, Run};

/// What the recording says of itself, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct Recorded {
    /// The file, as the user named it.
    pub file: String,
    /// The aircraft flown and where it came from.
    pub aircraft: String,
    /// The recorded session's pacing (`lockstep`, `realtime`, `free`).
    pub pacing: String,
    /// The version of the build that recorded it.
    pub recorded_version: String,
    /// The session's step, s.
    pub dt_s: f64,
}

/// What `vtol resim` found.
#[derive(Serialize)]
pub struct Report<'a> {
    #[serde(flatten)]
    pub recorded: &'a Recorded,
    /// `verification` or `what-if`.
    pub mode: &'static str,
    /// Every override of the aircraft flown (the recorded ones, then the what-if's).
    pub overrides: Vec<String>,
    /// The what-if's overrides.
    pub set: &'a [String],
    #[serde(flatten)]
    pub run: &'a Run,
    pub states_compared: u64,
    pub bit_identical: bool,
    #[serde(flatten)]
    pub comparison: Comparison,
    /// What-if: whether the baseline re-simulation reproduces the recording bit for bit.
    pub baseline_reproduces: Option<bool>,
    /// Verification: whether the verdict applies (lockstep, or a tolerance given).
    pub checked: bool,
    pub pass: bool,
    /// Why the baseline failed to reproduce, for the error of a failing verdict.
    #[serde(skip)]
    baseline_diverged: Option<String>,
}

impl<'a> Report<'a> {
    /// Judges `baseline` (the recorded aircraft re-simulated) against the recording, or,
    /// given `what_if`, the what-if run against the baseline. `overrides` are the recorded
    /// aircraft's; `tolerance` relaxes bit for bit to an absolute bound per field.
    pub fn new(
        recorded: &'a Recorded,
        overrides: &[String],
        set: &'a [String],
        baseline: &'a Run,
        what_if: Option<&'a Run>,
        tolerance: Option<f64>,
    ) -> Self {
        let verification = baseline.verify(if what_if.is_some() { None } else { tolerance });
        let comparison = match what_if {
            Some(w) => baseline.against(w, tolerance),
            None => verification.clone(),
        };
        let checked = recorded.pacing == "lockstep" || tolerance.is_some();
        Report {
            recorded,
            mode: if what_if.is_some() { "what-if" } else { "verification" },
            overrides: overrides.iter().chain(set).cloned().collect(),
            set,
            run: what_if.unwrap_or(baseline),
            states_compared: comparison.compared,
            bit_identical: comparison.identical(),
            baseline_reproduces: what_if.map(|_| verification.identical() && baseline.diverged.is_none()),
            checked: what_if.is_none() && checked,
            pass: comparison.within() && baseline.diverged.is_none(),
            comparison,
            baseline_diverged: baseline.diverged.clone(),
        }
    }

    /// A failing verdict, as the sentence to exit with; `None` when it passes or does not apply.
    pub fn failure(&self) -> Option<String> {
        if !self.checked || self.pass {
            return None;
        }
        let file = &self.recorded.file;
        Some(match self.comparison.deciding() {
            Some(d) => format!(
                "{file} does not reproduce: first divergence at step {} in {} (recorded {:e}, recomputed {:e})",
                d.step, d.field, d.recorded, d.recomputed
            ),
            None => format!("{file} does not reproduce: {}", self.baseline_diverged.as_deref().unwrap_or("the re-simulation stopped")),
        })
    }
}

impl std::fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self.run;
        writeln!(
            f,
            "{}: {} pacing, dt {} s, recorded by version {}",
            self.recorded.file, self.recorded.pacing, self.recorded.dt_s, self.recorded.recorded_version
        )?;
        let set = |v: &[String]| if v.is_empty() { String::new() } else { format!(" --set {}", v.join(" --set ")) };
        writeln!(
            f,
            "aircraft: {}{} (hash {}, recorded {})",
            self.recorded.aircraft,
            set(&self.overrides),
            r.aircraft_hash_resim,
            r.aircraft_hash_recorded
        )?;
        writeln!(
            f,
            "steps: {} re-simulated, {} states compared, {} commands applied ({} rejected as the node would), {} failsafe steps",
            r.steps, self.states_compared, r.commands_applied, r.commands_rejected, r.failsafe_steps
        )?;
        for c in &r.controls_applied {
            writeln!(f, "control: {c}")?;
        }
        for n in r.notes.iter().chain(&r.diverged) {
            writeln!(f, "note: {n}")?;
        }
        let c = &self.comparison;
        let what_if = self.baseline_reproduces.is_some();
        if let Some(b) = self.baseline_reproduces {
            let base = if b { "reproduces the recording bit for bit" } else { "does not reproduce the recording bit for bit" };
            writeln!(f, "what-if:{} against the baseline re-simulation, which {base}", set(self.set))?;
        }
        let fin = c.final_step.map_or(String::new(), |s| format!("final |dev| (step {s})"));
        writeln!(f, "{:<28} {:>14} {:>30} {:>8} {:>10} {:>22}", "field", "max |dev|", "worst at", "step", "steps !=", fin)?;
        for d in &c.fields {
            writeln!(
                f,
                "{:<28} {:>14.6e} {:>30} {:>8} {:>10} {:>22.6e}",
                d.field, d.max_abs, d.worst_component, d.worst_step, d.steps_differing, d.final_abs
            )?;
        }
        let (a, b) = if what_if { ("baseline", "what-if") } else { ("recorded", "recomputed") };
        match (&c.first_difference, what_if) {
            (None, false) => writeln!(f, "bit-identical: yes ({} states)", c.compared)?,
            (None, true) => writeln!(f, "first divergence: none, the runs are bit-identical ({} states)", c.compared)?,
            (Some(d), false) => writeln!(
                f,
                "bit-identical: no, first difference at step {} in {} ({a} {:e}, {b} {:e})",
                d.step, d.field, d.recorded, d.recomputed
            )?,
            (Some(d), true) => {
                writeln!(f, "first divergence: step {} in {} ({a} {:e}, {b} {:e})", d.step, d.field, d.recorded, d.recomputed)?
            }
        }
        if let Some(t) = c.tolerance {
            match &c.first_exceeding {
                None => writeln!(f, "within tolerance {t:e}: yes")?,
                Some(d) => writeln!(
                    f,
                    "within tolerance {t:e}: no, first exceeded at step {} in {} ({a} {:e}, {b} {:e})",
                    d.step, d.field, d.recorded, d.recomputed
                )?,
            }
        }
        let verdict = match (what_if, self.checked, self.pass) {
            (true, _, _) => "what-if reported (no verdict)",
            (false, false, _) => "not checked (not a lockstep recording and no --tolerance)",
            (false, true, true) => "reproduces",
            (false, true, false) => "DOES NOT REPRODUCE",
        };
        write!(f, "verdict: {verdict}")
    }
}
