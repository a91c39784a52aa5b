#!/usr/bin/env python3
"""Realtime soak: runs `vtol run` on a realtime session for a long time and samples, every
--every-s seconds, each process's resident memory (VmRSS) and open file descriptors (from
/proc), and the node's deadline misses and lateness (its Health, read by
bridges/examples/soak_probe.rs, a silent observer on the session's bus). Writes one CSV row
per process per sample and prints a summary: start and end RSS per process, growth per
hour (least-squares slope over the samples after the warm-up), fds, misses.

    cargo build --workspace --release --locked --bins --example soak_probe
    python3 bench/soak.py --duration-s 3600            # the hour (BENCHMARKS.md, Robustness)
    python3 bench/soak.py --duration-s 300 --every-s 5 # a 5-minute check

Exit status: 0 when the session completed and every process was sampled to the end, 1
otherwise (the summary says why). Linux only (/proc).
"""

import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def rss_kib(pid):
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    return None


def fd_count(pid):
    try:
        return len(os.listdir(f"/proc/{pid}/fd"))
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None


def pids_of(out_dir, launcher_pid):
    """The launcher and every process it started (their pid files: `vtol run` writes
    <output dir>/pids/<name> at each start and restart)."""
    found = {"launcher": launcher_pid}
    pid_dir = out_dir / "pids"
    if pid_dir.is_dir():
        for f in sorted(pid_dir.iterdir()):
            try:
                found[f.name] = int(f.read_text().strip())
            except (ValueError, OSError):
                pass
    return found


def slope_per_hour(points):
    """Least-squares slope of (t_s, value) in value per hour; None with fewer than 2 points."""
    if len(points) < 2:
        return None
    n = len(points)
    mt = sum(t for t, _ in points) / n
    mv = sum(v for _, v in points) / n
    den = sum((t - mt) ** 2 for t, _ in points)
    if den == 0:
        return None
    return sum((t - mt) * (v - mv) for t, v in points) / den * 3600.0


def last_probe_row(path):
    """The probe's last complete CSV row, as a dict (empty before its first line)."""
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        return {}
    if len(lines) < 2:
        return {}
    header = lines[0].split(",")
    row = lines[-1].split(",")
    return dict(zip(header, row)) if len(row) == len(header) else {}


def stop(proc, timeout_s):
    """SIGINT (a session's normal stop), then SIGKILL after `timeout_s`."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--session-file", default=str(ROOT / "sessions/default.toml"))
    ap.add_argument("--session-name", default="soak", help="topics vtol/<name>/ (unique on the machine)")
    ap.add_argument("--duration-s", type=float, default=3600.0, help="simulated = wall time, s")
    ap.add_argument("--every-s", type=float, default=10.0, help="seconds between samples")
    ap.add_argument("--warmup-s", type=float, default=30.0, help="samples before this are left out of the growth fit")
    ap.add_argument("--transport", default=None, help="iceoryx2 (the session file's default) or zenoh")
    ap.add_argument("--base-port", type=int, default=None, help="zenoh: first port of the session's mesh")
    ap.add_argument("--output-dir", "--out", dest="out", default=None, help="output directory (default runs/soak-<name>)")
    ap.add_argument("--vtol", default=str(ROOT / "target/release/vtol"))
    ap.add_argument("--probe", default=str(ROOT / "target/release/examples/soak_probe"))
    a = ap.parse_args()
    if not (a.duration_s > 0 and a.every_s > 0):
        sys.exit("soak.py: --duration-s and --every-s must be positive")
    for exe in (a.vtol, a.probe):
        if not os.access(exe, os.X_OK):
            sys.exit(f"soak.py: {exe} is missing: cargo build --workspace --release --locked --bins --example soak_probe")
    out = Path(a.out or ROOT / "runs" / f"soak-{a.session_name}").resolve()
    out.mkdir(parents=True, exist_ok=True)
    # Pid files of an earlier run in this directory would be sampled as this one's.
    for f in (out / "run" / "pids").glob("*"):
        f.unlink()
    csv_path = out / "soak.csv"
    probe_path = out / "probe.csv"

    cmd = [a.vtol, "run", a.session_file, "--pacing", "realtime", "--duration-s", str(a.duration_s),
           "--session-name", a.session_name, "--output-dir", str(out / "run"), "--quiet"]
    if a.transport:
        cmd += ["--transport", a.transport]
    if a.base_port is not None:
        cmd += ["--base-port", str(a.base_port)]
    print("soak:", " ".join(cmd), flush=True)
    launcher_log = open(out / "launcher.log", "w")
    launcher = subprocess.Popen(cmd, stdout=launcher_log, stderr=subprocess.STDOUT, cwd=ROOT)

    probe = None
    rows = []  # (t_s, process, pid, rss_kib, fds)
    probe_rows = []
    t0 = time.monotonic()
    # The wall-clock bound: start-up, the run, the stop; never for ever.
    limit = t0 + a.duration_s + 180.0
    try:
        with open(csv_path, "w", newline="") as fcsv:
            w = csv.writer(fcsv)
            w.writerow(["t_s", "process", "pid", "rss_kib", "fds", "node_step", "node_overruns",
                        "node_skipped_steps", "node_lateness_last_s", "node_lateness_max_s"])
            next_t = t0
            while launcher.poll() is None and time.monotonic() < limit:
                now = time.monotonic()
                if now < next_t:
                    time.sleep(min(0.2, next_t - now))
                    continue
                next_t += a.every_s
                pids = pids_of(out / "run", launcher.pid)
                if probe is None and "node" in pids:
                    # The node starts last: the session's bus exists by then.
                    # Any process's plan names the session (its name, transport, aircraft).
                    pcmd = [a.probe, str(out / "run" / "plans" / "pilot.toml"), "--every-s", str(a.every_s)]
                    if a.transport:
                        pcmd += ["--transport", a.transport]
                    if a.transport == "zenoh":
                        # The node is the session's first process: base_port + 0.
                        port = a.base_port if a.base_port is not None else 7600
                        pcmd += ["--connect", f"tcp/127.0.0.1:{port}"]
                    probe = subprocess.Popen(pcmd, stdout=open(probe_path, "w"),
                                             stderr=open(out / "probe.log", "w"), cwd=ROOT)
                node = last_probe_row(probe_path)
                t = round(now - t0, 1)
                for name, pid in pids.items():
                    r, fds = rss_kib(pid), fd_count(pid)
                    if r is None:
                        continue
                    rows.append((t, name, pid, r, fds))
                    w.writerow([t, name, pid, r, fds, node.get("step", ""), node.get("overruns", ""),
                                node.get("skipped_steps", ""), node.get("lateness_last_s", ""),
                                node.get("lateness_max_s", "")])
                if node:
                    probe_rows.append((t, node))
                fcsv.flush()
    except KeyboardInterrupt:
        print("soak: interrupted; stopping the session", flush=True)
    finally:
        timed_out = launcher.poll() is None
        if timed_out:
            stop(launcher, 30)
        if probe is not None:
            stop(probe, 10)
        launcher_log.close()

    # Summary.
    summary = {"command": " ".join(cmd), "csv": str(csv_path), "launcher_exit": launcher.returncode,
               "duration_s": a.duration_s, "every_s": a.every_s, "processes": {}}
    print(f"\nsoak: {len(set(t for t, *_ in rows))} samples every {a.every_s} s into {csv_path}")
    print(f"{'process':<11} {'pid(s)':<14} {'RSS @warm-up':>12} {'RSS end MB':>11} {'max MB':>8} "
          f"{'growth MB/h':>12} {'fds start':>9} {'fds end':>8} {'fds max':>8}")
    for name in dict.fromkeys(n for _, n, *_ in rows):
        mine = [r for r in rows if r[1] == name]
        pids = sorted(set(r[2] for r in mine))
        after = [(t, rss / 1024) for t, _, _, rss, _ in mine if t >= a.warmup_s]
        growth = slope_per_hour(after)
        fds = [r[4] for r in mine if r[4] is not None]
        # "Start" is the end of the warm-up: a process sampled right after its fork has not
        # loaded its program yet.
        p = {"pids": pids, "rss_start_mb": (after[0][1] if after else mine[0][3] / 1024), "rss_end_mb": mine[-1][3] / 1024,
             "rss_max_mb": max(r[3] for r in mine) / 1024, "growth_mb_per_h": growth,
             "fds_start": fds[0] if fds else None, "fds_end": fds[-1] if fds else None,
             "fds_max": max(fds) if fds else None, "samples": len(mine)}
        summary["processes"][name] = p
        print(f"{name:<11} {','.join(map(str, pids)):<14} {p['rss_start_mb']:12.1f} {p['rss_end_mb']:11.1f} "
              f"{p['rss_max_mb']:8.1f} {('%.1f' % growth) if growth is not None else '-':>12} "
              f"{p['fds_start']!s:>9} {p['fds_end']!s:>8} {p['fds_max']!s:>8}")
    if probe_rows:
        last = probe_rows[-1][1]
        summary["node"] = last
        print(f"node (last Health): step {last['step']}, {last['state']}, overruns {last['overruns']}, "
              f"skipped steps {last['skipped_steps']}, lateness max {float(last['lateness_max_s']) * 1e3:.2f} ms, "
              f"longest step {float(last['step_duration_max_s']) * 1e3:.2f} ms, dropped {last['dropped']}")
    run_summary = out / "run" / "summary.json"
    ok = launcher.returncode == 0 and not timed_out
    if run_summary.exists():
        s = json.loads(run_summary.read_text())
        summary["session"] = {k: s.get(k) for k in ("completed", "sim_time_s", "wall_s", "deadline_misses",
                                                   "skipped_steps", "lateness_max_s", "rejected_total", "restarts")}
        print(f"session: completed {s.get('completed')}, {s.get('sim_time_s'):.1f} s simulated in "
              f"{s.get('wall_s'):.1f} s, deadline misses {s.get('deadline_misses')}, skipped steps "
              f"{s.get('skipped_steps')}, lateness max {s.get('lateness_max_s', 0) * 1e3:.2f} ms, "
              f"rejected {s.get('rejected_total')}, restarts {s.get('restarts')}")
        ok = ok and bool(s.get("completed"))
    else:
        print(f"session: no summary.json (launcher exit {launcher.returncode}; see {out / 'launcher.log'})")
        ok = False
    if timed_out:
        print(f"soak: the session did not end within {a.duration_s + 180:.0f} s; stopped it")
    (out / "soak_summary.json").write_text(json.dumps(summary, indent=2))
    print(f"wrote {out / 'soak_summary.json'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
