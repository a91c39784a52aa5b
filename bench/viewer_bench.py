#!/usr/bin/env python3
"""Lockstep cost of the live viewer: the default session (lockstep, iceoryx2, the loop on one
core) with the viewer off, and with the viewer on and a stock Foxglove client connected
(tests/node/foxglove_client.mjs, subscribed to every channel the live layout names, on core 1
beside the viewer: the loop is on core 0), rounds alternated in the same run. Prints steps/s per run and the median ratio on/off.

    cargo build --workspace --release --locked
    (cd tests/node && npm ci)
    python3 bench/viewer_bench.py --rounds 3 --duration-s 10

steps/s is the node's own: simulated steps over the node's loop wall time, from its result
(results/node.json), so the start-up (trim, designs) of the processes is not counted. Needs
free ports for the viewer (--port). No assertion: the figures go into BENCHMARKS.md.
"""

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VTOL = ROOT / "target" / "release" / "vtol"
CLIENT = ROOT / "tests" / "node"


def layout_topics(session):
    text = (ROOT / "recordings" / "foxglove_layout_live.json").read_text()
    topics = set()
    for part in text.split('vtol/default/')[1:]:
        end = min(i for i in (part.find('"'), part.find("\\")) if i >= 0)
        topics.add(f"vtol/{session}/" + part[:end])
    return sorted(topics)


def wait_port(port, limit_s):
    deadline = time.time() + limit_s
    while time.time() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return True
        time.sleep(0.05)
    return False


def node_rate(out):
    """The node's steps/s over its own loop wall time (its result: "... after N steps (S s
    simulated, W s wall) ..."), as node/runtime/examples/ring_bench/main.rs reads it."""
    result = json.loads((out / "results" / "node.json").read_text())
    steps = float(result["node"]["steps"])
    wall = float(result["report"].split(" s wall")[0].rsplit(" ", 1)[-1])
    summary = json.loads((out / "summary.json").read_text())
    return steps / wall, summary


def one_run(view, port, duration_s, index, connect=True):
    name = f"viewer-bench-{os.getpid()}-{index}"
    out = Path(tempfile.mkdtemp(prefix=f"vtol-{name}-"))
    cmd = [str(VTOL), "run", str(ROOT / "sessions" / "default.toml"), "--session-name", name,
           "--duration", str(duration_s), "--output-dir", str(out), "--quiet"]
    if view:
        cmd += ["--view", f"127.0.0.1:{port}"]
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client = None
    if view and connect:
        if not wait_port(port, 60):
            run.kill()
            sys.exit("the viewer never listened")
        # Subscribed to every layout channel until the server goes away.
        # On the viewer's core, not the loop's (core 0 in sessions/default.toml).
        client = subprocess.Popen(["taskset", "-c", "1", "/usr/bin/node", "foxglove_client.mjs", f"ws://127.0.0.1:{port}", "0",
                                   str(duration_s * 10 + 60), ",".join(layout_topics(name))],
                                  cwd=CLIENT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stdout, stderr = run.communicate(timeout=600)
    received = None
    if client is not None:
        try:
            cout, _ = client.communicate(timeout=30)
            report = json.loads(cout.strip() or "{}")
            received = len(report.get("last", {}))
        except (subprocess.TimeoutExpired, json.JSONDecodeError):
            client.kill()
    if run.returncode != 0:
        sys.exit(f"vtol run failed:\n{stdout}\n{stderr}")
    rate, summary = node_rate(out)
    return rate, summary.get("steps_per_s"), received


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--duration-s", type=float, default=10.0)
    p.add_argument("--port", type=int, default=18765)
    p.add_argument("--no-client", action="store_true", help="viewer on without a client connected")
    a = p.parse_args()
    if not VTOL.is_file():
        sys.exit(f"{VTOL}: build it first (cargo build --workspace --release --locked)")
    if not (CLIENT / "node_modules" / "@foxglove" / "ws-protocol").is_dir():
        sys.exit(f"the Node.js client is not installed: npm ci --prefix {CLIENT}")
    off, on = [], []
    for r in range(a.rounds):
        for view in (False, True):
            rate, session_rate, topics = one_run(view, a.port, a.duration_s, 2 * r + int(view), not a.no_client)
            (on if view else off).append(rate)
            what = f"viewer on, client got {topics} topics" if view else "viewer off"
            print(f"round {r + 1}: {what}: {rate:,.0f} steps/s (session {session_rate:,.0f})", flush=True)
    ratio = statistics.median(on) / statistics.median(off)
    print(f"median off {statistics.median(off):,.0f} steps/s, on {statistics.median(on):,.0f} steps/s: on/off = {ratio:.3f}")


if __name__ == "__main__":
    main()
