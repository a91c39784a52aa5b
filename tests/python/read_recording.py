#!/usr/bin/env python3
"""Reads a vtol MCAP recording with the STOCK readers only: `mcap` (mcap.reader) and
`mcap-ros2-support` (mcap_ros2.decoder.DecoderFactory, which decodes CDR with the
`ros2msg` schema stored in the file). JSON channels (the Foxglove pose, the scene) are parsed with json.

    python3 read_recording.py FILE [--linear] [--state-digest=FIELD,FIELD,...] [--compact]

--linear: the non-indexed reader (mcap.reader.NonSeekingReader), which reads the file from
the start record by record, as a reader must for a file whose recorder was killed; it stops
at the first damaged record, and the error is reported, not raised.
Default: make_reader on the seekable file, which uses the summary section (the indexed
reader) when the file has one.
--state-digest: also the digest of every AircraftState of each publisher, in file order, as
vtol_messages::Digest computes it (word-wise FNV-1a 64 over header sequence, step, the bits
of header time, then the bits of every value of the named fields in order), per channel as
"state_digest": {publisher id: hex}.
--compact: bus messages as [publisher id, sequence, log_time] only (every message is still
decoded whole), and the last one of each channel in full as "last".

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


FNV_BASIS = 0xCBF29CE484222325
FNV_PRIME = 0x100000001B3
MASK = (1 << 64) - 1


def fold(h, word):
    return ((h ^ word) * FNV_PRIME) & MASK


def float_bits(v):
    return struct.unpack("<Q", struct.pack("<d", v))[0]


def fold_state(h, m, fields):
    h = fold(h, m.header.sequence)
    h = fold(h, m.header.step)
    h = fold(h, float_bits(m.header.time))
    for name in fields:
        v = getattr(m, name)
        for x in (v if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else [v]):
            h = fold(h, float_bits(float(x)))
    return h


def main():
    args = sys.argv[1:]
    linear = "--linear" in args
    compact = "--compact" in args
    digest_fields = None
    for a in args:
        if a.startswith("--state-digest="):
            digest_fields = a.split("=", 1)[1].split(",")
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
                    if t is not None:
                        ch["messages"].append({"log_time": message.log_time, "xyz": [t["x"], t["y"], t["z"]]})
                    else:  # the scene (foxglove.SceneUpdate): its entities
                        ch["messages"].append({"log_time": message.log_time, "entities": len(d.get("entities", []))})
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
                if compact:
                    ch["messages"].append([rec["publisher"], rec["seq"], rec["log_time"]])
                    ch["last"] = rec
                else:
                    ch["messages"].append(rec)
                if digest_fields is not None and schema.name == "vtol_msgs/msg/AircraftState":
                    d = ch.setdefault("state_digest", {})
                    key = str(m.header.publisher_id)
                    d[key] = fold_state(d.get(key, FNV_BASIS), m, digest_fields)
        except Exception as e:  # truncated or damaged: keep what was read
            out["error"] = f"{type(e).__name__}: {e}"
    for ch in out["channels"].values():
        if "state_digest" in ch:
            ch["state_digest"] = {k: f"{v:016x}" for k, v in ch["state_digest"].items()}
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
