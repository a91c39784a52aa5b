//! `vtol mission`: every phase of a mission trimmed, its power integrated to energy, with the
//! one-engine-out power of each phase (paper section 10, step 3 of Figure 19).

use std::path::PathBuf;

use anyhow::Result;
use serde_json::json;
use vtol_design::mission::{evaluate, Mission, MissionOptions, TrimChoice};
use vtol_dynamics::model::ActuatorMode;

use crate::aircraft::{load, print_report, AircraftArgs};
use vtol_dynamics::text::headlines::aircraft_tag;

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Optimal {
    /// Least total rotor power.
    Power,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Mission file (`missions/*.toml`).
    #[arg(value_name = "MISSION")]
    pub mission: PathBuf,
    /// Trim every phase optimally for this criterion instead of the standard trim.
    #[arg(long, value_enum)]
    pub optimal: Option<Optimal>,
    /// Failed lifting rotors of each phase's failure analysis (0: none).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub engines_out: usize,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Total power against mission time, PNG.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let mission = Mission::parse(&vtol_design::file::read(&args.mission)?, &args.mission.display().to_string())?;
    let trim = if args.optimal.is_some() { TrimChoice::OptimalPower } else { TrimChoice::Standard };
    let r = evaluate(&ac, &mission, &MissionOptions { trim, engines_out: args.engines_out, ..Default::default() })?;
    if args.json {
        print_report(&ac, &args.aircraft, json!({ "mission_file": args.mission.display().to_string(), "report": r }))?;
    } else {
        println!("{}, {:.1} kg, mission {} ({} trim)", aircraft_tag(&ac), ac.mass_kg, r.mission, r.trim);
        print!("{}\n{}", r.table(), r.rotor_table());
    }
    crate::output::plot(&args.plot, |png| vtol_design::plot::mission_power(png, &r))?;
    Ok(())
}
