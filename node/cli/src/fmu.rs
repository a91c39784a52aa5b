//! `vtol fmu`: an FMI 3.0 co-simulation FMU of an aircraft (vtol_capi::fmi3::package): the
//! effector commands and the wind as inputs (start values from the trim), the state, air
//! data and loads as outputs, the trim condition as parameters.

use std::path::PathBuf;

use anyhow::{Context, Result};
use vtol_capi::fmi3::package::{library_beside, write_fmu, FmuSpec};

use crate::aircraft::AircraftArgs;
use crate::output::{stem, OutputDir};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// The FMU to write (default `<stem>.fmu` in the output directory).
    #[arg(long, short, value_name = "FILE.fmu")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub output_dir: OutputDir,
    /// Trim airspeed the instances start from, m/s (a parameter of the FMU).
    #[arg(long, value_name = "M_S", default_value_t = 0.0)]
    pub speed: f64,
    /// Trim climb rate, m/s (a parameter).
    #[arg(long, value_name = "M_S", default_value_t = 0.0, allow_hyphen_values = true)]
    pub climb_rate: f64,
    /// Trim altitude, m (a parameter).
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    pub altitude: f64,
    /// The engine's fixed step, s: every communication step is a whole multiple of it.
    #[arg(long, value_name = "S", default_value_t = 0.004)]
    pub dt: f64,
    /// The engine's shared library to put in the FMU (default: libvtol_capi.so beside this
    /// program, as `cargo build --workspace` leaves it).
    #[arg(long, value_name = "FILE.so")]
    pub library: Option<PathBuf>,
    /// Machine-readable summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<()> {
    let library = match &args.library {
        Some(p) => p.clone(),
        None => library_beside(&std::env::current_exe().context("cannot find the vtol program's own path")?).context("--library")?,
    };
    let name = format!("{}.fmu", stem(&args.aircraft.aircraft));
    let output = args.output_dir.file(args.output.as_deref(), "fmu", &args.aircraft.aircraft, &name)?;
    let spec = FmuSpec {
        aircraft: args.aircraft.aircraft.clone(),
        overrides: args.aircraft.set.clone(),
        trim_airspeed_m_s: args.speed,
        trim_climb_rate_m_s: args.climb_rate,
        trim_altitude_m: args.altitude,
        engine_dt_s: args.dt,
        library,
    };
    let report = write_fmu(&spec, &output).with_context(|| format!("cannot make the FMU of {}", args.aircraft.aircraft.display()))?;
    if args.json {
        let out = serde_json::json!({
            "file": args.aircraft.aircraft.display().to_string(), "hash": report.hash, "fmu": output.display().to_string(),
            "inputs": report.inputs, "outputs": report.outputs, "parameters": report.parameters, "dt_s": args.dt,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("{}", report.summary(&output, args.dt));
    }
    Ok(())
}
