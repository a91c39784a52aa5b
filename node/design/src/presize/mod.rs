//! The mass-and-performance presizing loop of the paper's Figure 19 (section 10): design
//! files, component mass models, the scaling of the aircraft description with gross mass,
//! the fixed point, and the sweeps and minimisation built on it.

mod design;
mod explore;
mod masses;
mod scaling;
mod solve;
mod text;

pub use design::{Design, DesignFile};
pub use explore::{minimise, sweep, Optimum, SweepPoint, Variable};
pub use masses::{masses, BatterySizing, MassBreakdown, SizingLoads};
pub use scaling::ScalingPlan;
pub use solve::{evaluate_at, growth_factor, presize, presize_from, Continuation, Evaluation, Presizing, CONTINUATION_STEP};
pub use text::sweep_table;

use crate::mission::MissionError;

/// An error with its causes, `: `-separated (what the `vtol` command prints).
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        out.push_str(": ");
        out.push_str(&c.to_string());
        cause = c.source();
    }
    out
}

/// Why a presizing has no design.
#[derive(Debug, thiserror::Error)]
pub enum PresizeError {
    /// The design file or a file it names.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// The scaling names what the aircraft file does not have.
    #[error("scaling: {what}")]
    Scaling {
        /// What is missing.
        what: String,
    },
    /// The aircraft description at a gross mass is not valid.
    #[error("the aircraft at {gross_kg:.1} kg")]
    Aircraft {
        /// Gross mass, kg.
        gross_kg: f64,
        /// Why.
        #[source]
        source: Box<vtol_dynamics::simulation::SimulationError>,
    },
    /// A mission phase has no trim at a gross mass: infeasible.
    #[error("infeasible at {gross_kg:.1} kg")]
    Mission {
        /// Gross mass, kg.
        gross_kg: f64,
        /// The phase and why.
        #[source]
        source: Box<MissionError>,
    },
    /// The failure analysis could not run.
    #[error("the failure analysis at {gross_kg:.1} kg")]
    Failure {
        /// Gross mass, kg.
        gross_kg: f64,
        /// Why.
        #[source]
        source: vtol_dynamics::analysis::failures::FailureError,
    },
    /// No failure case has a trim: the aircraft cannot lose that many rotors.
    #[error("infeasible at {gross_kg:.1} kg: no case of {engines_out} failed rotor(s) can be trimmed ({}); set failure.engines_out = 0 for no failure sizing", .untrimmable.join(", "))]
    NoFailureTolerance {
        /// Gross mass, kg.
        gross_kg: f64,
        /// Failed rotors per case.
        engines_out: usize,
        /// The cases.
        untrimmable: Vec<String>,
    },
    /// The pack sized for energy cannot deliver the peak power (sizing for power is off).
    #[error("infeasible at {gross_kg:.1} kg: the battery sized for energy delivers {:.1} kW, below the peak of {:.1} kW (the failure case's or the mission's); set battery.size_for_power = true or raise specific_power_w_kg", .available_w / 1e3, .needed_w / 1e3)]
    BatteryPower {
        /// Gross mass, kg.
        gross_kg: f64,
        /// What the pack delivers, W.
        available_w: f64,
        /// What the peak needs, W.
        needed_w: f64,
    },
    /// The fixed point iteration diverged.
    #[error("diverged at {gross_kg:.1} kg after {iterations} evaluations: {why}")]
    Diverged {
        /// The last gross mass, kg.
        gross_kg: f64,
        /// Evaluations made.
        iterations: usize,
        /// Why, in words.
        why: String,
    },
    /// No convergence within the iteration limit.
    #[error("no convergence in {iterations} evaluations: residual {residual:.2e} > tolerance {tolerance:.1e}")]
    NotConverged {
        /// Evaluations made.
        iterations: usize,
        /// The last relative residual.
        residual: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The optimiser failed (argmin's error is an `anyhow`-style report, not a typed
    /// `std::error::Error`: its text is kept).
    #[error("minimisation: {why}")]
    Optimiser {
        /// The optimiser's message.
        why: String,
    },
}
