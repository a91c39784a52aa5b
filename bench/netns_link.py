#!/usr/bin/env python3
"""A point-to-point IP link between two network namespaces, with delay and loss, in user
space: what `tc qdisc ... netem delay D loss L` on both ends does, for kernels built
without sch_netem (CONFIG_NET_SCH_NETEM). It attaches to one TUN device in each namespace
(created beforehand: `ip -n NS tuntap add dev DEV mode tun`, addresses and `link up`
included) and writes every packet read from one to the other DELAY later, or drops it with
probability LOSS (each direction). Prints `ready` once attached; on SIGTERM prints what it
forwarded and dropped (stderr), and exits.

    netns_link.py NS_A DEV_A NS_B DEV_B --delay-ms 1 --loss 0.01
"""
import argparse
import ctypes
import fcntl
import heapq
import os
import random
import select
import signal
import struct
import sys
import time

TUNSETIFF = 0x400454CA
IFF_TUN, IFF_NO_PI = 0x0001, 0x1000
CLONE_NEWNET = 0x40000000
libc = ctypes.CDLL(None, use_errno=True)


def attach(ns: str, dev: str) -> int:
    """The TUN device `dev` of namespace `ns` (this thread enters the namespace: a device
    is looked up by name in the caller's own)."""
    nsfd = os.open(f"/run/netns/{ns}", os.O_RDONLY)
    try:
        if libc.setns(nsfd, CLONE_NEWNET) != 0:
            err = ctypes.get_errno()
            raise OSError(err, f"setns into {ns}: {os.strerror(err)}")
    finally:
        os.close(nsfd)
    fd = os.open("/dev/net/tun", os.O_RDWR)
    fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", dev.encode(), IFF_TUN | IFF_NO_PI))
    return fd


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("ns_a")
    p.add_argument("dev_a")
    p.add_argument("ns_b")
    p.add_argument("dev_b")
    p.add_argument("--delay-ms", type=float, default=1.0)
    p.add_argument("--loss", type=float, default=0.01, help="probability, 0 to 1")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    if not (a.delay_ms >= 0 and 0 <= a.loss < 1):
        sys.exit(f"netns_link: --delay-ms {a.delay_ms} must be >= 0 and --loss {a.loss} in [0, 1)")
    fa, fb = attach(a.ns_a, a.dev_a), attach(a.ns_b, a.dev_b)
    other = {fa: fb, fb: fa}
    rng = random.Random(a.seed)
    delay = a.delay_ms / 1e3
    pending: list = []  # (due, order, out fd, packet)
    counts = {"forwarded": 0, "dropped": 0}
    running = [True]
    signal.signal(signal.SIGTERM, lambda *_: running.__setitem__(0, False))
    signal.signal(signal.SIGINT, lambda *_: running.__setitem__(0, False))
    print("ready", flush=True)
    order = 0
    while running[0]:
        now = time.monotonic()
        timeout = max(0.0, pending[0][0] - now) if pending else 0.2
        try:
            ready, _, _ = select.select([fa, fb], [], [], timeout)
        except InterruptedError:
            continue
        now = time.monotonic()
        for fd in ready:
            packet = os.read(fd, 65536)
            if rng.random() < a.loss:
                counts["dropped"] += 1
                continue
            heapq.heappush(pending, (now + delay, order, other[fd], packet))
            order += 1
        now = time.monotonic()
        while pending and pending[0][0] <= now:
            _, _, out, packet = heapq.heappop(pending)
            try:
                os.write(out, packet)
                counts["forwarded"] += 1
            except OSError:
                counts["dropped"] += 1
    print(f"netns_link: forwarded {counts['forwarded']} dropped {counts['dropped']}", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
