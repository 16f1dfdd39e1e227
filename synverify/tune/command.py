"""``synverify tune`` from parsed options: tune, write DIR, verify the recommended file with
the code path of ``synverify verify`` (registry.load_design, verify.certify), report.

Exit code: the recommended file's verification (0 all passed or proved, 1 falsified, 3
inconclusive); 2 for bad input and for a tuning problem no design meets — then one stderr line
names the constraint that makes it so, and DIR holds the report of what was tried.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

from ..errors import OutputError

__all__ = ["run"]

TUNED = {"hybrid": ("hybrid",), "smooth": ("smooth",), "both": ("hybrid", "smooth")}


def _progress(status):
    started = {}

    def report(done, total, what):
        from .sweep import bar

        if done == 0 or what not in started:  # a stage (re)starts: its ETA counts from now
            started[what] = time.perf_counter()
        status(f"tune: {what} {bar(done, total, started[what])}")
    return report


def run(design, args, status) -> int:
    """Tune ``design`` as ``args`` say; ``status(text)`` is the command line's progress line."""
    from ..search.budget import budget
    from .driver import tune
    from .output import summary_lines, toml_text, write_outputs
    from .space import parse_constraint, search_space
    from ..cli.common import scheduled
    from ..cluster import LOCAL

    constraints = [parse_constraint(text) for text in args.constraint or ()]
    space = search_space(design, args.vary, args.bound or (), args.theta_size)
    controllers = TUNED[args.controller]
    effort = budget(args.budget)
    out = Path(args.out)
    with scheduled(args, default=LOCAL) as runner:   # reached before any work
        result = tune(design, space, args.objective, constraints, controllers=controllers,
                      paper_bounds=args.paper_bounds, budget=effort, seed=args.seed, runner=runner,
                      front_points=args.front_points, sweep_points=args.sweep_points,
                      progress=_progress(status))
        where = runner.description
        table = None
        if result.status == "optimal":   # verified with its interval engine on the same runner
            path = _written(out, "recommended.toml", toml_text(
                result.parameters, "Recommended by synverify tune; verified below (tune.md, certificate.json)."))
            certificate, table = _verify(path, controllers, dataclasses.replace(effort, horizon=result.horizon),
                                         args.seed, status)
            result.record(certificate)
            _written(out, "certificate.json", json.dumps(result.verification.to_json(), indent=2, ensure_ascii=False))
    try:
        write_outputs(result, out, table)
    except OSError as exc:
        raise OutputError("--out", f"cannot write here: {exc.strerror or exc}", str(out)) from None
    status.clear()  # the last progress line ends before the summary begins
    for line in summary_lines(result):
        print(line)
    print(f"  sweeps and simulations: {where}; time {result.timings.get('total', 0.0):.1f} s")
    if result.status != "optimal":
        option = ("--constraint" if result.culprit in {str(c) for c in constraints} else
                  "--paper-bounds" if result.culprit and "--paper-bounds" in result.culprit else
                  "--controller" if result.culprit and result.culprit.startswith("Prop. 1") else "--vary")
        print(f"synverify: error: {option}: {result.message}; the report is in {out}/", file=sys.stderr)
        return 2
    print(table)
    verdict = {0: "every condition passed or proved", 1: "some condition is FALSIFIED",
               3: "no condition falsified, some inconclusive"}[result.verification.exit_code]
    print(f"\nrecommended file {out / 'recommended.toml'} verified ({args.budget} budget, confirming arcs "
          f"of {result.horizon:g} s, seed {args.seed}): "
          f"{verdict} (exit {result.verification.exit_code}); report in {out}/tune.md")
    return result.exit_code


def _written(out, name, text):
    """out/name holding ``text`` (the directory made if need be); OutputError when it cannot be."""
    path = out / name
    try:
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise OutputError("--out", f"cannot write here: {exc.strerror or exc}", str(out)) from None
    return path


def _verify(path, controllers, effort, seed, status):
    """The recommended file through ``synverify verify``'s own steps."""
    from ..registry import load_design
    from ..report.table import render_table
    from ..verify import certify

    certificate = certify(load_design(path), controllers, effort, seed, status)
    return certificate, render_table(certificate)
