//! How a bridge process is started: `vtol bridge NAME --plan FILE` (or the `vtol-bridge`
//! binary). The launcher (`vtol_node::session`) writes the plan
//! ([`ProcessPlan`]: the process's place in the session and its own options); the bridge
//! reads nothing else (never the session file), and writes its [`ProcessResult`] where the
//! plan says.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::de::DeserializeOwned;
use serde::Serialize;
use vtol_bus::launcher::{PlanContext, ProcessPlan, ProcessResult, RecorderPlan, ViewerPlan};
use vtol_bus::TransportKind;
use vtol_control::plan::{ActuatorsPlan, AllocationPlan, CockpitPlan, FcsPlan, PilotPlan};

use crate::context::BridgeContext;
use crate::error::BridgeError;

/// The bridges `vtol bridge` runs.
pub const BRIDGES: [&str; 7] = ["pilot", "fcs", "allocation", "actuators", "recorder", "cockpit", "viewer"];

/// Flags of a bridge process.
#[derive(clap::Args, Debug, Clone)]
pub struct BridgeArgs {
    /// The plan the launcher wrote for this process.
    #[arg(long)]
    pub plan: PathBuf,
    /// This process's name instead of the plan's.
    #[arg(long)]
    pub process: Option<String>,
}

/// Parses a transport name (`replay`'s `--transport`).
pub fn transport_name(s: &str) -> Result<TransportKind, String> {
    s.parse()
}

/// The plan of one bridge, with its own options.
#[derive(Clone, Debug, PartialEq)]
pub enum BridgePlan {
    /// The pilot.
    Pilot(ProcessPlan<PilotPlan>),
    /// The flight control laws.
    Fcs(ProcessPlan<FcsPlan>),
    /// The control allocation.
    Allocation(ProcessPlan<AllocationPlan>),
    /// The actuator models.
    Actuators(ProcessPlan<ActuatorsPlan>),
    /// The MCAP recorder.
    Recorder(ProcessPlan<RecorderPlan>),
    /// The browser cockpit page.
    Cockpit(ProcessPlan<CockpitPlan>),
    /// The live Foxglove viewer.
    Viewer(ProcessPlan<ViewerPlan>),
}

fn read_plan<O: Serialize + DeserializeOwned>(path: &Path) -> Result<ProcessPlan<O>, BridgeError> {
    ProcessPlan::read(path).map_err(|e| BridgeError::File { path: path.display().to_string(), line: 0, why: e.to_string() })
}

impl BridgePlan {
    /// Reads the plan file of bridge `bridge`.
    pub fn read(bridge: &str, path: &Path) -> Result<BridgePlan, BridgeError> {
        Ok(match bridge {
            "pilot" => BridgePlan::Pilot(read_plan(path)?),
            "fcs" => BridgePlan::Fcs(read_plan(path)?),
            "allocation" => BridgePlan::Allocation(read_plan(path)?),
            "actuators" => BridgePlan::Actuators(read_plan(path)?),
            "recorder" => BridgePlan::Recorder(read_plan(path)?),
            "cockpit" => BridgePlan::Cockpit(read_plan(path)?),
            "viewer" => BridgePlan::Viewer(read_plan(path)?),
            other => {
                return Err(BridgeError::File {
                    path: "command line".into(),
                    line: 0,
                    why: format!("unknown bridge `{other}` ({})", BRIDGES.join(", ")),
                })
            }
        })
    }

    /// The process's name, its result file and its context.
    fn parts(&self) -> (&str, Option<&Path>, &PlanContext) {
        fn of<O>(p: &ProcessPlan<O>) -> (&str, Option<&Path>, &PlanContext) {
            (&p.process, p.result.as_deref(), &p.context)
        }
        match self {
            BridgePlan::Pilot(p) => of(p),
            BridgePlan::Fcs(p) => of(p),
            BridgePlan::Allocation(p) => of(p),
            BridgePlan::Actuators(p) => of(p),
            BridgePlan::Recorder(p) => of(p),
            BridgePlan::Cockpit(p) => of(p),
            BridgePlan::Viewer(p) => of(p),
        }
    }

    /// Renames the process.
    pub fn rename(&mut self, process: &str) {
        let name = match self {
            BridgePlan::Pilot(p) => &mut p.process,
            BridgePlan::Fcs(p) => &mut p.process,
            BridgePlan::Allocation(p) => &mut p.process,
            BridgePlan::Actuators(p) => &mut p.process,
            BridgePlan::Recorder(p) => &mut p.process,
            BridgePlan::Cockpit(p) => &mut p.process,
            BridgePlan::Viewer(p) => &mut p.process,
        };
        *name = process.to_string();
    }

    /// This process's name.
    pub fn process(&self) -> &str {
        self.parts().0
    }
}

/// The context of process `process` in a session.
pub fn context(plan: &PlanContext, process: &str) -> Result<BridgeContext, BridgeError> {
    let session = vtol_messages::Session::new(&plan.session).map_err(|e| BridgeError::File {
        path: "plan".into(),
        line: 0,
        why: format!("session name: {e}"),
    })?;
    Ok(BridgeContext {
        transport: plan.transport_config(),
        session,
        process: process.to_string(),
        aircraft_path: plan.aircraft.clone(),
        aircraft_set: plan.set.clone(),
        pacing: plan.pacing,
        dt_s: plan.dt_s,
        outside: plan.outside.clone(),
    })
}

/// Runs the bridge of `plan` as a process: until a signal, its result written where the plan
/// says (its error too). Returns its report.
pub fn run_process(plan: &BridgePlan) -> Result<String, BridgeError> {
    let (process, result, _) = plan.parts();
    let outcome = signal_flag().and_then(|stop| run_bridge(plan, &stop));
    if let Some(path) = result {
        let r = match &outcome {
            Ok(r) => r.clone(),
            Err(e) => ProcessResult {
                process: process.to_string(),
                report: e.to_string(),
                // A failed process's counts are not used (the launcher reads them from the
                // processes that ended well).
                ..Default::default()
            },
        };
        if let Err(e) = r.write(path) {
            eprintln!("{process}: cannot write its result: {e}");
        }
    }
    outcome.map(|r| r.report)
}

/// Runs the bridge of `plan` until `stop` is set; returns its result (its report, what it
/// published).
pub fn run_bridge(plan: &BridgePlan, stop: &AtomicBool) -> Result<ProcessResult, BridgeError> {
    let (process, _, context) = plan.parts();
    let ctx = self::context(context, process)?;
    let mut incomplete = Vec::new();
    let (report, published) = match plan {
        BridgePlan::Pilot(p) => crate::pilot::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
        BridgePlan::Fcs(p) => crate::fcs::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
        BridgePlan::Allocation(p) => crate::allocation::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
        BridgePlan::Actuators(p) => crate::actuators::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
        BridgePlan::Cockpit(p) => crate::cockpit::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
        BridgePlan::Recorder(p) => {
            let r = crate::recorder::run(&ctx, &p.options, stop)?;
            incomplete.clone_from(&r.incomplete);
            (r.to_string(), r.published)
        }
        BridgePlan::Viewer(p) => crate::viewer::run(&ctx, &p.options, stop).map(|r| (r.to_string(), r.published))?,
    };
    Ok(ProcessResult { process: ctx.process.clone(), ok: true, report, published, node: None, incomplete })
}

/// The process-wide stop flag set by SIGINT/SIGTERM, or by the launcher's death
/// ([`vtol_bus::launcher::stop_flag`]).
pub fn signal_flag() -> Result<std::sync::Arc<AtomicBool>, BridgeError> {
    vtol_bus::launcher::stop_flag("bridge").map_err(BridgeError::Signal)
}
