#!/usr/bin/env python3
"""An intruder on a session's zenoh bus: a peer that reached one endpoint but holds no
credentials (docs/security.md). It sends well-formed messages a node would obey if it
trusted publisher ids: EffectorCommands stamped with the actuators' publisher id (with
rotor speeds scaled by --scale), SimControl Pause from the operator's id and from its own,
and the forged headers that used to lock a publisher out (sequence and epoch 2^64-1).
Every message is a valid CDR encoding from the published .msg schema (rosbags), without
a tag or with a wrong one. Prints one JSON line with what it sent.

    python3 tests/python/intruder.py --endpoint tcp/127.0.0.1:7447 --session demo \
        --schemas DIR --format-version N --effectors 4 --speed 500 --scale 0.8
"""

import argparse
import json
import os
import queue
import sys
import time

import numpy as np
from rosbags.typesys import Stores, get_typestore

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from node_client import add_session_args, fnv1a64, load_types, zenoh_session  # noqa: E402

PAUSE = 2
MAX = 2**64 - 1


def main():
    ap = argparse.ArgumentParser()
    add_session_args(ap)
    ap.add_argument("--effectors", type=int, required=True)
    ap.add_argument("--speed", type=float, required=True, help="trim rotor speed, rad/s")
    ap.add_argument("--scale", type=float, default=0.8)
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--timeout", type=float, default=30.0)
    args = ap.parse_args()
    deadline = time.monotonic() + args.timeout

    store = get_typestore(Stores.EMPTY)
    for name in ("AircraftState", "SimControl", "EffectorCommand"):
        load_types(store, args.schemas, name)
    Header = store.types["vtol_msgs/msg/MessageHeader"]
    Command = store.types["vtol_msgs/msg/EffectorCommand"]
    Control = store.types["vtol_msgs/msg/SimControl"]

    session = zenoh_session(args.endpoint)
    prefix = f"vtol/{args.session}"
    states = queue.Queue()
    sub = session.declare_subscriber(f"{prefix}/aircraft/state", lambda s: states.put(bytes(s.payload.to_bytes())))
    commands = session.declare_publisher(f"{prefix}/effector/command")
    controls = session.declare_publisher(f"{prefix}/control/sim")
    state = None
    while state is None and time.monotonic() < deadline:
        try:
            state = store.deserialize_cdr(states.get(timeout=0.2), "vtol_msgs/msg/AircraftState")
        except queue.Empty:
            pass
    if state is None:
        raise SystemExit("no AircraftState in time: cannot aim")
    # Wait until both publishers are matched, so that nothing is lost before the node sees it.
    while time.monotonic() < deadline and not (
        commands.matching_status.matching and controls.matching_status.matching
    ):
        time.sleep(0.05)
    sid, ahash = state.header.session_id, state.header.aircraft_hash
    actuators, operator, me = fnv1a64("actuators"), fnv1a64("operator"), fnv1a64("intruder")
    epoch = time.time_ns()

    def header(type_id, pub, seq, step, aircraft_hash, pub_epoch=epoch):
        return Header(
            format_version=args.format_version, type_id=type_id, session_id=sid, publisher_id=pub,
            publisher_epoch=pub_epoch, sequence=seq, step=step, time=step * 1e-3, aircraft_hash=aircraft_hash,
        )

    values = np.zeros(64, dtype=np.float64)
    values[: args.effectors] = args.speed * args.scale
    sent = {"commands": 0, "controls": 0, "wrong_tag": 0}
    for i in range(args.count):
        step = state.header.step + i
        forged = [(epoch, i)]
        if i == 0:
            forged = [(epoch, MAX), (MAX, 0)]  # the lock-out forgeries
        for pub_epoch, seq in forged:
            c = Command(header=header(1, actuators, seq, step, ahash, pub_epoch), effector_count=args.effectors,
                        reserved=0, value=values)
            payload = bytes(store.serialize_cdr(c, "vtol_msgs/msg/EffectorCommand"))
            # Every other message carries a tag, but not one made with the actuators' key.
            wrong = i % 2 == 1
            commands.put(payload, attachment=os.urandom(16) if wrong else None)
            sent["commands"] += 1
            sent["wrong_tag"] += wrong
        if i % 20 == 0:
            for pub in (operator, me):
                m = Control(
                    header=header(10, pub, i, 0, 0), command=PAUSE, pacing=0, apply_at_step=MAX, step_count=0,
                    airspeed=0.0, flight_path_angle=0.0, heading=0.0, altitude=0.0, realtime_factor=1.0,
                    effector_index=0, failure=0, failure_value=0.0, wind_ned=np.zeros(3, dtype=np.float64),
                    ack_publisher_id=0, ack_sequence=0, effective_step=0, ack_result=0, law_mode=0,
                )
                controls.put(bytes(store.serialize_cdr(m, "vtol_msgs/msg/SimControl")))
                sent["controls"] += 1
        time.sleep(0.002)
    print(json.dumps(sent))
    sub.undeclare()
    session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
