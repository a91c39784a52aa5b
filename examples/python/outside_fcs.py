#!/usr/bin/env python3
"""An FCS written outside the project, in the place of the `fcs` bridge of a session.

It uses no code of this project: eclipse-zenoh (the bus), pycdr2 (a stock OMG CDR codec) and
the standard library (hmac for the message tags, json for the credentials). What it relies on
is the message contract, which the ROS 2 `.msg` files describe (`vtol schema --msg DIR`):

- every message is a ROS 2 CDR payload (XCDR1, little endian, the 4-byte encapsulation
  header `00 01 00 00`) that starts with `vtol_msgs/MessageHeader`: format version 1, the
  type id of its kind (`MessageHeader.msg`: `KIND_CONTROL_DEMAND=4`, ...), the session id
  and the publisher id (FNV-1a 64 of the session's and of the process's names), the
  publisher's epoch (its start time, ns), a sequence number from 0, the step and time it
  belongs to, the aircraft hash;
- topics are `vtol/<session>/<suffix>`: this controller hears `aircraft/state`,
  `aircraft/trim` and `pilot/input`, and publishes `control/demand`, the `ControlDemand`
  the `fcs` bridge publishes: the total aerodynamic + propulsive body wrench (FRD axes,
  about the CG, gravity excluded) that the allocation bridge turns into effector demands;
- `vtol run` signs every message (docs/security.md): HMAC-SHA256 of the CDR bytes under the
  publisher's key, cut to 16 bytes, as the zenoh attachment. The launcher writes a key for
  this process too, `<run dir>/credentials/fcs.json`, because the session names the fcs as
  an outside process (`[processes.fcs] external = true`); this controller signs its demands
  with it, as the `fcs` bridge would, and checks the node's and the pilot's tags with the
  keys listed there. Without that file (a node started with `--open-bus`) it sends unsigned.

In lockstep the node computes step k+1 only once the command for step k arrived: the
demand answering state k carries step k in its header, and the node waits for it (so a
Python controller is exact, only slower than the Rust one).

The controller holds the hover, and follows the pilot's sticks with the session's laws
(ACAH pitch and roll, RCHH yaw, VRC vertical; full stick = 20 deg, 30 deg/s, 3 m/s), each
command through a rate-limited first-order command model (`CommandModel`), as an explicit
model-following FCS does:

- attitude (roll, pitch): a PD law on the Euler angle error to the model, in angular
  acceleration: nu = wn^2 (phi_ref - phi) + 2 zeta wn (phi_ref' - phi'); the moment is I nu
  (I the principal inertias). wn = 2.5 rad/s, zeta = 0.9: below a third of the bandwidth
  of the rotors' 0.08 s first-order lag (1/(3 tau) ~ 4 rad/s), so the lag costs little phase
  margin (Stevens, Lewis and Johnson, "Aircraft Control and Simulation", 3rd ed., 4.3);
- yaw (RCHH): the heading held on the integral of the modelled heading rate, a PD (wn 1.5
  rad/s) with the model's acceleration fed forward; the model's acceleration is limited
  to 0.12 rad/s^2 because the lift rotors' reaction torques are a weak yaw effector: a
  harder yaw demand saturates them and the allocation takes thrust and roll from the others;
- vertical (VRC): the down position held on the integral of the modelled climb rate, a
  PID (wn 2 rad/s, the integral bounded) with the model's acceleration fed forward; the
  body force is -m (g - a_down), divided by cos(phi) cos(theta) so that the vertical
  component is kept when the aircraft banks;
- the horizontal forces are the trim's (the weight's components along body x and y at the
  trim attitude, opposed); the trim moment about the CG is zero.

Run it beside `vtol run sessions/outside_fcs.toml` (README.md, "An outside FCS"):

    python3 examples/python/outside_fcs.py --run-dir runs/outside_fcs
"""

import argparse
import hashlib
import hmac
import json
import math
import os
import queue
import sys
import time
from dataclasses import dataclass

import zenoh
from pycdr2 import IdlStruct
from pycdr2.types import array, float64, uint32, uint64

# ---- the message contract (vtol_msgs/msg/*.msg) ------------------------------------------

FORMAT_VERSION = 1  # MessageHeader.format_version
KIND_PILOT_INPUT = 3  # MessageHeader.msg: uint32 KIND_PILOT_INPUT=3
KIND_CONTROL_DEMAND = 4
KIND_AIRCRAFT_STATE = 6
KIND_TRIM_POINT = 7
TAG_LEN = 16  # HMAC-SHA256 truncated to 16 bytes (RFC 2104 section 5)
G = 9.80665  # standard gravity, m/s^2 (the engine's)


@dataclass
class MessageHeader(IdlStruct, typename="vtol_msgs/msg/MessageHeader"):
    format_version: uint32
    type_id: uint32
    session_id: uint64
    publisher_id: uint64
    publisher_epoch: uint64
    sequence: uint64
    step: uint64
    time: float64
    aircraft_hash: uint64


@dataclass
class AircraftState(IdlStruct, typename="vtol_msgs/msg/AircraftState"):
    header: MessageHeader
    position_ned: array[float64, 3]
    velocity_ned: array[float64, 3]
    velocity_body: array[float64, 3]
    quaternion: array[float64, 4]
    euler: array[float64, 3]
    body_rates: array[float64, 3]
    acceleration_ned: array[float64, 3]
    angular_acceleration_body: array[float64, 3]
    specific_force_body: array[float64, 3]
    wind_ned: array[float64, 3]
    airspeed: float64
    alpha: float64
    beta: float64
    altitude: float64


@dataclass
class TrimPoint(IdlStruct, typename="vtol_msgs/msg/TrimPoint"):
    header: MessageHeader
    reason: uint32
    converged: uint32
    source_publisher_id: uint64
    source_sequence: uint64
    airspeed: float64
    flight_path_angle: float64
    heading: float64
    altitude: float64
    position_ned: array[float64, 3]
    velocity_body: array[float64, 3]
    quaternion: array[float64, 4]
    body_rates: array[float64, 3]
    velocity_ned: array[float64, 3]
    euler: array[float64, 3]
    alpha: float64
    beta: float64
    residual: float64
    power: float64
    effector_count: uint32
    reserved: uint32
    effector_value: array[float64, 64]


@dataclass
class PilotInput(IdlStruct, typename="vtol_msgs/msg/PilotInput"):
    header: MessageHeader
    mode: uint32
    buttons: uint32
    roll: float64
    pitch: float64
    yaw: float64
    throttle: float64
    transition: float64
    aux: array[float64, 8]


@dataclass
class ControlDemand(IdlStruct, typename="vtol_msgs/msg/ControlDemand"):
    header: MessageHeader
    mode: uint32
    reserved: uint32
    force_body: array[float64, 3]
    moment_body: array[float64, 3]
    axis_weight: array[float64, 6]
    transition: float64


def fnv1a64(text: str) -> int:
    """Session and publisher ids: 64-bit FNV-1a of the name."""
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def tag(key: bytes, payload: bytes) -> bytes:
    return hmac.new(key, payload, hashlib.sha256).digest()[:TAG_LEN]


# ---- the controller ----------------------------------------------------------------------


def wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class CommandModel:
    """The reference a command is followed through: a first-order approach to the command
    (time constant `tau`) whose rate is limited to `rate_max`, the authority the axis can
    spend on manoeuvring and keep some for holding the others (a command model of an
    explicit model-following law, as the project's FCS has)."""

    def __init__(self, tau, rate_max, value=0.0):
        self.tau, self.rate_max, self.value, self.rate = tau, rate_max, value, 0.0

    def follow(self, command, dt):
        self.rate = max(-self.rate_max, min(self.rate_max, (command - self.value) / self.tau))
        self.value += self.rate * dt
        return self.value, self.rate


class HoverController:
    """Attitude + altitude (and heading) hold, following the sticks; see the module text."""

    ATT_WN, ATT_ZETA = 2.5, 0.9  # roll and pitch, rad/s
    YAW_WN, YAW_ZETA = 1.5, 1.0  # heading
    Z_WN, Z_ZETA = 2.0, 1.0  # down position
    Z_KI, Z_INT_MAX = 0.05, 0.3  # integral gain of the height hold, 1/s; its largest share, m/s^2
    ATTITUDE_FULL = math.radians(20.0)  # full stick, as [fcs.scaling] of the session
    YAW_RATE_FULL = math.radians(30.0)
    CLIMB_FULL = 3.0
    # Command models: attitude 0.25 s and at most 20 deg/s; yaw rate 0.3 s and at most
    # 0.12 rad/s^2 (the lift rotors' reaction torques are a weak yaw effector: a harder yaw
    # saturates them and costs thrust and attitude); climb rate 0.2 s and at most 2 m/s^2.
    ATT_TAU, ATT_RATE_MAX = 0.25, math.radians(20.0)
    YAW_TAU, YAW_ACC_MAX = 0.3, 0.12
    CLIMB_TAU, CLIMB_ACC_MAX = 0.2, 2.0

    def __init__(self, mass_kg, inertia_kg_m2):
        self.m = mass_kg
        self.inertia = inertia_kg_m2
        self.trim = None

    def reset(self, trim: TrimPoint, step: int):
        """A new design point: the trim the node started from (or reset to)."""
        self.trim = trim
        self.trim_step = step
        phi0, theta0, psi0 = trim.euler
        # The weight's components in body axes at the trim attitude, opposed: the trim force
        # (about the CG the trim moment is zero: the node trims every acceleration to zero).
        self.f_trim = [
            self.m * G * math.sin(theta0),
            -self.m * G * math.sin(phi0) * math.cos(theta0),
            -self.m * G * math.cos(phi0) * math.cos(theta0),
        ]
        self.att = [CommandModel(self.ATT_TAU, self.ATT_RATE_MAX, phi0), CommandModel(self.ATT_TAU, self.ATT_RATE_MAX, theta0)]
        self.yaw_rate = CommandModel(self.YAW_TAU, self.YAW_ACC_MAX)
        self.climb = CommandModel(self.CLIMB_TAU, self.CLIMB_ACC_MAX)  # down speed, m/s
        self.psi_ref = psi0
        self.z_ref = trim.position_ned[2]
        self.z_int = 0.0
        self.last_t = None

    def step(self, st: AircraftState, pilot: PilotInput):
        """ControlDemand force and moment (body FRD, N and N m) for state `st`."""
        t = st.header.time
        dt = 1e-3 if self.last_t is None else max(t - self.last_t, 0.0)
        self.last_t = t
        phi, theta, psi = st.euler
        p, q, r = st.body_rates
        # Commands from the sticks: ACAH angles, RCHH heading rate, VRC climb rate.
        (phi_ref, phi_ref_dot) = self.att[0].follow(pilot.roll * self.ATTITUDE_FULL, dt)
        (theta_ref, theta_ref_dot) = self.att[1].follow(pilot.pitch * self.ATTITUDE_FULL, dt)
        (r_ref, r_ref_dot) = self.yaw_rate.follow(pilot.yaw * self.YAW_RATE_FULL, dt)
        (w_ref, w_ref_dot) = self.climb.follow(-(pilot.throttle - 0.5) * 2.0 * self.CLIMB_FULL, dt)
        self.psi_ref = wrap_pi(self.psi_ref + r_ref * dt)
        self.z_ref += w_ref * dt

        # Euler-angle rates from body rates (ZYX kinematics): what the PD damps.
        phi_dot = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(theta)
        theta_dot = q * math.cos(phi) - r * math.sin(phi)
        psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
        wn, z = self.ATT_WN, self.ATT_ZETA
        nu_roll = wn * wn * (phi_ref - phi) + 2 * z * wn * (phi_ref_dot - phi_dot)
        nu_pitch = wn * wn * (theta_ref - theta) + 2 * z * wn * (theta_ref_dot - theta_dot)
        wn, z = self.YAW_WN, self.YAW_ZETA
        nu_yaw = r_ref_dot + wn * wn * wrap_pi(self.psi_ref - psi) + 2 * z * wn * (r_ref - psi_dot)
        ixx, iyy, izz = self.inertia
        moment = [ixx * nu_roll, iyy * nu_pitch, izz * nu_yaw]

        # Vertical: PID on the down position, acceleration down positive, with the command
        # model's acceleration fed forward; the integral's share is bounded (anti-windup).
        z_err = self.z_ref - st.position_ned[2]
        w_err = w_ref - st.velocity_ned[2]
        wn, z = self.Z_WN, self.Z_ZETA
        lim = self.Z_INT_MAX / (self.Z_KI * wn * wn)
        self.z_int = max(-lim, min(lim, self.z_int + z_err * dt))
        a_down = w_ref_dot + wn * wn * z_err + 2 * z * wn * w_err + self.Z_KI * wn * wn * self.z_int
        tilt = max(math.cos(phi) * math.cos(theta), 0.5)
        f_z = -self.m * (G - a_down) / tilt
        force = [self.f_trim[0], self.f_trim[1], f_z]
        return force, moment


# ---- the bus -----------------------------------------------------------------------------


class Credentials:
    """`<run dir>/credentials/<process>.json`: this process's key, and the keys of the
    publishers it hears (hex), written by `vtol run` (docs/security.md)."""

    def __init__(self, path):
        with open(path) as f:
            c = json.load(f)
        self.key = bytes.fromhex(c["key"])
        self.keys = {fnv1a64(name): bytes.fromhex(k) for name, k in c.get("keys", {}).items()}

    def check(self, publisher_id: int, payload: bytes, attachment) -> bool:
        key = self.keys.get(publisher_id)
        return key is not None and attachment is not None and hmac.compare_digest(tag(key, payload), attachment)


def zenoh_session(listen, connect):
    """A zenoh peer like the session's processes: no multicast scouting, no gossip, explicit
    endpoints (it connects to every process: nothing is learnt from gossip)."""
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(listen))
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    return zenoh.open(conf)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--session", default="outside_fcs", help="session name (topics vtol/<session>/...)")
    ap.add_argument("--run-dir", default="runs/outside_fcs", help="the session's output directory (credentials/fcs.json)")
    ap.add_argument("--process", default="fcs", help="the bridge whose place this process takes")
    ap.add_argument("--base-port", type=int, default=7650, help="the session's [transport] base_port")
    ap.add_argument("--processes", type=int, default=6, help="processes of the session's port range (node, pilot, fcs, allocation, actuators, monitor)")
    ap.add_argument("--slot", type=int, default=2, help="this process's port slot (the fcs's: 2)")
    ap.add_argument("--mass-kg", type=float, default=2700.0, help="aircraft mass (`vtol check aircraft/lift_cruise.toml`)")
    ap.add_argument(
        "--inertia",
        default="14000,13000,26000",
        help="principal inertias Ixx,Iyy,Izz, kg m^2 (lift_cruise.toml: point masses about the CG, rounded; the PD gains tolerate +-30 %%)",
    )
    ap.add_argument("--idle-exit-s", type=float, default=5.0, help="exit after this long without a state, once the session ran")
    ap.add_argument("--start-timeout-s", type=float, default=120.0, help="give up if no state comes within this")
    args = ap.parse_args()

    creds_path = os.path.join(args.run_dir, "credentials", f"{args.process}.json")
    creds = None
    for _ in range(50):  # the launcher writes it before it starts anything: wait briefly
        if os.path.exists(creds_path):
            creds = Credentials(creds_path)
            break
        time.sleep(0.1)
    if creds is None:
        print(f"{args.process}: no {creds_path}: publishing unsigned (an open bus)", file=sys.stderr)

    session_id = fnv1a64(args.session)
    publisher_id = fnv1a64(args.process)
    epoch = time.time_ns()
    endpoint = lambda i: f"tcp/127.0.0.1:{args.base_port + i}"
    listen = [endpoint(args.slot)]
    connect = [endpoint(i) for i in range(args.processes) if i != args.slot]
    prefix = f"vtol/{args.session}"
    ctl = HoverController(args.mass_kg, [float(v) for v in args.inertia.split(",")])

    inbox = queue.Queue()
    z = zenoh_session(listen, connect)

    def on(kind):
        def cb(sample):
            att = sample.attachment
            inbox.put((kind, bytes(sample.payload.to_bytes()), None if att is None else bytes(att.to_bytes())))

        return cb

    subs = [
        z.declare_subscriber(f"{prefix}/aircraft/state", on(KIND_AIRCRAFT_STATE)),
        z.declare_subscriber(f"{prefix}/aircraft/trim", on(KIND_TRIM_POINT)),
        z.declare_subscriber(f"{prefix}/pilot/input", on(KIND_PILOT_INPUT)),
    ]
    pub = z.declare_publisher(f"{prefix}/control/demand")
    print(f"{args.process}: outside FCS on {prefix}, listening on {listen[0]}, connected to {', '.join(connect)}", flush=True)

    types = {KIND_AIRCRAFT_STATE: AircraftState, KIND_TRIM_POINT: TrimPoint, KIND_PILOT_INPUT: PilotInput}
    pilot = PilotInput(MessageHeader(0, 0, 0, 0, 0, 0, 0, 0.0, 0), 0, 0, 0.0, 0.0, 0.0, 0.5, 0.0, [0.0] * 8)
    last_step = None
    sequence = 0
    refused = 0
    started = time.monotonic()
    last_heard = None
    next_report = time.monotonic() + 1.0
    trim_key = None
    try:
        while True:
            try:
                kind, payload, att = inbox.get(timeout=0.5)
            except queue.Empty:
                now = time.monotonic()
                if last_heard is not None and now - last_heard > args.idle_exit_s:
                    print(f"{args.process}: no state for {args.idle_exit_s} s: the session is over", flush=True)
                    break
                if last_heard is None and now - started > args.start_timeout_s:
                    print(f"{args.process}: no state within {args.start_timeout_s} s: is the session running?", file=sys.stderr)
                    return 1
                continue
            try:
                msg = types[kind].deserialize(payload)
            except Exception:  # malformed: counted, never used
                refused += 1
                continue
            h = msg.header
            if h.format_version != FORMAT_VERSION or h.type_id != kind or h.session_id != session_id:
                refused += 1
                continue
            if creds is not None and not creds.check(h.publisher_id, payload, att):
                refused += 1  # unauthenticated: not from the session's node or pilot
                continue
            if kind == KIND_TRIM_POINT:
                key = (h.step, msg.reason, msg.source_sequence)
                if key != trim_key:  # the node re-announces it: a new one is a reset
                    trim_key = key
                    ctl.reset(msg, h.step)
                    last_step = None if h.step == 0 else h.step - 1
                continue
            if kind == KIND_PILOT_INPUT:
                pilot = msg
                continue
            last_heard = time.monotonic()
            if ctl.trim is None or (last_step is not None and h.step <= last_step):
                continue  # no design yet, or a state already answered (a re-announcement)
            force, moment = ctl.step(msg, pilot)
            last_step = h.step
            d = ControlDemand(
                MessageHeader(FORMAT_VERSION, KIND_CONTROL_DEMAND, session_id, publisher_id, epoch, sequence, h.step, h.time, h.aircraft_hash),
                0,
                0,
                force,
                moment,
                [0.0] * 6,  # the allocation's default weights
                0.0,  # transition: hover
            )
            sequence += 1
            out = d.serialize()
            pub.put(out, attachment=None if creds is None else tag(creds.key, out))
            now = time.monotonic()
            if now >= next_report:
                next_report = now + 1.0
                phi, theta, psi = (math.degrees(v) for v in msg.euler)
                print(
                    f"{args.process}: t {h.time:6.2f} s  altitude {msg.altitude:7.2f} m  roll {phi:6.2f}  pitch {theta:6.2f}  heading {psi:7.2f} deg  climb {-msg.velocity_ned[2]:5.2f} m/s",
                    flush=True,
                )
    except KeyboardInterrupt:
        pass
    finally:
        for s in subs:
            s.undeclare()
        z.close()
    print(f"{args.process}: answered {sequence} states, refused {refused} messages", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
