//! The typed plan of a session: what runs where. From a loaded session file (with the
//! launcher's overrides applied) and an output directory it decides the processes and their
//! order, the zenoh endpoints of each, whether they run as child processes or as threads of
//! the launcher (in-process transport), their CPU placement, restart policy and wrapper
//! command, and where each one's plan, result and log go; then it writes each process's
//! ONE plan file ([`vtol_bus::launcher::ProcessPlan`], the node's [`NodeConfig`]).

use std::path::{Path, PathBuf};

use serde::Serialize;
use vtol_bus::launcher::{OutsideProcess, PlanContext, ProcessPlan, RecorderPlan, ViewerPlan};
use vtol_bus::{mesh_endpoints_on, TransportKind};
use vtol_control::pilot::PilotSource;
use vtol_control::plan::{ActuatorsPlan, AllocationPlan, CockpitPlan, FcsPlan, PilotPlan};

use super::error::SessionError;
use super::file::{Placement, Session};
use crate::config::{Actuators, BusConfig};
use crate::NodeConfig;

/// The bridges, in the order the launcher gives them zenoh ports (after the node).
pub const BRIDGES: [&str; 4] = ["pilot", "fcs", "allocation", "actuators"];

/// How the processes of a session run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hosting {
    /// Each its own child process (iceoryx2, zenoh).
    Children,
    /// Threads of the launcher (in-process transport: one process's channels).
    Threads,
}

/// One process of the session.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedProcess {
    /// Its name ("node", a bridge, "recorder", "viewer").
    pub name: &'static str,
    /// zenoh: endpoints it listens on.
    pub listen: Vec<String>,
    /// zenoh: endpoints it connects to.
    pub connect: Vec<String>,
    /// Its plan file.
    pub plan: PathBuf,
    /// Where it writes its result.
    pub result: PathBuf,
    /// Its log (child processes).
    pub log: PathBuf,
    /// The core it is pinned to.
    pub cpu: Option<usize>,
    /// Restarted when it exits before the end (never the recorder: a new one would start a
    /// new file).
    pub restart: bool,
    /// The command it runs through (`[processes.NAME] wrap`).
    pub wrap: Vec<String>,
    /// It reads the launcher's terminal (the keyboard pilot; see [`super::terminal`]).
    pub terminal: bool,
}

/// A bridge's place left to an outside process (`[processes.NAME] external = true`): what
/// that process needs to take it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedOutside {
    /// The bridge it replaces ("fcs"): its publisher name.
    pub name: &'static str,
    /// zenoh: the endpoint it should listen on (the bridge's port, which the others
    /// connect to).
    pub listen: Vec<String>,
    /// zenoh: the endpoints of every other process (no gossip: it connects to each).
    pub connect: Vec<String>,
    /// Its credentials file (it signs what it publishes with the key there).
    pub credentials: PathBuf,
    /// What the session expects from it, and the topics.
    pub expected: OutsideProcess,
}

/// What runs where in one session.
#[derive(Clone, Debug)]
pub struct SessionPlan {
    /// The session, overrides applied.
    pub session: Session,
    /// The output directory (absolute): logs, plans, results, credentials, summary.
    pub out: PathBuf,
    /// Children or threads.
    pub hosting: Hosting,
    /// The core every loop process (and the monitor) is pinned to, if one.
    pub core: Option<usize>,
    /// The processes the launcher starts, in port order: node, bridges, recorder, cockpit,
    /// viewer.
    pub processes: Vec<PlannedProcess>,
    /// The bridges' places left to outside processes (they keep their port).
    pub outside: Vec<PlannedOutside>,
    /// Every member in port order: the processes and the outside ones.
    members: Vec<&'static str>,
    /// zenoh: the launcher's monitor's endpoints (listen, connect); it takes the last port.
    pub monitor: (Vec<String>, Vec<String>),
    /// The MCAP file, when the session is recorded.
    pub recording: Option<PathBuf>,
}

/// Absolute `p` (the plan file's directory is not the session file's).
fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// A core other than `core` on a machine of `cores`, if it has one.
fn other_core(core: usize, cores: usize) -> Option<usize> {
    (cores > 1).then(|| (core + 1) % cores)
}

impl SessionPlan {
    /// The plan of `session` with its output under `out`; `cores` is how many cores the
    /// machine has (`one_core` takes the configured core, at most the last one).
    pub fn new(session: Session, out: &Path, cores: usize) -> SessionPlan {
        let out = absolute(out);
        let f = &session.file;
        let mut names = vec!["node"];
        names.extend(BRIDGES.iter().copied().filter(|b| session.process(b).is_some_and(|p| p.enabled)));
        // The cockpit is no loop process: it serves the page, and the pilot input when the
        // page pilots; after the bridges so that the loop's ports stay where they were.
        if session.process("cockpit").is_some_and(|p| p.enabled) {
            names.push("cockpit");
        }
        if session.process("recorder").is_some_and(|p| p.enabled) {
            names.push("recorder");
        }
        if session.process("viewer").is_some_and(|p| p.enabled) {
            names.push("viewer");
        }
        let core = match f.cpu.placement {
            Placement::OneCore => Some(f.cpu.core.min(cores.saturating_sub(1))),
            Placement::Unpinned => None,
        };
        let hosts: Vec<String> = names.iter().chain(&["monitor"]).map(|n| session.listen_host(n)).collect();
        let endpoints = |i: usize| {
            if f.transport.kind == TransportKind::Zenoh {
                mesh_endpoints_on(&hosts, f.transport.base_port, i)
            } else {
                (Vec::new(), Vec::new())
            }
        };
        let wire = vtol_messages::Session::new(&f.name).ok();
        // The bridges whose place an outside process takes (`external = true`).
        let outside_names: Vec<&str> =
            BRIDGES.into_iter().filter(|b| session.process(b).is_some_and(|p| p.enabled && p.external)).collect();
        let outside = names
            .iter()
            .enumerate()
            .filter(|(_, n)| outside_names.contains(n))
            .map(|(i, &name)| {
                let (listen, connect) = endpoints(i);
                let expected = match &wire {
                    Some(s) => OutsideProcess::new(s, name),
                    None => OutsideProcess { process: name.to_string(), topics: Vec::new() },
                };
                PlannedOutside { name, listen, connect, credentials: out.join("credentials").join(format!("{name}.json")), expected }
            })
            .collect();
        let processes = names
            .iter()
            .enumerate()
            .filter(|(_, n)| !outside_names.contains(n))
            .map(|(i, &name)| {
                let (listen, connect) = endpoints(i);
                let opts = session.process(name).unwrap_or_default();
                PlannedProcess {
                    name,
                    listen,
                    connect,
                    plan: out.join("plans").join(format!("{name}.toml")),
                    result: out.join("results").join(format!("{name}.json")),
                    log: out.join("logs").join(format!("{name}.log")),
                    // The cockpit and the viewer are no loop processes (they only subscribe): on
                    // another core than the loop's, so that their HTTP, JSON and socket work
                    // never preempt the ring.
                    cpu: if name == "viewer" || name == "cockpit" {
                        opts.cpu.or(core.and_then(|c| other_core(c, cores)))
                    } else {
                        opts.cpu.or(core)
                    },
                    restart: opts.restart && name != "recorder",
                    wrap: opts.wrap,
                    terminal: name == "pilot" && f.pilot.input == PilotSource::Keyboard,
                }
            })
            .collect();
        let recording = session
            .process("recorder")
            .filter(|p| p.enabled)
            .map(|_| f.recording.path.clone().unwrap_or_else(|| out.join(format!("{}.mcap", f.name))));
        let hosting = if f.transport.kind == TransportKind::InProcess { Hosting::Threads } else { Hosting::Children };
        SessionPlan { monitor: endpoints(names.len()), session, out, hosting, core, processes, outside, members: names, recording }
    }

    /// The names of the processes the launcher starts, in port order.
    pub fn names(&self) -> Vec<&'static str> {
        self.processes.iter().map(|p| p.name).collect()
    }

    /// The names of every member of the session, outside processes included (each has
    /// credentials), in port order.
    pub fn members(&self) -> Vec<&'static str> {
        self.members.clone()
    }

    /// What the session expects from its outside processes.
    pub fn expected_outside(&self) -> Vec<OutsideProcess> {
        self.outside.iter().map(|o| o.expected.clone()).collect()
    }

    /// Process `name`.
    pub fn process(&self, name: &str) -> Option<&PlannedProcess> {
        self.processes.iter().find(|p| p.name == name)
    }

    /// The start order: the recorder and the viewer first (they hold every message the
    /// others publish), the bridges one at a time, the node last (see [`super::launch`]).
    pub fn phases(&self) -> Vec<Vec<&'static str>> {
        let names = self.names();
        let first = |n: &&str| *n == "recorder" || *n == "viewer";
        std::iter::once(names.iter().copied().filter(first).collect::<Vec<_>>())
            .chain(names.iter().copied().filter(|n| !first(n) && *n != "node").map(|n| vec![n]))
            .chain(std::iter::once(vec!["node"]))
            .filter(|p| !p.is_empty())
            .collect()
    }

    /// The context every process of the session shares, with endpoints `listen`, `connect`.
    pub fn context(&self, listen: &[String], connect: &[String]) -> PlanContext {
        let f = &self.session.file;
        PlanContext {
            session: f.name.clone(),
            transport: f.transport.kind,
            listen: listen.to_vec(),
            connect: connect.to_vec(),
            queue_depth: f.transport.queue_depth,
            zenoh_config: f.transport.zenoh_config.as_deref().map(absolute),
            pacing: f.pacing,
            dt_s: f.dt_s,
            aircraft: absolute(&f.aircraft),
            set: f.set.clone(),
            outside: self.expected_outside(),
        }
    }

    /// The node's configuration: its plan, written for a process, handed over as it is to a
    /// thread.
    pub fn node_config(&self, p: &PlannedProcess) -> NodeConfig {
        let f = &self.session.file;
        let mut c = NodeConfig {
            aircraft: absolute(&f.aircraft),
            set: f.set.clone(),
            session: f.name.clone(),
            name: "node".into(),
            pacing: f.pacing,
            dt_s: f.dt_s,
            realtime_factor: f.realtime_factor,
            actuators: Actuators::External,
            steps: self.session.steps(),
            failsafe: f.node.failsafe,
            command_timeout_s: f.node.command_timeout_s,
            state_every: f.node.state_every,
            loads_every: f.node.loads_every,
            plant: f.node.plant,
            linear_airspeeds_m_s: f.linear_airspeeds(),
            result: Some(p.result.clone()),
            outside: self.expected_outside(),
            ..Default::default()
        };
        c.initial = f.initial.condition();
        c.environment = f.environment;
        c.bus = BusConfig {
            transport: f.transport.kind,
            listen: p.listen.clone(),
            connect: p.connect.clone(),
            zenoh_config: f.transport.zenoh_config.as_deref().map(absolute),
            queue_depth: f.transport.queue_depth,
            // The launcher always draws the session's credentials (docs/security.md).
            open: false,
        };
        c
    }

    /// The pilot bridge's own options.
    pub fn pilot_plan(&self) -> PilotPlan {
        let f = &self.session.file;
        PilotPlan { pilot: f.pilot.clone(), laws: f.fcs.laws, scaling: f.fcs.scaling }
    }

    /// The FCS bridge's own options.
    pub fn fcs_plan(&self) -> FcsPlan {
        FcsPlan {
            fcs: self.session.file.fcs.clone(),
            pilot_enabled: self.session.file.processes.pilot.enabled,
            schedule: self.session.file.schedule.clone(),
        }
    }

    /// The allocation bridge's own options.
    pub fn allocation_plan(&self) -> AllocationPlan {
        AllocationPlan {
            allocation: self.session.file.allocation.clone(),
            actuators_enabled: self.session.file.processes.actuators.enabled,
            schedule: self.session.file.schedule.clone(),
        }
    }

    /// The actuators bridge's own options.
    pub fn actuators_plan(&self) -> ActuatorsPlan {
        ActuatorsPlan { actuators: self.session.file.actuators.clone() }
    }

    /// The cockpit bridge's own options.
    pub fn cockpit_plan(&self) -> CockpitPlan {
        let f = &self.session.file;
        CockpitPlan {
            cockpit: f.cockpit.clone(),
            pilot: f.pilot.input == PilotSource::Cockpit,
            laws: f.fcs.laws,
            processes: self.names().iter().map(|n| n.to_string()).collect(),
        }
    }

    /// The recorder's own options.
    pub fn recorder_plan(&self) -> RecorderPlan {
        let f = &self.session.file;
        let mut recording = f.recording.clone();
        recording.path = self.recording.clone();
        RecorderPlan {
            recording,
            session_file: absolute(&self.session.path),
            session_text: self.session.text.clone(),
            duration_s: f.duration_s,
            pilot_script: f.pilot.script.as_deref().map(absolute),
            state_every: f.node.state_every,
        }
    }

    /// The viewer's own options.
    pub fn viewer_plan(&self) -> ViewerPlan {
        ViewerPlan { viewer: self.session.file.viewer.clone() }
    }

    /// Writes the plan file of every process.
    pub fn write_plans(&self) -> Result<(), SessionError> {
        for p in &self.processes {
            self.write_plan(p)?;
        }
        Ok(())
    }

    /// Writes the plan file of `p`.
    pub fn write_plan(&self, p: &PlannedProcess) -> Result<(), SessionError> {
        fn write<O: Serialize + serde::de::DeserializeOwned>(s: &SessionPlan, p: &PlannedProcess, options: O) -> Result<(), SessionError> {
            let plan = ProcessPlan {
                process: p.name.to_string(),
                result: Some(p.result.clone()),
                context: s.context(&p.listen, &p.connect),
                options,
            };
            Ok(plan.write(&p.plan)?)
        }
        match p.name {
            "node" => Ok(self.node_config(p).write_file(&p.plan)?),
            "pilot" => write(self, p, self.pilot_plan()),
            "fcs" => write(self, p, self.fcs_plan()),
            "allocation" => write(self, p, self.allocation_plan()),
            "actuators" => write(self, p, self.actuators_plan()),
            "cockpit" => write(self, p, self.cockpit_plan()),
            "viewer" => write(self, p, self.viewer_plan()),
            _ => write(self, p, self.recorder_plan()),
        }
    }

    /// The program and arguments that start `p` from `program` (the `vtol` executable):
    /// `vtol node --config PLAN --json` or `vtol bridge NAME --plan PLAN`, run through its
    /// wrapper command when it has one (another namespace, another machine). The launcher
    /// stops the wrapper's process: the wrapper must exec the command (`ip netns exec`) or
    /// end it when stopped (`ssh -tt` hangs up the remote process).
    pub fn command_line(&self, p: &PlannedProcess, program: &Path) -> (PathBuf, Vec<String>) {
        let plan = p.plan.display().to_string();
        // `--json`: the node's whole run summary (lateness, command age) in its log, for a
        // reader of the log; the launcher reads only its result.
        let args: Vec<String> = if p.name == "node" {
            vec!["node".into(), "--config".into(), plan, "--json".into()]
        } else {
            vec!["bridge".into(), p.name.into(), "--plan".into(), plan]
        };
        match p.wrap.split_first() {
            Some((first, rest)) => {
                let mut a = rest.to_vec();
                a.push(program.display().to_string());
                a.extend(args);
                (PathBuf::from(first), a)
            }
            None => (program.to_path_buf(), args),
        }
    }
}

impl SessionPlan {
    /// A supervisor's event as a person reads it; an exit with the end of the process's log
    /// (its own last words, not the exit report kept for the summary).
    pub fn describe_event(&self, e: &crate::supervisor::Event) -> String {
        let crate::supervisor::Event::Exited { name, .. } = e else { return e.to_string() };
        let log = self.out.join("logs").join(format!("{name}.log"));
        let tail = std::fs::read_to_string(&log)
            .map(|t| {
                let last: Vec<&str> = t.lines().filter(|l| !l.trim().is_empty()).rev().take(3).collect();
                last.into_iter().rev().collect::<Vec<_>>().join(" | ")
            })
            .unwrap_or_default();
        if tail.is_empty() {
            e.to_string()
        } else {
            format!("{e}; log: {tail}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_linear_plant_takes_the_schedule_grid_unless_it_has_its_own() {
        let base = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n[node]\nplant = \"linear\"\n";
        let plan = |text: &str| SessionPlan::new(Session::parse(text, Path::new("/x/s.toml")).unwrap(), Path::new("/out"), 2);
        assert!(plan(base).session.file.linear_airspeeds().is_empty());
        let scheduled = format!("{base}[schedule]\nairspeeds_m_s = [0.0, 20.0, 40.0]\n");
        assert_eq!(plan(&scheduled).session.file.linear_airspeeds(), [0.0, 20.0, 40.0]);
        let own = format!("{base}linear_airspeeds_m_s = [0.0, 5.0]\n[schedule]\nairspeeds_m_s = [0.0, 20.0, 40.0]\n");
        assert_eq!(plan(&own).session.file.linear_airspeeds(), [0.0, 5.0]);
    }

    #[test]
    fn a_zenoh_session_gives_each_process_its_port_and_plan() {
        let text = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n\
                    [transport]\nkind = \"zenoh\"\nbase_port = 7700\n[processes.fcs]\nrestart = true\n\
                    [recording]\nenabled = true\n";
        let session = Session::parse(text, Path::new("/x/s.toml")).unwrap();
        let plan = SessionPlan::new(session, Path::new("/out"), 2);
        assert_eq!(plan.names(), ["node", "pilot", "fcs", "allocation", "actuators", "recorder"]);
        assert_eq!(plan.phases()[0], ["recorder"]);
        assert_eq!(plan.phases().last().unwrap(), &["node"]);
        assert_eq!(plan.hosting, Hosting::Children);
        let fcs = plan.process("fcs").unwrap();
        assert_eq!(fcs.listen, ["tcp/127.0.0.1:7702"]);
        assert!(fcs.restart);
        assert_eq!(plan.monitor.0, ["tcp/127.0.0.1:7706"]);
        assert_eq!(plan.recording.as_deref(), Some(Path::new("/out/t.mcap")));
        let (program, args) = plan.command_line(fcs, Path::new("/bin/vtol"));
        assert_eq!(program, Path::new("/bin/vtol"));
        assert_eq!(args, ["bridge", "fcs", "--plan", "/out/plans/fcs.toml"]);
        assert!(plan.fcs_plan().pilot_enabled);
        assert_eq!(plan.recorder_plan().pilot_script.as_deref(), Some(Path::new("/x/p.toml")));
        assert!(plan.outside.is_empty());
    }

    #[test]
    fn an_external_bridge_keeps_its_port_and_credentials_but_is_not_started() {
        let text = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n\
                    [transport]\nkind = \"zenoh\"\nbase_port = 7700\n[processes.fcs]\nexternal = true\n";
        let session = Session::parse(text, Path::new("/x/s.toml")).unwrap();
        let plan = SessionPlan::new(session, Path::new("/out"), 2);
        assert_eq!(plan.names(), ["node", "pilot", "allocation", "actuators"]);
        assert_eq!(plan.members(), ["node", "pilot", "fcs", "allocation", "actuators"]);
        assert_eq!(plan.phases(), [vec!["pilot"], vec!["allocation"], vec!["actuators"], vec!["node"]]);
        let fcs = &plan.outside[0];
        assert_eq!(fcs.listen, ["tcp/127.0.0.1:7702"]);
        assert_eq!(fcs.connect.len(), 5, "the node, the other bridges and the monitor: {:?}", fcs.connect);
        assert_eq!(plan.process("allocation").unwrap().listen, ["tcp/127.0.0.1:7703"], "the others keep their ports");
        assert!(plan.process("allocation").unwrap().connect.contains(&"tcp/127.0.0.1:7702".to_string()));
        assert_eq!(fcs.credentials, Path::new("/out/credentials/fcs.json"));
        assert_eq!(fcs.expected.topics, ["vtol/t/control/demand"]);
        let ctx = plan.context(&[], &[]);
        assert_eq!(ctx.outside, std::slice::from_ref(&fcs.expected));
        assert_eq!(plan.node_config(plan.process("node").unwrap()).outside, ctx.outside);
    }

    #[test]
    fn the_cockpit_pilots_in_the_pilot_bridges_place_on_loopback_and_in_realtime_only() {
        let text = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\npacing = \"realtime\"\n[pilot]\ninput = \"cockpit\"\n\
                    [cockpit]\naddress = \"127.0.0.1:8780\"\n[recording]\nenabled = true\n";
        let session = Session::parse(text, Path::new("/x/s.toml")).unwrap();
        let plan = SessionPlan::new(session.clone(), Path::new("/out"), 2);
        assert_eq!(plan.names(), ["node", "fcs", "allocation", "actuators", "cockpit", "recorder"]);
        assert_eq!(plan.process("cockpit").unwrap().cpu, Some(1), "off the loop's core");
        assert_eq!(plan.process("node").unwrap().cpu, Some(0));
        let c = plan.cockpit_plan();
        assert!(c.pilot);
        assert_eq!(c.processes, plan.names());
        let (_, args) = plan.command_line(plan.process("cockpit").unwrap(), Path::new("/bin/vtol"));
        assert_eq!(args, ["bridge", "cockpit", "--plan", "/out/plans/cockpit.toml"]);
        // Lockstep is refused before anything is read or started.
        let e = Session::parse(&text.replace("realtime", "lockstep"), Path::new("/x/s.toml")).expect_err("refused").to_string();
        assert!(e.contains("pacing = \"lockstep\" cannot be flown with pilot.input = \"cockpit\""), "{e}");
        // The page pilots only with an address; without a cockpit nothing is planned for it.
        let e = Session::parse(&text.replace("address = \"127.0.0.1:8780\"", ""), Path::new("/x/s.toml"))
            .unwrap()
            .check_files()
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("set [cockpit] address"), "{e}");
        let plain = Session::parse(&text.replace("input = \"cockpit\"", "script = \"p.toml\""), Path::new("/x/s.toml")).unwrap();
        let mut no_cockpit = plain.clone();
        no_cockpit.file.cockpit.address = None;
        assert!(!SessionPlan::new(no_cockpit, Path::new("/out"), 2).names().contains(&"cockpit"));
        assert!(!SessionPlan::new(plain, Path::new("/out"), 2).cockpit_plan().pilot);
        // Loopback unless allowed, in the file and on the command line.
        let remote = text.replace("127.0.0.1:8780", "0.0.0.0:8780");
        let e = Session::parse(&remote, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.starts_with("s.toml:8: cockpit.address: 0.0.0.0:8780 is not loopback"), "{e}");
        assert!(Session::parse(&remote.replace("[recording]", "allow_remote = true\n[recording]"), Path::new("s.toml")).is_ok());
        let mut s = session;
        let o = super::super::Overrides { cockpit: Some("localhost:1".into()), ..Default::default() };
        let e = s.apply(&o).unwrap_err().to_string();
        assert!(e.contains("--cockpit") && e.contains("is not IP:PORT"), "{e}");
    }

    #[test]
    fn the_viewer_starts_first_on_another_core_than_the_loops() {
        let text = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n\
                    [cpu]\nplacement = \"one_core\"\ncore = 0\n[viewer]\nenabled = true\nrate_hz = 10\n[recording]\nenabled = true\n";
        let session = Session::parse(text, Path::new("/x/s.toml")).unwrap();
        let plan = SessionPlan::new(session, Path::new("/out"), 2);
        assert_eq!(plan.names(), ["node", "pilot", "fcs", "allocation", "actuators", "recorder", "viewer"]);
        assert_eq!(plan.phases()[0], ["recorder", "viewer"]);
        assert_eq!(plan.process("fcs").unwrap().cpu, Some(0));
        assert_eq!(plan.process("viewer").unwrap().cpu, Some(1));
        let one = SessionPlan::new(plan.session.clone(), Path::new("/out"), 1);
        assert_eq!(one.process("viewer").unwrap().cpu, None, "no other core");
        assert_eq!(plan.viewer_plan().viewer.rate_hz, 10.0);
        let (_, args) = plan.command_line(plan.process("viewer").unwrap(), Path::new("/bin/vtol"));
        assert_eq!(args, ["bridge", "viewer", "--plan", "/out/plans/viewer.toml"]);
    }

    #[test]
    fn a_viewer_off_loopback_needs_allow_remote() {
        let base = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n[viewer]\nenabled = true\n";
        let e = Session::parse(&format!("{base}address = \"0.0.0.0:8765\"\n"), Path::new("/x/s.toml")).unwrap_err().to_string();
        assert!(e.contains("viewer.address") && e.contains("allow_remote"), "{e}");
        assert!(Session::parse(&format!("{base}address = \"0.0.0.0:8765\"\nallow_remote = true\n"), Path::new("/x/s.toml")).is_ok());
        let e = Session::parse(&format!("{base}address = \"localhost\"\n"), Path::new("/x/s.toml")).unwrap_err().to_string();
        assert!(e.contains("not IP:PORT"), "{e}");
        let e = Session::parse(&format!("{base}rate_hz = 0\n"), Path::new("/x/s.toml")).unwrap_err().to_string();
        assert!(e.contains("viewer.rate_hz"), "{e}");
        let off = Session::parse(base.replace("enabled = true\n", "").as_str(), Path::new("/x/s.toml")).unwrap();
        assert!(!SessionPlan::new(off, Path::new("/out"), 2).names().contains(&"viewer"));
    }
}
