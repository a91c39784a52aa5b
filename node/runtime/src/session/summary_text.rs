//! The text summary of a session run, as `vtol run` prints it: timing, the tracking of
//! each commanded axis (the paper's Figure 25 criteria), failure cases, node health and the
//! processes.

use super::monitor::SETTLE_LIMIT_S;
use super::RunSummary;

/// One row per stretch of constant command (a scripted pilot).
fn tracking_rows(f: &mut std::fmt::Formatter<'_>, s: &RunSummary) -> std::fmt::Result {
    writeln!(f, "tracking (band, settled within {} s of the command?):", SETTLE_LIMIT_S)?;
    writeln!(
        f,
        "  {:<9} {:<5} {:>7} {:>7} {:>9} {:>6} {:>10} {:>12} {:>12}",
        "axis", "law", "from s", "to s", "command", "unit", "settled s", "steady err", "max err >3s"
    )?;
    for t in &s.tracking {
        writeln!(
            f,
            "  {:<9} {:<5} {:>7.2} {:>7.2} {:>9.3} {:>6} {:>10} {:>12.4} {:>12.4} {}",
            t.axis,
            t.law,
            t.from_s,
            t.to_s,
            t.command,
            t.unit,
            t.settled_after_s.map_or("never".into(), |v| format!("{v:.3}")),
            t.steady_state_error,
            t.max_error_after_limit,
            if t.pass { "ok" } else { "FAIL" }
        )?;
    }
    Ok(())
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = self;
        writeln!(
            f,
            "session {}: {} ({} steps of {} s), {:.2} s simulated in {:.2} s wall: real-time factor {:.2}, {:.0} steps/s",
            s.session,
            if s.completed { "completed" } else { "INCOMPLETE" },
            s.steps_expected,
            s.dt_s,
            s.sim_time_s,
            s.wall_s,
            s.realtime_factor,
            s.steps_per_s
        )?;
        if s.pilot != "script" {
            // A person at the controls: figures per axis, not a row per input change.
            writeln!(f, "tracking per axis (error = response - command):")?;
            writeln!(
                f,
                "  {:<9} {:<5} {:<22} {:>6} {:>8} {:>17} {:>10} {:>10} {:>8} {:>9}",
                "axis", "law", "quantity", "unit", "commands", "command range", "rms err", "max err", "band", "in band"
            )?;
            for a in &s.axis_stats {
                writeln!(
                    f,
                    "  {:<9} {:<5} {:<22} {:>6} {:>8} {:>8.3}..{:<7.3} {:>10.4} {:>10.4} {:>8.3} {:>8.1}%",
                    a.axis,
                    a.law,
                    a.quantity,
                    a.unit,
                    a.commands,
                    a.command_range[0],
                    a.command_range[1],
                    a.rms_error,
                    a.max_error,
                    a.band,
                    100.0 * a.time_in_band_s / a.time_s.max(1e-9)
                )?;
            }
        } else {
            tracking_rows(f, s)?;
        }
        for fr in &s.failures {
            writeln!(
                f,
                "failure of {} at {:.2} s: over the next {:.0} s the aircraft stayed within {:.3} m horizontally ({:.3} m in 3-D) of its position",
                fr.effector, fr.at_s, fr.window_s, fr.max_horizontal_m, fr.max_distance_m
            )?;
        }
        writeln!(
            f,
            "node: deadline misses {}, skipped steps {}, largest lateness {:.3} ms; messages rejected: {}",
            s.deadline_misses,
            s.skipped_steps,
            s.lateness_max_s * 1e3,
            s.rejected_total
        )?;
        for p in &s.processes {
            let rej: Vec<String> = p.rejected.iter().map(|(k, v)| format!("{k} {v}")).collect();
            writeln!(
                f,
                "  {:<10} last {:<9} states seen {:<30} epochs {}{}{}",
                p.name,
                p.state,
                p.states_seen.join(","),
                p.epochs,
                if p.failsafes_seen.is_empty() { String::new() } else { format!(" failsafe {}", p.failsafes_seen.join(",")) },
                if rej.is_empty() { String::new() } else { format!(" rejected: {}", rej.join(", ")) }
            )?;
        }
        for (n, r) in &s.restarts {
            if *r > 0 {
                writeln!(f, "  {n} restarted {r} time(s)")?;
            }
        }
        if let Some(r) = &s.recording {
            writeln!(f, "recorded into {r} (vtol recording info {r})")?;
        }
        if let Some(kb) = s.launcher_peak_rss_kb {
            writeln!(f, "launcher peak memory {:.1} MB", kb as f64 / 1024.0)?;
        }
        for r in &s.reasons {
            writeln!(f, "NOT OK: {r}")?;
        }
        Ok(())
    }
}
