//! The aircraft as a controller sees it: the parsed description (its hash, mixers) and the
//! built model. Reading the file is the caller's (the bridges read it with the contract's
//! guarded reader, which refuses FIFOs, devices and oversized files).

use vtol_dynamics::description::{self, LoadedDescription, Override};
use vtol_dynamics::model::{ActuatorMode, Aircraft};

use crate::error::ControlError;

/// A parsed and built aircraft description.
pub struct LoadedAircraft {
    /// Parsed, normalised description.
    pub description: LoadedDescription,
    /// The model, in the actuator mode asked for.
    pub aircraft: Aircraft,
    /// `AircraftHash::short()`: what every aircraft-specific header carries.
    pub hash: u64,
}

/// Parses the description `text` (named `name` in errors) with the overrides `set`
/// (`PATH=VALUE`, as the node's `--set`) and builds it in actuator mode `mode`.
pub fn parse_aircraft(text: &str, name: &str, set: &[String], mode: ActuatorMode) -> Result<LoadedAircraft, ControlError> {
    let unparsed = |source| ControlError::Description { path: name.to_string(), source };
    let overrides = set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>().map_err(unparsed)?;
    let loaded = description::parse(text, name, &overrides).map_err(unparsed)?;
    let aircraft = Aircraft::build(&loaded, mode).map_err(|source| ControlError::Build { path: name.to_string(), source })?;
    let hash = loaded.hash.short();
    Ok(LoadedAircraft { description: loaded, aircraft, hash })
}

/// The example aircraft of the repository, for unit tests.
#[cfg(test)]
pub(crate) fn example(file: &str, mode: ActuatorMode) -> LoadedAircraft {
    let path = format!("{}/../../aircraft/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    parse_aircraft(&text, &path, &[], mode).unwrap()
}
