//! What a node run reports at its end.

/// Why the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// SIGINT, SIGTERM or the embedding's stop flag.
    Signal,
    /// The configured number of steps was reached.
    Steps,
    /// The configured wall-clock limit was reached.
    WallTime,
}

impl StopReason {
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Signal => "signal",
            StopReason::Steps => "steps",
            StopReason::WallTime => "wall_time",
        }
    }
}

/// The end-of-run summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub transport: String,
    pub stop: StopReason,
    pub steps: u64,
    pub sim_time_s: f64,
    pub wall_s: f64,
    pub states_published: u64,
    /// Messages published per topic (distinct sequence numbers), Health included.
    pub published: Vec<(String, u64)>,
    /// [`vtol_messages::Digest`] of every state published, in order.
    pub state_digest: u64,
    pub commands_received: u64,
    pub commands_accepted: u64,
    /// Rejections (commands and controls) by reason name, only the non-zero ones.
    pub rejected: Vec<(&'static str, u64)>,
    pub failsafe_entries: u64,
    pub resyncs: u64,
    pub controls_accepted: u64,
    /// Failure requests left to the external actuators bridge (it applies and acknowledges them).
    pub controls_for_actuators: u64,
    /// Law engagements left to the FCS bridge (it applies and acknowledges them).
    pub controls_for_fcs: u64,
    pub acks: u64,
    pub overruns: u64,
    pub skipped: u64,
    pub stalls: u64,
    pub lateness_p50_s: f64,
    pub lateness_p99_s: f64,
    pub lateness_max_s: f64,
    pub step_duration_max_s: f64,
    /// Age of the held command at each step (since it arrived), s.
    pub command_age_p50_s: f64,
    pub command_age_p99_s: f64,
    pub command_age_max_s: f64,
    pub final_position_ned: [f64; 3],
    /// Largest total normal load on the gear (touchdown loads), N; 0 in free air.
    pub peak_gear_load_n: f64,
}

impl Summary {
    /// What the node reports to its launcher at its end.
    pub fn result(&self, process: &str) -> vtol_bus::launcher::ProcessResult {
        vtol_bus::launcher::ProcessResult {
            process: process.to_string(),
            ok: true,
            report: self.to_string(),
            published: self.published.iter().cloned().collect(),
            node: Some(vtol_bus::launcher::NodeEnd {
                stop: self.stop.name().to_string(),
                steps: self.steps,
                state_digest: format!("{:016x}", self.state_digest),
            }),
            incomplete: Vec::new(),
        }
    }

    /// One JSON object (hand-written: no serde_json dependency for one line).
    pub fn to_json(&self) -> String {
        let rejected: Vec<String> = self.rejected.iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
        // Topic names are `vtol/<session>/...` with a validated session name: no quotes.
        let published: Vec<String> = self.published.iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
        format!(
            concat!(
                "{{\"transport\":\"{}\",\"stop\":\"{}\",\"steps\":{},\"sim_time_s\":{:?},\"wall_s\":{:?},",
                "\"states_published\":{},\"published\":{{{}}},\"state_digest\":\"{:016x}\",\"commands_received\":{},\"commands_accepted\":{},\"rejected\":{{{}}},",
                "\"failsafe_entries\":{},\"resyncs\":{},\"controls_accepted\":{},\"controls_for_actuators\":{},\"controls_for_fcs\":{},\"acks\":{},\"overruns\":{},",
                "\"skipped\":{},\"stalls\":{},\"lateness_p50_s\":{:?},\"lateness_p99_s\":{:?},\"lateness_max_s\":{:?},",
                "\"step_duration_max_s\":{:?},\"command_age_p50_s\":{:?},\"command_age_p99_s\":{:?},\"command_age_max_s\":{:?},",
                "\"final_position_ned\":[{:?},{:?},{:?}],\"peak_gear_load_n\":{:?}}}"
            ),
            self.transport,
            self.stop.name(),
            self.steps,
            self.sim_time_s,
            self.wall_s,
            self.states_published,
            published.join(","),
            self.state_digest,
            self.commands_received,
            self.commands_accepted,
            rejected.join(","),
            self.failsafe_entries,
            self.resyncs,
            self.controls_accepted,
            self.controls_for_actuators,
            self.controls_for_fcs,
            self.acks,
            self.overruns,
            self.skipped,
            self.stalls,
            self.lateness_p50_s,
            self.lateness_p99_s,
            self.lateness_max_s,
            self.step_duration_max_s,
            self.command_age_p50_s,
            self.command_age_p99_s,
            self.command_age_max_s,
            self.final_position_ned[0],
            self.final_position_ned[1],
            self.final_position_ned[2],
            self.peak_gear_load_n,
        )
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "stopped ({}) after {} steps ({:.3} s simulated, {:.3} s wall) on {}; commands {} accepted of {}",
            self.stop.name(),
            self.steps,
            self.sim_time_s,
            self.wall_s,
            self.transport,
            self.commands_accepted,
            self.commands_received
        )?;
        if !self.rejected.is_empty() {
            let r: Vec<String> = self.rejected.iter().map(|(k, v)| format!("{k} {v}")).collect();
            write!(f, ", rejected: {}", r.join(", "))?;
        }
        write!(
            f,
            "; failsafe {} time(s), resync {}; overruns {}, skipped {}; lateness p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            self.failsafe_entries,
            self.resyncs,
            self.overruns,
            self.skipped,
            self.lateness_p50_s * 1e6,
            self.lateness_p99_s * 1e6,
            self.lateness_max_s * 1e6
        )?;
        if self.peak_gear_load_n > 0.0 {
            write!(f, "; peak gear load {:.0} N", self.peak_gear_load_n)?;
        }
        Ok(())
    }
}
