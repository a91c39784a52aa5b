//! Loading an aircraft from its description text with `--set`-style overrides: the one
//! loader that the node, the bridges and the command line can share.

use super::error::SimulationError;
use crate::description::{self, LoadedDescription, Override};
use crate::model::{ActuatorMode, Aircraft};

/// Parses `PATH=VALUE` override specifications (the command line's `--set`).
pub fn parse_overrides<S: AsRef<str>>(specs: &[S]) -> Result<Vec<Override>, SimulationError> {
    specs.iter().map(|s| Override::parse(s.as_ref()).map_err(SimulationError::Description)).collect()
}

/// Parses and validates the description `text` (named `source_name` in messages) with
/// `overrides` applied, and builds it with actuators run as `mode`.
pub fn load_aircraft(
    text: &str,
    source_name: &str,
    overrides: &[Override],
    mode: ActuatorMode,
) -> Result<(LoadedDescription, Aircraft), SimulationError> {
    let loaded = description::parse(text, source_name, overrides).map_err(SimulationError::Description)?;
    let ac = Aircraft::build(&loaded, mode).map_err(|source| SimulationError::Build { source_name: source_name.to_string(), source })?;
    Ok((loaded, ac))
}
