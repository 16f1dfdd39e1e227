"""Benchmark of start-up (numbers printed, nothing asserted): whole-process wall and CPU time
of ``synverify --version`` and ``--help`` (target ≤ 0.3 s) and of importing what ``verify``
needs (target ≤ 1 s), median of fresh processes.

Run: ``python benchmarks/bench_startup.py [--repeats 7]``.
"""

import argparse
import resource
import statistics
import subprocess
import sys
import time

COMMANDS = {
    "synverify --version": ["-m", "synverify.cli", "--version"],
    "synverify --help": ["-m", "synverify.cli", "--help"],
    "import synverify.verify": ["-c", "import synverify.verify"],
    "python itself": ["-c", "pass"],
}
TARGETS = {"synverify --version": 0.3, "synverify --help": 0.3, "import synverify.verify": 1.0}


def timed(argv):
    """(wall, CPU) seconds of one fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, *argv], check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    repeats = parser.parse_args().repeats
    print(f"start-up, median of {repeats} fresh processes (wall / CPU seconds)")
    for name, argv in COMMANDS.items():
        timed(argv)  # bytecode compiled, files in the page cache
        walls, cpus = zip(*(timed(argv) for _ in range(repeats)))
        wall, cpu = statistics.median(walls), statistics.median(cpus)
        target = TARGETS.get(name)
        against = f"  target ≤ {target} s: {wall / target:.2f}× of it" if target else ""
        print(f"  {name:26s} {wall:6.3f} / {cpu:6.3f}{against}")


if __name__ == "__main__":
    main()
