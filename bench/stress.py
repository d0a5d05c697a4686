"""Run a command while busy loops keep every core busy: ``python -m bench.stress [--hogs N] [--runs R] -- COMMAND...``.

The hogs are plain Python loops at normal priority, one per core by default, as a second user of the
machine would be. The command runs ``--runs`` times in a row (stopping at the first failure); each run's
wall time is printed, and the exit status is the command's. The hogs stop when the runs end, when this
process dies, or after ``MAX_HOG_S`` at the latest, whichever comes first.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import subprocess
import sys
import time

MAX_HOG_S = 4 * 3600.0  # a hog never outlives a few suite runs, even if this process is killed and cannot stop it
PARENT_CHECK_S = 1.0  # how often a hog looks whether the process that started it is still there


def _hog(parent: int) -> None:
    """Spin until the parent is gone or MAX_HOG_S has passed."""
    started = time.monotonic()
    next_check = started + PARENT_CHECK_S
    x = 0
    while True:
        x = (x * 1103515245 + 12345) & 0x7FFFFFFF
        now = time.monotonic()
        if now >= next_check:
            if os.getppid() != parent or now - started > MAX_HOG_S:
                return
            next_check = now + PARENT_CHECK_S


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.stress", description=__doc__.splitlines()[0])
    parser.add_argument("--hogs", type=int, default=os.cpu_count() or 2, help="busy loops to run (default: one per core)")
    parser.add_argument("--runs", type=int, default=1, help="how many times to run the command in a row")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="the command, after --")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the command to run after --")
    if args.hogs < 0 or args.runs < 1:
        parser.error("--hogs must be >= 0 and --runs >= 1")
    context = mp.get_context("fork")
    hogs = [context.Process(target=_hog, args=(os.getpid(),), daemon=True) for _ in range(args.hogs)]
    for hog in hogs:
        hog.start()
    status = 0
    try:
        for run in range(1, args.runs + 1):
            started = time.monotonic()
            status = subprocess.run(command, check=False).returncode
            seconds = time.monotonic() - started
            print(f"bench.stress: run {run}/{args.runs} with {args.hogs} hogs: exit {status} in {seconds:.1f} s", flush=True)
            if status != 0:
                break
    finally:
        for hog in hogs:
            hog.terminate()
        for hog in hogs:
            hog.join(timeout=5)
    return status


if __name__ == "__main__":
    sys.exit(main())
