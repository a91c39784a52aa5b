//! The fcs bridge's report: what it did, counted over a run.

/// What the fcs bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct FcsReport {
    /// Steps handled (ControlDemand published).
    pub steps: u64,
    /// Designs made (one per distinct TrimPoint: start-up, resets).
    pub designs: u64,
    /// Lockstep steps flown on the previous pilot input because the pilot stayed silent
    /// more than [`PILOT_WAIT`](super::bus::PILOT_WAIT).
    pub pilot_timeouts: u64,
    /// States for a step already handled (skipped).
    pub stale: u64,
    /// Jumps forward to a later step than expected.
    pub resyncs: u64,
    /// Steps in which a control increment was at its limit.
    pub saturated_steps: u64,
    /// Refused input messages.
    pub rejected: u64,
    /// With a controller flying waypoints: waypoints reached, of how many.
    pub waypoints: Option<(usize, usize)>,
    /// With a controller: switches between the designs of its schedule.
    pub design_switches: u64,
    /// Longest `Fcs::step`, s.
    pub step_max_s: f64,
    /// The last schedule's cost (points, trims, designs), when the laws are scheduled.
    pub schedule: Option<vtol_control::schedule::ScheduleCost>,
    /// What it published, by topic (Health included).
    pub published: crate::io::Published,
    /// Laws engaged in flight at the pilot's request, and requests refused.
    pub engagement: super::engage::Requests,
}

impl std::fmt::Display for FcsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "fcs: {} steps, {} designs, {} pilot timeouts, {} stale, {} resyncs, {} saturated steps, {} rejected, step max {:.1} us",
            self.steps,
            self.designs,
            self.pilot_timeouts,
            self.stale,
            self.resyncs,
            self.saturated_steps,
            self.rejected,
            self.step_max_s * 1e6
        )?;
        if let Some(c) = &self.schedule {
            write!(f, ", scheduled on airspeed: {c}")?;
        }
        let e = &self.engagement;
        if !e.switches.is_empty() || e.refused > 0 {
            let list: Vec<String> = e.switches.iter().map(|s| s.to_string()).collect();
            write!(f, ", {} law switches in flight [{}], {} steps with a refused law request", list.len(), list.join("; "), e.refused)?;
        }
        if e.sim_controls + e.sim_controls_refused > 0 {
            write!(f, ", {} SimControl law engagements ({} refused)", e.sim_controls, e.sim_controls_refused)?;
        }
        if let Some((reached, of)) = self.waypoints {
            write!(f, ", waypoints reached {reached}/{of}, {} design switches", self.design_switches)?;
        }
        Ok(())
    }
}
