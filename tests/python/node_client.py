#!/usr/bin/env python3
"""A client of the vtol node that no one here wrote the bus code of: eclipse-zenoh for the
transport, rosbags' stock CDR codec for the payloads (from the ROS 2 .msg schema text the
node's messages crate publishes; no code of ours).

It subscribes to the node's AircraftState, decodes a few states, sends one SimControl
(SetWind, applied at the next step) and waits for its acknowledgement and for the wind to
show in the state. Prints one JSON line and exits 0 on success.

With `--credentials FILE` (the operator credentials file of a session, docs/security.md) it
publishes as that file's process and signs every message: HMAC-SHA256 under the file's key
over the CDR bytes, truncated to 16 bytes, sent as the zenoh attachment.

    python3 tests/python/node_client.py --endpoint tcp/127.0.0.1:7447 --session demo \
        --schemas DIR   # DIR/<Type>.msg: MCAP ros2msg schema text (with dependencies)
"""

import argparse
import hashlib
import hmac
import json
import math
import queue
import sys
import time

import numpy as np
import zenoh
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

SEPARATOR = "=" * 80
APPLY_NEXT_STEP = 2**64 - 1
SET_WIND = 8
ACKNOWLEDGE = 9


def fnv1a64(text: str) -> int:
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def tag(key: bytes, payload: bytes) -> bytes:
    """The bus tag of a message: HMAC-SHA256 over its CDR bytes, first 16 bytes."""
    return hmac.new(key, payload, hashlib.sha256).digest()[:16]


def load_credentials(path):
    """(process name, key) of a credentials file, or ("python", None) without one."""
    if path is None:
        return "python", None
    creds = json.load(open(path))
    return creds["process"], bytes.fromhex(creds["key"])


def zenoh_session(endpoint):
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    return zenoh.open(conf)


def load_types(store, schema_dir, name):
    """Registers `vtol_msgs/msg/<name>` and its dependencies, from either the MCAP ros2msg
    text (dependencies appended after `===` lines) or plain `.msg` files (one per type, as
    `vtol schema --msg DIR` writes into DIR/msg/)."""
    text = open(f"{schema_dir}/{name}.msg").read()
    chunks = text.split(SEPARATOR)
    types = {}
    types.update(get_types_from_msg(chunks[0], f"vtol_msgs/msg/{name}"))
    if len(chunks) == 1:
        header = f"{schema_dir}/MessageHeader.msg"
        types.update(get_types_from_msg(open(header).read(), "vtol_msgs/msg/MessageHeader"))
    for chunk in chunks[1:]:
        lines = chunk.strip().splitlines()
        assert lines[0].startswith("MSG: "), lines[0]
        pkg, typ = lines[0][5:].strip().split("/")[0], lines[0][5:].strip().split("/")[-1]
        types.update(get_types_from_msg("\n".join(lines[1:]), f"{pkg}/msg/{typ}"))
    store.register(types)


def add_session_args(ap):
    """The options every client of a running node takes: where it is and how to decode."""
    ap.add_argument("--endpoint", required=True)
    ap.add_argument("--session", required=True)
    ap.add_argument("--schemas", required=True)
    ap.add_argument("--format-version", type=int, required=True)


def main():
    ap = argparse.ArgumentParser()
    add_session_args(ap)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--credentials", default=None)
    args = ap.parse_args()
    process, key = load_credentials(args.credentials)
    deadline = time.monotonic() + args.timeout

    store = get_typestore(Stores.EMPTY)
    for name in ("AircraftState", "SimControl"):
        load_types(store, args.schemas, name)
    State = "vtol_msgs/msg/AircraftState"
    Control = "vtol_msgs/msg/SimControl"
    Header = store.types["vtol_msgs/msg/MessageHeader"]
    SimControl = store.types[Control]

    session = zenoh_session(args.endpoint)
    prefix = f"vtol/{args.session}"
    states = queue.Queue()
    acks = queue.Queue()
    sub = session.declare_subscriber(f"{prefix}/aircraft/state", lambda s: states.put(bytes(s.payload.to_bytes())))
    ack_sub = session.declare_subscriber(f"{prefix}/control/ack", lambda s: acks.put(bytes(s.payload.to_bytes())))
    pub = session.declare_publisher(f"{prefix}/control/sim")

    def next_state():
        while time.monotonic() < deadline:
            try:
                raw = states.get(timeout=0.2)
            except queue.Empty:
                continue
            return store.deserialize_cdr(raw, State)
        raise SystemExit("no AircraftState in time")

    decoded = [next_state() for _ in range(20)]
    steps = [s.header.step for s in decoded]
    assert steps == sorted(steps), steps
    for s in decoded:
        assert all(math.isfinite(v) for v in s.position_ned), s.position_ned
        q = np.asarray(s.quaternion)
        assert abs(float(q @ q) - 1.0) < 1e-9, q
    session_id = fnv1a64(args.session)
    assert decoded[0].header.session_id == session_id

    me = fnv1a64(process)
    epoch = time.time_ns()
    wind = [1.5, -0.5, 0.0]
    sequence = 0
    acked = None
    while acked is None and time.monotonic() < deadline:
        msg = SimControl(
            header=Header(
                format_version=args.format_version, type_id=10, session_id=session_id, publisher_id=me,
                publisher_epoch=epoch, sequence=sequence, step=0, time=0.0, aircraft_hash=0,
            ),
            command=SET_WIND, pacing=0, apply_at_step=APPLY_NEXT_STEP, step_count=0,
            airspeed=0.0, flight_path_angle=0.0, heading=0.0, altitude=0.0, realtime_factor=1.0,
            effector_index=0, failure=0, failure_value=0.0, wind_ned=np.array(wind, dtype=np.float64),
            ack_publisher_id=0, ack_sequence=0, effective_step=0, ack_result=0, law_mode=0,
        )
        payload = bytes(store.serialize_cdr(msg, Control))
        pub.put(payload, attachment=None if key is None else tag(key, payload))
        sequence += 1
        t_end = time.monotonic() + 0.5
        while time.monotonic() < min(t_end, deadline):
            try:
                a = store.deserialize_cdr(acks.get(timeout=0.1), Control)
            except queue.Empty:
                continue
            if a.command == ACKNOWLEDGE and a.ack_publisher_id == me:
                acked = a
                break
    if acked is None:
        raise SystemExit("no acknowledgement of the SimControl in time")
    assert acked.ack_result == 0, f"SimControl refused: {acked.ack_result}"
    effective = acked.effective_step

    while True:
        s = next_state()
        if s.header.step > effective:
            assert list(s.wind_ned) == wind, list(s.wind_ned)
            break
    print(json.dumps({
        "states_decoded": len(decoded) + 1,
        "first_step": steps[0],
        "ack_effective_step": effective,
        "wind_ned": list(map(float, s.wind_ned)),
        "altitude_m": float(s.altitude),
    }))
    sub.undeclare()
    ack_sub.undeclare()
    session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
