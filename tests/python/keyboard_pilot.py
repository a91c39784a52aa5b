"""Flies a `vtol run` session from the keyboard through a pseudo-terminal, as a person at a
terminal would: the launcher runs with the pty's slave as its controlling terminal (stdin,
stdout, stderr), this script reads everything it prints from the master and types on it.

Once the key map is printed and every process is connected, it holds the pitch-forward key
("w") for HOLD_S, as a terminal's auto-repeat sends it (a press every REPEAT_S), then waits
for the session's end. It prints one JSON object: the output, the exit code, when the keys
were sent, and the terminal's local flags after the run (raw mode undone: ICANON and ECHO).
With QUIT (a key, e.g. "esc" or "ctrl-c"), it types that key once the pitch key is
released, and the pilot's quit ends the session.

    python keyboard_pilot.py VTOL SESSION OUT_DIR SESSION_NAME [QUIT]
"""

import fcntl
import json
import os
import select
import subprocess
import sys
import termios
import time

HOLD_S = 1.0
REPEAT_S = 0.04
START_LIMIT_S = 90.0
RUN_LIMIT_S = 120.0


def main():
    vtol, session, out, name = sys.argv[1:5]
    quit_key = {"esc": b"\x1b", "ctrl-c": b"\x03"}.get(sys.argv[5]) if len(sys.argv) > 5 else None
    master, slave = os.openpty()

    def controlling_terminal():
        os.setsid()
        fcntl.ioctl(0, termios.TIOCSCTTY, 0)

    proc = subprocess.Popen(
        [vtol, "run", session, "--session-name", name, "--output-dir", out],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        preexec_fn=controlling_terminal,
        close_fds=True,
    )
    text = bytearray()

    def read_for(seconds):
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            r, _, _ = select.select([master], [], [], min(left, 0.05))
            if r:
                try:
                    chunk = os.read(master, 65536)
                except OSError:
                    return
                if not chunk:
                    return
                text.extend(chunk)

    started = time.monotonic()
    keys_at = None
    ready = False
    while proc.poll() is None and time.monotonic() - started < START_LIMIT_S:
        read_for(0.1)
        if b"keyboard pilot keys" in text and b"all processes connected" in text:
            ready = True
            break
    if ready:
        read_for(0.5)
        keys_at = time.monotonic() - started
        t0 = time.monotonic()
        while time.monotonic() - t0 < HOLD_S and proc.poll() is None:
            os.write(master, b"w")
            read_for(REPEAT_S)
        if quit_key is not None:
            read_for(0.5)
            os.write(master, quit_key)
    while proc.poll() is None and time.monotonic() - started < RUN_LIMIT_S:
        read_for(0.2)
    timed_out = proc.poll() is None
    if timed_out:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    read_for(0.3)
    lflag = termios.tcgetattr(slave)[3]
    print(
        json.dumps(
            {
                "output": text.decode("utf-8", "replace"),
                "returncode": proc.returncode,
                "timed_out": timed_out,
                "ready": ready,
                "keys_sent_at_s": keys_at,
                "icanon": bool(lflag & termios.ICANON),
                "echo": bool(lflag & termios.ECHO),
            }
        )
    )


if __name__ == "__main__":
    main()
