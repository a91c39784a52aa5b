//! Loading an aircraft file with its `--set` overrides.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use vtol_dynamics::description::{self, DescriptionError, LoadedDescription, Override};
use vtol_dynamics::model::{ActuatorMode, Aircraft};

/// The aircraft file and its overrides, shared by every command that takes one.
#[derive(clap::Args, Debug, Clone)]
pub struct AircraftArgs {
    /// Aircraft description (TOML).
    #[arg(value_name = "AIRCRAFT")]
    pub aircraft: PathBuf,
    /// Override a numeric field of the file, e.g. `--set lift_rotors.cant_deg=-5`
    /// (repeatable; a unique suffix of the dotted path is enough).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// Who runs the actuator dynamics (`--actuators`): the engine (one state per effector,
/// commands as inputs) or outside it (achieved effector values as inputs).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuators {
    Internal,
    External,
}

impl Actuators {
    pub fn mode(self) -> ActuatorMode {
        match self {
            Actuators::Internal => ActuatorMode::Internal,
            Actuators::External => ActuatorMode::External,
        }
    }
}

/// Parses `--set` values.
pub fn overrides(set: &[String]) -> Result<Vec<Override>> {
    set.iter().map(|s| Override::parse(s).map_err(with_flag)).collect()
}

/// The engine's error, an override's named by the flag that gave it.
fn with_flag(e: DescriptionError) -> anyhow::Error {
    match e {
        DescriptionError::Override { spec, why } => anyhow::anyhow!("--set {spec}: {why}"),
        e => e.into(),
    }
}

/// Reads, parses and validates a file (errors name file:line: key).
pub fn load_description(path: &Path, overrides: &[Override]) -> Result<LoadedDescription> {
    let text = vtol_messages::files::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
    description::parse(&text, &path.display().to_string(), overrides).map_err(with_flag)
}

/// Loads and builds the aircraft.
pub fn load(args: &AircraftArgs, mode: ActuatorMode) -> Result<Aircraft> {
    let o = overrides(&args.set)?;
    let loaded = load_description(&args.aircraft, &o)?;
    Aircraft::build(&loaded, mode).map_err(|e| anyhow::anyhow!("{}: {e}", args.aircraft.display()))
}

/// Prints a command's JSON report ([`json_report`]).
pub fn print_report(ac: &Aircraft, args: &AircraftArgs, body: serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(&json_report(ac, args, body))?);
    Ok(())
}

/// A command's JSON report: the aircraft's name, hash and file, then the command's own keys
/// (one shape for every command that reads an aircraft).
pub fn json_report(ac: &Aircraft, args: &AircraftArgs, body: serde_json::Value) -> serde_json::Value {
    let mut out = serde_json::json!({ "aircraft": ac.name, "hash": ac.hash.hex(), "file": args.aircraft.display().to_string() });
    if let (Some(out), serde_json::Value::Object(body)) = (out.as_object_mut(), body) {
        out.extend(body);
    }
    out
}
