//! Why a controller could not be built or a file it reads was refused, and where in that
//! file (the 1-based line of a byte offset).

/// `:line`, or nothing for a problem not tied to a line (never "line 0").
pub fn at_line(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// Why a controller could not be built or a file it reads was refused.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The aircraft description (or an override of it) could not be parsed.
    #[error("aircraft file {path}: {source}")]
    Description {
        /// File.
        path: String,
        /// The parser's report.
        #[source]
        source: vtol_dynamics::description::DescriptionError,
    },
    /// The parsed aircraft description could not be built into a model.
    #[error("aircraft file {path}: {source}")]
    Build {
        /// File.
        path: String,
        /// Why the model could not be built.
        #[source]
        source: vtol_dynamics::model::BuildError,
    },
    /// The trim point a bus-free loop starts from could not be found.
    #[error("{what}: {source}")]
    Trim {
        /// Which trim (e.g. "closed-loop trim").
        what: &'static str,
        /// Why the trim failed.
        #[source]
        source: vtol_dynamics::trim::TrimError,
    },
    /// A grid point of a gain schedule did not trim.
    #[error("schedule point at {airspeed_m_s} m/s does not trim: {source}")]
    ScheduleTrim {
        /// Its airspeed, m/s.
        airspeed_m_s: f64,
        /// Why the trim failed.
        #[source]
        source: vtol_dynamics::trim::TrimError,
    },
    /// A design (FCS loops or allocator) failed at a grid point of a gain schedule.
    #[error("schedule point at {airspeed_m_s} m/s: {source}")]
    ScheduleDesign {
        /// Its airspeed, m/s.
        airspeed_m_s: f64,
        /// Why the design failed.
        #[source]
        source: Box<ControlError>,
    },
    /// A pilot's request to engage laws in flight was refused.
    #[error("law engagement: {0}")]
    Mode(#[from] crate::law_mode::ModeError),
    /// The engine's simulation refused a value or a step of a bus-free loop.
    #[error("{what}: {source}")]
    Engine {
        /// Which part of the loop (e.g. "closed-loop step").
        what: &'static str,
        /// What the simulation refused.
        #[source]
        source: Box<vtol_dynamics::simulation::SimulationError>,
    },
    /// A pilot script is malformed: file, line and reason.
    #[error("{path}{}: {why}", at_line(*line))]
    File {
        /// File.
        path: String,
        /// 1-based line (0 when the problem is not tied to a line).
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// The model at the trim point is unusable for this controller (e.g. an uncontrollable
    /// axis, a singular effectiveness matrix).
    #[error("{what}: {why}")]
    Design {
        /// Which design (e.g. "fcs pitch axis").
        what: String,
        /// Why.
        why: String,
    },
    /// A design of a controller schedule (a trim or a controller at one of its airspeeds)
    /// could not be built.
    #[error("controller schedule at {airspeed_m_s} m/s: {source}")]
    Schedule {
        /// The design airspeed, m/s.
        airspeed_m_s: f64,
        /// Why the design failed.
        #[source]
        source: Box<ControlError>,
    },
    /// The MPC's QP could not be set up.
    #[error("mpc qp setup: {source}")]
    QpSetup {
        /// Clarabel's refusal.
        #[source]
        source: clarabel::solver::SolverError,
    },
    /// The MPC's QP data could not be updated for a step.
    #[error("mpc qp update: {source}")]
    QpUpdate {
        /// Clarabel's refusal.
        #[source]
        source: clarabel::solver::DataUpdateError,
    },
    /// The MPC's QP did not converge at a step.
    #[error("mpc qp at t = {time_s} s did not converge: {status:?}")]
    QpNotSolved {
        /// Time of the step, s.
        time_s: f64,
        /// Clarabel's status.
        status: clarabel::solver::SolverStatus,
    },
    /// The LMI's SDP could not be set up.
    #[error("lmi sdp setup: {source}")]
    SdpSetup {
        /// Clarabel's refusal.
        #[source]
        source: clarabel::solver::SolverError,
    },
    /// The LMI's SDP did not converge.
    #[error("lmi sdp did not converge: {status:?}")]
    SdpNotSolved {
        /// Clarabel's status.
        status: clarabel::solver::SolverStatus,
    },
    /// The MPC's QP, on the dual active-set solver, was not solved at a step.
    #[error("mpc qp at t = {time_s} s: {source}")]
    QpFailed {
        /// Time of the step, s.
        time_s: f64,
        /// The solver's failure.
        #[source]
        source: crate::controllers::dual_active_set::QpError,
    },
}

/// The 1-based line of byte `offset` in `text`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}
