//! `vtol fit-airfoil POLAR_FILE`: least-squares fit of the 13-parameter analytic full-range
//! airfoil (paper 5.3; `vtol_dynamics::aero::airfoil`) to a polar file. Writes the
//! parameters (TOML, ready to paste as a BEMT `airfoil = {...}`) with the fit summary, the
//! per-point residuals (CSV) and a PNG of data against model; `--json` prints the
//! parameters and the RMS errors of CL and CD.
//!
//! Polar formats (detected): OpenFOAM/turbinesFoam `(alpha cl cd [cm])` rows; the CACTUS
//! multi-Reynolds table (`Reynolds Number:` blocks, `--reynolds` picks one, default the
//! first); otherwise whitespace columns `alpha cl cd [...]` (XFOIL-like), non-numeric lines
//! skipped. Angles in degrees.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::json;
use vtol_dynamics::aero::airfoil_fit::{fit_airfoil, parse_polar};

use crate::output::OutputDir;
use vtol_plot::{line_plot, Series};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Polar file: alpha (deg), CL, CD [, CM].
    #[arg(value_name = "POLAR_FILE")]
    pub polar: PathBuf,
    /// Reynolds number of the block to fit in a CACTUS multi-Reynolds table (default: the first).
    #[arg(long)]
    pub reynolds: Option<f64>,
    /// Parameters and fit summary (TOML); default `airfoil.toml` in the output directory.
    #[arg(long, short, alias = "out", value_name = "FILE.toml")]
    pub output: Option<PathBuf>,
    /// Per-point residuals (CSV); default `residuals.csv` in the output directory.
    #[arg(long, value_name = "FILE.csv")]
    pub residuals: Option<PathBuf>,
    /// PNG of data against model; default `fit.png` in the output directory.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Where the files not named above go (default `runs/fit-airfoil/<POLAR_FILE stem>`; not
    /// beside the polar, since reference data is often read-only).
    #[command(flatten)]
    pub output_dir: OutputDir,
    /// Print the parameters and the RMS errors of CL and CD as JSON (files still written).
    #[arg(long)]
    pub json: bool,
}

/// Rows `[alpha_deg, cl, cd, cm]` from any of the supported formats.
fn read_polar(path: &Path, reynolds: Option<f64>) -> Result<Vec<[f64; 4]>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {name}"))?;
    parse_polar(&text, reynolds).with_context(|| name)
}

pub fn run(args: &Args) -> Result<()> {
    let rows = read_polar(&args.polar, args.reynolds)?;
    let name = args.polar.display().to_string();
    let fit = fit_airfoil(&rows).with_context(|| format!("{name}: fit"))?;
    let file = |explicit: &Option<PathBuf>, name: &str| args.output_dir.file(explicit.as_deref(), "fit-airfoil", &args.polar, name);
    let out = file(&args.output, "airfoil.toml")?;
    std::fs::write(&out, fit.parameters_toml(&name)).with_context(|| format!("cannot write {}", out.display()))?;
    let csv_path = file(&args.residuals, "residuals.csv")?;
    std::fs::write(&csv_path, fit.residuals_csv(&rows)).with_context(|| format!("cannot write {}", csv_path.display()))?;
    let png = file(&args.plot, "fit.png")?;
    let title = format!("analytic airfoil fit: RMS CL {:.3}, CD {:.3}", fit.rms_cl, fit.rms_cd);
    line_plot(&png, &title, "angle of attack (deg)", "CL, CD", &fit.curves(&rows).named().map(Series::from))?;
    if args.json {
        let p: serde_json::Map<String, serde_json::Value> =
            fit.airfoil.named_parameters().iter().map(|(k, v)| (k.to_string(), json!(v))).collect();
        let j = json!({
            "file": name, "points": fit.points, "parameters": p,
            "rms_cl": fit.rms_cl, "rms_cd": fit.rms_cd, "max_abs_cl": fit.max_cl, "max_abs_cd": fit.max_cd,
            "parameters_file": out.display().to_string(), "residuals_file": csv_path.display().to_string(),
            "plot": png.display().to_string(),
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        print!("{}", fit.summary(&name));
        println!("wrote {}, {}, {}", out.display(), csv_path.display(), png.display());
    }
    Ok(())
}
