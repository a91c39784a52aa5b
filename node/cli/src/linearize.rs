//! `vtol linearize`: trim at one speed, linearize, list the eigenmodes.

use anyhow::Result;
use serde_json::json;
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::modes::modes;
use vtol_dynamics::text::headlines::trimmed_headline;
use vtol_dynamics::text::reports::{linear_model_text, modes_table};

use crate::aircraft::{load, print_report, Actuators, AircraftArgs};
use crate::condition::ConditionArgs;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeed of the trim point, m/s.
    #[arg(long, value_name = "M_S", value_parser = crate::condition::airspeed)]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Where actuator dynamics run: `external` linearizes the airframe with the achieved
    /// effector values as inputs; `internal` adds one actuator state per effector (motor
    /// and servo lags) and takes effector commands as inputs.
    #[arg(long, value_enum, default_value_t = Actuators::External)]
    pub actuators: Actuators,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, args.actuators.mode())?;
    let env = args.condition.environment()?;
    let t = args.condition.trim_at(&ac, args.speed, &env)?;
    let lm = linearize(&ac, &t.state, &t.effectors, &env);
    let ms = modes(&lm);

    if args.json {
        print_report(
            &ac,
            &args.aircraft,
            json!({
                "airspeed_m_s": args.speed,
                "trim": t.report(&ac),
                "state_names": lm.state_names, "input_names": lm.input_names,
                "a": lm.a.row_iter().map(|r| r.iter().copied().collect()).collect::<Vec<Vec<f64>>>(),
                "b": lm.b.row_iter().map(|r| r.iter().copied().collect()).collect::<Vec<Vec<f64>>>(), "modes": ms,
            }),
        )?;
        return Ok(());
    }
    println!("{}\n", trimmed_headline(&ac, args.speed, &t));
    print!("{}", linear_model_text(&lm));
    println!("\nModes:");
    print!("{}", modes_table(&ms));
    Ok(())
}
