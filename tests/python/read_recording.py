#!/usr/bin/env python3
"""Reads a vtol MCAP recording with the STOCK readers only: `mcap` (mcap.reader) and
`mcap-ros2-support` (mcap_ros2.decoder.DecoderFactory, which decodes CDR with the
`ros2msg` schema stored in the file). JSON channels (the Foxglove pose) are parsed with json.

    python3 read_recording.py FILE [--linear]

--linear: the non-indexed reader (mcap.reader.NonSeekingReader), which reads the file from
the start record by record, as a reader must for a file whose recorder was killed; it stops
at the first damaged record, and the error is reported, not raised.
Default: make_reader on the seekable file, which uses the summary section (the indexed
reader) when the file has one.

Prints one JSON object: {"reader", "has_summary", "error", "channels": {topic: {"schema",
"encoding", "count", "messages": [...]}}}; each bus message as {"seq", "step", "log_time",
"publish_time", "f": {field: value}} with a few fields per type, floats as the hex of their
IEEE-754 bits (so a comparison is bit-exact), and the Foxglove pose as its translation.
"""

import json
import struct
import sys

from mcap.reader import NonSeekingReader, make_reader
from mcap_ros2.decoder import DecoderFactory

# Fields compared per message type (every message is decoded whole regardless).
FIELDS = {
    "vtol_msgs/msg/AircraftState": ["position_ned", "velocity_ned", "quaternion", "body_rates", "airspeed", "alpha"],
    "vtol_msgs/msg/PilotInput": ["mode", "roll", "pitch", "yaw", "throttle", "aux"],
    "vtol_msgs/msg/EffectorCommand": ["effector_count", "value"],
    "vtol_msgs/msg/EffectorStatus": ["effector_count", "health", "value"],
    "vtol_msgs/msg/ControlDemand": ["force_body", "moment_body"],
    "vtol_msgs/msg/EffectorDemand": ["effector_count", "value"],
    "vtol_msgs/msg/Loads": ["rotor_count", "rotor_thrust", "total_force_body", "total_power"],
    "vtol_msgs/msg/Health": ["state", "step", "received", "rejected"],
}


def bits(v):
    """Floats as the hex of their bits; ints as ints; sequences element-wise."""
    if isinstance(v, float):
        return struct.pack("<d", v).hex()
    if isinstance(v, (bytes, bytearray)):
        return list(v)
    if isinstance(v, (list, tuple)):
        return [bits(x) for x in v]
    if hasattr(v, "tolist"):  # array.array / numpy
        return bits(v.tolist())
    return v


def main():
    args = sys.argv[1:]
    linear = "--linear" in args
    path = [a for a in args if not a.startswith("--")][0]
    out = {"reader": "linear" if linear else "indexed", "has_summary": False, "error": None, "channels": {}}
    decoders = {}
    factory = DecoderFactory()
    with open(path, "rb") as f:
        if linear:
            reader = NonSeekingReader(f)
        else:
            reader = make_reader(f)
            try:
                summary = reader.get_summary()
                out["has_summary"] = summary is not None and len(summary.chunk_indexes) > 0
            except Exception as e:  # a truncated file has no footer
                out["summary_error"] = f"{type(e).__name__}: {e}"
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                ch = out["channels"].setdefault(
                    channel.topic,
                    {"schema": schema.name if schema else "", "encoding": channel.message_encoding, "count": 0, "messages": []},
                )
                ch["count"] += 1
                if channel.message_encoding == "json":
                    d = json.loads(message.data)
                    t = d.get("translation") or d.get("pose", {}).get("position")
                    ch["messages"].append({"log_time": message.log_time, "xyz": [t["x"], t["y"], t["z"]]})
                    continue
                dec = decoders.get(schema.id)
                if dec is None:
                    dec = factory.decoder_for(channel.message_encoding, schema)
                    decoders[schema.id] = dec
                m = dec(message.data)
                rec = {
                    "seq": m.header.sequence,
                    "step": m.header.step,
                    "time": bits(m.header.time),
                    "publisher": m.header.publisher_id,
                    "log_time": message.log_time,
                    "publish_time": message.publish_time,
                    "f": {k: bits(getattr(m, k)) for k in FIELDS.get(schema.name, [])},
                }
                ch["messages"].append(rec)
        except Exception as e:  # truncated or damaged: keep what was read
            out["error"] = f"{type(e).__name__}: {e}"
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
