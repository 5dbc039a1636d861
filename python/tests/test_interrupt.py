"""Ctrl-C (SIGINT) during a long plan returns within a second with KeyboardInterrupt, for a
built-in planner and for a lattice build; the process stays usable afterwards."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import uavplan

CHILD = textwrap.dedent("""
    import sys, time, uavplan
    s = uavplan.preset("paper", n=10)
    problem = uavplan.Problem(s)
    print("ready", flush=True)
    try:
        uavplan.plan(problem, "ga", generations=10**6)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
    r = uavplan.plan(problem, "dp")  # still usable
    print("after", r.cost, flush=True)
""")


def test_sigint_from_another_process_stops_a_long_plan_within_a_second():
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "ready"
    time.sleep(0.5)  # well inside the GA's 10^8 generations
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    line = child.stdout.readline().split()
    out, err = child.communicate(timeout=60)
    assert line[0] == "interrupted", (line, err, child.returncode)
    assert float(line[1]) - sent < 1.0
    assert out.startswith("after 460.0428888"), (out, err, child.returncode)


def test_sigint_from_a_thread_stops_a_lattice_build():
    d = uavplan.preset("paper").to_dict()
    d["lattice"]["h_y_km"], d["lattice"]["h_z_km"] = 0.25, 0.025  # 40 times the paper's nodes
    s = uavplan.scenario(d)
    t0 = time.monotonic()
    uavplan.Problem(s)
    full = time.monotonic() - t0  # the build uninterrupted, on this machine now
    delay = full / 10
    timer = threading.Timer(delay, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        uavplan.Problem(s)
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < delay + 1.0  # within a second of the signal
