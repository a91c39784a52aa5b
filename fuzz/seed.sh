#!/usr/bin/env bash
# Seeds corpus/<target>/ from the repository's own files: the example aircraft, sessions and
# pilot scripts, a node configuration, the reference recordings and the bus messages in them
# (one file per channel: its first messages; for bus_receive, framed streams of them).
set -euo pipefail
cd "$(dirname "$0")"
root=..
for t in cdr_decode bus_receive aircraft session pilot_script node_config mcap; do mkdir -p "corpus/$t"; done
cp "$root"/aircraft/*.toml corpus/aircraft/
cp "$root"/sessions/default.toml "$root"/sessions/rotor_failure.toml corpus/session/
cp "$root"/sessions/*_pilot.toml corpus/pilot_script/
cat > corpus/node_config/lockstep.toml <<TOML
aircraft = "$(cd "$root" && pwd)/aircraft/quadrotor.toml"
session = "fuzz"
dt_s = 0.001
pacing = "lockstep"
actuators = "external"
failsafe = "trim"
command_timeout_s = 0.5
realtime_factor = 1.0
steps = 1000

[initial]
airspeed_m_s = 0.0
altitude_m = 50.0
TOML
# Recordings: whole ones are large (MB); their heads are what a killed recorder leaves.
for f in "$root"/recordings/*.mcap; do
  head -c 65536 "$f" > "corpus/mcap/$(basename "$f" .mcap)-head.mcap"
done
# The stock MCAP reader (the `mcap` Python package): from tests/run's virtual environment if
# it exists, else PYTHON or python3.
python=${PYTHON:-python3}
[ -z "${PYTHON:-}" ] && [ -x "$root/target/test-python/bin/python" ] && python=$root/target/test-python/bin/python
"$python" - "$root"/recordings/default.mcap <<'PY'
import struct, sys
from mcap.reader import make_reader
seen = {}
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        if channel.message_encoding != "cdr":
            continue
        got = seen.setdefault(channel.topic, [])
        if len(got) < 3:
            got.append(message.data)
stream = b""
for i, (topic, msgs) in enumerate(sorted(seen.items())):
    for j, m in enumerate(msgs):
        open(f"corpus/cdr_decode/{i:02d}-{j}.bin", "wb").write(m)
        kind = struct.unpack_from("<I", m, 8)[0] - 1  # index in MessageKind::ALL
        frame = bytes([kind]) + struct.pack("<H", len(m)) + m
        open(f"corpus/bus_receive/{i:02d}-{j}.bin", "wb").write(frame)
        stream += frame
open("corpus/bus_receive/stream.bin", "wb").write(stream)
print(f"seeded {sum(map(len, seen.values()))} messages of {len(seen)} channels")
PY
echo "corpus: $(find corpus -type f | wc -l) files"
