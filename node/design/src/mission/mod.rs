//! Mission energy (paper section 10, step 3 of Figure 19): mission files, the trimmed power
//! of every phase integrated to energy, per phase and in total, with the one-engine-out
//! power of the phase's worst failure case.

mod evaluate;
mod file;
mod report;

pub use evaluate::{
    drawn_power, evaluate, evaluate_continued, nodes, one_engine_out, power_at, trim_continued, trim_point, MissionError, MissionOptions,
    PointError, TrimChoice,
};
pub use file::{Mission, Phase, PhaseKind, Profile, DEFAULT_STEPS, MAX_STEPS};
pub use report::{MissionReport, OeiReport, PhaseReport, PointReport, RotorPower, Totals, WorstCase};
