#!/usr/bin/env python3
"""scripts/demo interrupted by Ctrl-C while it measures the heading: the terminal's SIGINT reached
ahrsd and ahrs-emu too, which stopped at once, so the demo ran on against a gone daemon and
printed a Python traceback and "no daemon" before its trap. It must stop at the Ctrl-C: exit 130,
say so, leave no process of its own behind.

  demo_interrupted.py ROOT BUILD"""
import os
import signal
import subprocess
import sys
import time

root, build = sys.argv[1], sys.argv[2]
# Its own session and process group, as a shell gives a foreground job; Ctrl-C is SIGINT to
# the whole group.
demo = subprocess.Popen([f"{root}/scripts/demo", "--build", build], stdout=subprocess.PIPE,
                        stderr=subprocess.PIPE, text=True, start_new_session=True)
work = None
deadline = time.monotonic() + 120
for line in demo.stdout:
    if line.startswith("== starting"):
        work = line.rsplit(" ", 1)[-1].strip()
    if line.startswith("== before calibration"):
        break
    if time.monotonic() > deadline:
        break
if work is None:
    demo.kill()
    sys.exit("demo_interrupted: the demo did not start its board")
time.sleep(1.0)  # inside the heading measurement
os.killpg(demo.pid, signal.SIGINT)
try:
    out, err = demo.communicate(timeout=60)
except subprocess.TimeoutExpired:
    os.killpg(demo.pid, signal.SIGKILL)
    sys.exit("demo_interrupted: the demo did not stop within 60 s of the Ctrl-C")


def left_behind():
    procs = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if work in cmd:
            procs.append(f"{pid}: {cmd}")
    return procs


for _ in range(50):
    if not left_behind():
        break
    time.sleep(0.1)
failures = []
if demo.returncode != 130:
    failures.append(f"exit {demo.returncode}, not 130")
if "demo: interrupted" not in err:
    failures.append("no 'demo: interrupted' on stderr")
# What the demo's next commands print when they run on after the Ctrl-C. (A Python helper
# interrupted in the middle may print its KeyboardInterrupt: that is the Ctrl-C, not running on.)
for bad in ("no daemon", "KeyError", "missing operand"):
    if bad in err:
        failures.append(f"'{bad}' on stderr: the demo ran on after the Ctrl-C")
failures += [f"left running: {p}" for p in left_behind()]
# ahrsd is stopped by the demo (SIGTERM, from its trap), not by the terminal's Ctrl-C: when the
# SIGINT reached it first, what the demo did next failed against a daemon already gone.
try:
    with open(f"{work}/ahrsd.log") as f:
        log = f.read()
    if "shutting down (SIGTERM)" not in log:
        last = (log.strip().splitlines() or ["no log"])[-1]
        failures.append("ahrsd was not stopped by the demo: " + last)
except OSError as e:
    failures.append(f"no ahrsd log kept: {e}")
if failures:
    print("stderr:\n" + err, file=sys.stderr)
    sys.exit("demo_interrupted: " + "; ".join(failures))
print("demo_interrupted: exit 130, stopped at the Ctrl-C, nothing left running")
