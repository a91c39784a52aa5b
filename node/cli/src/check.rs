//! `vtol check FILE...`: parse and build every file, report all problems with their lines.

use std::path::PathBuf;

use anyhow::{bail, Result};
use serde_json::{json, Value};
use vtol_dynamics::description::DescriptionError;
use vtol_dynamics::model::{ActuatorMode, Aircraft};

use vtol_node::engine::check_capacity;

use crate::aircraft::{load_description, overrides, short_hash};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Aircraft descriptions (TOML).
    #[arg(value_name = "FILE", required = true)]
    pub files: Vec<PathBuf>,
    /// Override a numeric field in every file (repeatable), as for the other commands.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// One JSON object per file, in an array.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<()> {
    let o = overrides(&args.set)?;
    let mut failed = 0;
    let mut reports = Vec::new();
    for file in &args.files {
        let name = file.display().to_string();
        // The limits of the node too: a file `check` accepts, a session runs.
        let outcome = load_description(file, &o).and_then(|loaded| {
            let ac = Aircraft::build(&loaded, ActuatorMode::External).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
            check_capacity(&ac).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
            Ok((ac, loaded.warnings))
        });
        match outcome {
            Ok((ac, warnings)) => {
                let warnings: Vec<String> = warnings.iter().map(|w| format!("warning: {}", w.describe(&name))).collect();
                if !args.json {
                    for w in &warnings {
                        println!("{w}");
                    }
                    println!(
                        "{name}: ok ({}, {} elements, {} effectors, {:.3} kg, hash {})",
                        ac.name,
                        ac.elements.len(),
                        ac.effectors.len(),
                        ac.mass_kg,
                        short_hash(&ac)
                    );
                }
                reports.push(json!({
                    "file": name, "ok": true, "name": ac.name, "elements": ac.elements.len(),
                    "effectors": ac.effectors.len(), "rotors": ac.rotors.len(), "mass_kg": ac.mass_kg,
                    "hash": ac.hash.hex(), "warnings": warnings,
                }));
            }
            Err(e) => {
                failed += 1;
                if !args.json {
                    println!("{e:#}");
                }
                reports.push(json!({ "file": name, "ok": false, "problems": problems_json(&e), "message": format!("{e:#}") }));
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&Value::Array(reports))?);
    }
    if failed > 0 {
        bail!("{failed} of {} file(s) have problems", args.files.len());
    }
    Ok(())
}

fn problems_json(e: &anyhow::Error) -> Value {
    match e.downcast_ref::<DescriptionError>() {
        Some(DescriptionError::Invalid { problems, .. }) => json!(problems),
        Some(DescriptionError::Syntax { line, column, message, .. }) => {
            json!([{ "line": line, "column": column, "key": "", "message": message }])
        }
        _ => json!([{ "line": null, "key": "", "message": format!("{e:#}") }]),
    }
}
