#!/usr/bin/env python3
"""`plan`'s progress line on a terminal: run under a pseudo-terminal (Python's pty module), a
long enough plan shows lines of the form

    [ 42%] <phase> (<elapsed> elapsed, ~<time> left)

(carriage-return rewritten in place, erased at the end); with stdout and stderr redirected to
pipes the same plan prints no progress at all -- no carriage return, no escape sequence, no
"elapsed". Only the presence and format of the lines are asserted, never a duration: how long
the run takes is the machine's business.

Usage: progress_tty_test.py UAVPLAN PLAN_ARGS...
"""
import os
import pty
import re
import select
import subprocess
import sys

# Elapsed and left as apps/cli_options.cpp's duration() writes them: "7s" or "1m05s".
DURATION = r"(?:\d+m\d{2}s|\d+s)"
LINE = re.compile(r"\[\s*(\d{1,3})%\] (.+?) \((" + DURATION + r") elapsed(?:, ~(" + DURATION +
                  r") left)?\)")


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run_on_terminal(cmd, timeout_s=900):
    """Runs cmd with stdin, stdout and stderr on a fresh pseudo-terminal; returns its exit code
    and everything it wrote."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, stdin=slave, stdout=slave, stderr=slave, close_fds=True)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], timeout_s)
        if not ready:
            proc.kill()
            fail("no output for %d s from %s" % (timeout_s, " ".join(cmd)))
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed its side
            break
        if not data:
            break
        chunks.append(data)
    rc = proc.wait()
    os.close(master)
    return rc, b"".join(chunks).decode("utf-8", errors="replace")


def main():
    if len(sys.argv) < 3:
        fail(__doc__)
    cmd = sys.argv[1:]
    rc, text = run_on_terminal(cmd)
    if rc != 0:
        fail("%s exited %d on a terminal: %s" % (" ".join(cmd), rc, text[-2000:]))
    # Each rewrite of the line starts with "\r\033[K".
    pieces = [p for p in re.split(r"\r\x1b\[K", text.replace("\r\n", "\n")) if p.strip()]
    progress = [m for m in (LINE.match(p) for p in pieces) if m]
    with_left = [m for m in progress if m.group(4)]
    print("%d progress lines on the terminal, %d with time left; e.g. %r"
          % (len(progress), len(with_left), with_left[-1].group(0) if with_left else None))
    if not progress:
        fail("no progress line on the terminal; output was %r" % text[-2000:])
    if not with_left:
        fail("no progress line shows the time left: %r" % [m.group(0) for m in progress][-5:])
    for m in progress:
        pct = int(m.group(1))
        if not 0 <= pct <= 100:
            fail("percentage %d in %r" % (pct, m.group(0)))
    if "\r\x1b[K" not in text:
        fail("the progress line is not rewritten in place (no carriage return + erase)")
    # The table is printed after the line is erased: it must not share a line with progress.
    if "\n" not in text.split("\r\x1b[K")[-1]:
        fail("the plan's own output did not follow the erased progress line")

    quiet = subprocess.run(cmd, capture_output=True, timeout=900)
    if quiet.returncode != 0:
        fail("%s exited %d off a terminal" % (" ".join(cmd), quiet.returncode))
    both = quiet.stdout + quiet.stderr
    for marker, what in ((b"\r", "carriage return"), (b"\x1b[", "escape sequence"),
                         (b"elapsed", "'elapsed'"), (b" left)", "'left'")):
        if marker in both:
            fail("off a terminal the output holds a %s: %r" % (what, both[-500:]))
    print("off a terminal: no progress (%d bytes of output)" % len(both))
    print("PASS")


if __name__ == "__main__":
    main()
