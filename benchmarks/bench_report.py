"""Benchmark of ``synverify report`` (numbers printed, nothing asserted).

1. The README's command, ``synverify report --preset paper --budget quick``: the verification's
   time beside the report's and their ratio (target: the report adds ≤ 20 %), with the report's
   own split (simulation, figures, pages).
2. The same in one process, in CPU seconds (what a busy machine does not inflate): the
   verification's, and the report's in this process and in its forked child (see
   ``catalog.Background``); on an idle machine the report's wall time is about the larger of
   the two.
3. Each figure of the registry: drawing, SVG and PNG, from the certificate just written.

Run: ``python benchmarks/bench_report.py [--repeat N] [--baseline DIR]``; with ``--baseline`` the
command also runs, alternately, on the synverify package found in DIR (e.g. an earlier commit
unpacked with ``git archive COMMIT synverify | tar -x -C DIR``), under the same machine load.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TIMES = re.compile(r"time: verification ([0-9.]+) s \(verified\), report ([0-9.]+) s .*?simulation ([0-9.]+) s, "
                   r"figures ([0-9.]+) s, pages ([0-9.]+) s")


def cli_ratio(out, code=None):
    env = dict(os.environ, PYTHONPATH=str(code)) if code else None
    run = subprocess.run([sys.executable, "-m", "synverify.cli", "report", "--preset", "paper", "--budget",
                          "quick", "--out", str(out)], capture_output=True, text=True, check=False, env=env,
                         cwd=code)
    match = TIMES.search(run.stdout)
    if match is None:
        raise SystemExit(f"no timing line in the output:\n{run.stdout}\n{run.stderr}")
    return tuple(map(float, match.groups()))


def cpu_seconds():
    """(verification, report in this process, report in the forked child) in CPU seconds."""
    import resource

    from synverify.registry import preset_design
    from synverify.report.page import write_report
    from synverify.search.budget import budget
    from synverify.verify import certify

    design = preset_design("paper")
    start = time.process_time()
    data = certify(design, ("hybrid", "smooth"), budget("quick"), 0).to_json()
    verify = time.process_time() - start
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.process_time()
    with tempfile.TemporaryDirectory() as directory:
        write_report(design, data, directory)
    report = time.process_time() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    child = after.ru_utime + after.ru_stime - children.ru_utime - children.ru_stime
    return verify, report, child


def figure_times(certificate):
    import matplotlib

    from synverify.registry import preset_design
    from synverify.report import catalog
    from synverify.report.figures import FONTS, _save
    from synverify.report.runs import reference_starts, simulate_runs

    design = preset_design("paper")
    data = json.loads(Path(certificate).read_text("utf-8"))
    starts = reference_starts(design, data)
    context = catalog.ReportContext(design, data, simulate_runs(design, data, starts), None, starts)
    rows = []
    with tempfile.TemporaryDirectory() as directory, matplotlib.rc_context(FONTS):
        for spec in catalog.FIGURES:
            start = time.perf_counter()
            figure = spec.draw(context)
            if figure is None:
                continue
            drawn = time.perf_counter()
            _save(figure, (Path(directory) / "f.svg", "svg"))
            svg = time.perf_counter()
            _save(figure, (Path(directory) / "f.png", "png"))
            rows.append((spec.stem, drawn - start, svg - drawn, time.perf_counter() - svg))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", metavar="DIR", help="also time the synverify package in DIR")
    args = parser.parse_args()
    codes = {"this checkout": None} | ({"baseline": Path(args.baseline).resolve()} if args.baseline else {})
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "paper"
        results = {name: [] for name in codes}
        for _ in range(args.repeat):
            for name, code in codes.items():
                results[name].append(cli_ratio(out if code is None else Path(directory) / "base", code))
        print("synverify report --preset paper --budget quick")
        print(f"{'':<14}{'verify s':>9} {'report s':>9} {'ratio':>7} {'simulation':>11} {'figures':>8} {'pages':>6}")
        for name, rows in results.items():
            for verify, report, simulation, figures, pages in rows:
                print(f"{name:<14}{verify:9.2f} {report:9.2f} {report / verify:7.1%} {simulation:11.2f} "
                      f"{figures:8.2f} {pages:6.2f}")
            best = min(rows, key=lambda r: r[1] / r[0])
            print(f"{name}: best ratio {best[1] / best[0]:.1%} (target ≤ 20 %)")
        print()
        verify, report, child = cpu_seconds()
        print(f"CPU seconds: verification {verify:.2f}, report {report:.2f} here + {child:.2f} in the child "
              f"(total {(report + child) / verify:.1%} of the verification; the larger part "
              f"{max(report, child) / verify:.1%})\n")
        print(f"{'figure':<15}{'draw s':>8}{'svg s':>8}{'png s':>8}")
        for stem, draw, svg, png in figure_times(out / "certificate.json"):
            print(f"{stem:<15}{draw:8.3f}{svg:8.3f}{png:8.3f}")


if __name__ == "__main__":
    main()
