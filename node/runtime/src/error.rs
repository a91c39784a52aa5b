//! Why the node could not start or had to stop: one variant per place, each with the error
//! that caused it as its source (DESIGN.md, "How the code should feel": a precise error
//! enum that says what and where).

use std::path::PathBuf;

use vtol_bus::auth::CredentialsError;
use vtol_bus::claim::ClaimError;
use vtol_bus::{ConnectError, PortError, PublishError, ReceiveError};
use vtol_dynamics::description::DescriptionError;
use vtol_dynamics::limits::OutOfRange;
use vtol_dynamics::model::BuildError;
use vtol_dynamics::simulation::SimulationError;
use vtol_dynamics::toml_located::TomlProblem;
use vtol_dynamics::trim::TrimError;
use vtol_messages::topics::NameError;

/// Why the node could not start or had to stop. The largest sources are boxed: the error
/// travels in every `Result` of the step loop.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("aircraft file {path}: {source}")]
    Description { path: String, source: DescriptionError },
    #[error("aircraft file {path}: {source}")]
    Build { path: String, source: BuildError },
    #[error("aircraft file {path}: {source}")]
    Capacity { path: String, source: CapacityError },
    #[error("cannot read {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("cannot write {path}: {source}")]
    Write { path: String, source: std::io::Error },
    #[error("configuration: {place}: {}", .problem.describe())]
    ConfigFile { place: String, problem: TomlProblem },
    #[error("configuration {}: cannot write it as TOML: {source}", .path.display())]
    ConfigText { path: PathBuf, source: toml::ser::Error },
    #[error("configuration: {}{source}", in_file(.file))]
    Config { file: Option<PathBuf>, source: ConfigError },
    #[error("configuration: session `{name}`: {source}")]
    Session { name: String, source: NameError },
    #[error("trim at the initial condition failed: {0}")]
    Trim(#[source] TrimError),
    #[error("trim at the initial condition failed: the initial state is not finite")]
    NonFiniteInitialState,
    #[error("configuration: the initial state gives {given} effector values, the aircraft has {expected}")]
    InitialEffectors { given: usize, expected: usize },
    #[error("effector index {index} out of range (the aircraft has {count} effectors)")]
    EffectorIndex { index: usize, count: usize },
    #[error("the state diverged at step {step} (state index {index} became non-finite)")]
    Diverged { step: u64, index: usize },
    /// The engine's simulation refused a value or a step (its error says which).
    #[error(transparent)]
    Simulation(Box<SimulationError>),
    #[error("transport: cannot connect as `{process}`: {source}")]
    Connect { process: String, source: Box<ConnectError> },
    #[error("transport: cannot open topic {topic}: {source}")]
    Port { topic: String, source: PortError },
    #[error("transport: cannot publish {message}: {source}")]
    Publish { message: &'static str, source: PublishError },
    #[error("transport: receiving {message} failed {count} times in a row: {source}")]
    Receive { message: &'static str, count: u64, source: ReceiveError },
    #[error("credentials of session `{session}` in {}: {source}", .dir.display())]
    Credentials { session: String, dir: PathBuf, source: Box<CredentialsError> },
    #[error("cannot make the credentials directory {}: {source}", .dir.display())]
    CredentialsDir { dir: PathBuf, source: std::io::Error },
    /// The bus's launcher module gives the reason as text only.
    #[error("cannot install the SIGINT/SIGTERM handler: {0}")]
    Signal(String),
    #[error("{0}")]
    Claim(#[from] ClaimError),
    #[error(transparent)]
    Linear(#[from] crate::linear::LinearPlantError),
}

/// A configuration value out of its range or inconsistent with the others.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error(transparent)]
    Range(#[from] OutOfRange),
    #[error("{0}")]
    Invalid(String),
}

/// The aircraft does not fit the fixed-size messages.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the aircraft has {effectors} effectors, {rotors} rotors, {elements} elements; the messages carry at most {}, {}, {}",
    vtol_messages::MAX_EFFECTORS,
    vtol_messages::MAX_ROTORS,
    vtol_messages::MAX_ELEMENTS
)]
pub struct CapacityError {
    pub effectors: usize,
    pub rotors: usize,
    pub elements: usize,
}

fn in_file(file: &Option<PathBuf>) -> String {
    file.as_ref().map(|f| format!("{}: ", f.display())).unwrap_or_default()
}

impl NodeError {
    /// An invalid configuration value, `what` saying which and why.
    pub fn invalid(what: impl Into<String>) -> Self {
        NodeError::Config { file: None, source: ConfigError::Invalid(what.into()) }
    }
}

impl From<OutOfRange> for NodeError {
    fn from(e: OutOfRange) -> Self {
        NodeError::Config { file: None, source: ConfigError::Range(e) }
    }
}
