"""Command line: ``synverify verify`` and ``synverify simulate``.

Exit codes: 0 every condition passed or proved, 1 some condition falsified, 3 none falsified
but some inconclusive, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from . import __version__
from .errors import SynverifyError

__all__ = ["main"]

CONTROLLERS = {"hybrid": ("hybrid",), "smooth": ("smooth",), "backstepping": ("backstepping",),
               "both": ("hybrid", "smooth"), "all": ("hybrid", "smooth", "backstepping")}


class Progress:
    """One status line on a terminal (stderr), shown once a run has taken more than ~2 s."""

    def __init__(self, stream=sys.stderr, after=2.0):
        self.stream, self.after, self.start = stream, after, time.perf_counter()
        self.live = stream.isatty()
        self.shown = False

    def __call__(self, text):
        elapsed = time.perf_counter() - self.start
        if self.live and elapsed >= self.after:
            self.stream.write(f"\r\033[K[{elapsed:5.1f} s] checking {text} …")
            self.stream.flush()
            self.shown = True

    def close(self):
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()


def _parser():
    parser = argparse.ArgumentParser(prog="synverify", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"synverify {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    verify = commands.add_parser("verify", help="certify or falsify a design's conditions")
    source = verify.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", help="parameter file (TOML, format of DESIGN.md)")
    source.add_argument("--preset", help="built-in parameter set: paper or fig2")
    verify.add_argument("--json", metavar="PATH", help="write the JSON certificate here")
    verify.add_argument("--seed", type=int, default=0, help="seed of every search (default 0)")
    verify.add_argument("--budget", choices=("quick", "standard", "thorough"), default="standard")
    verify.add_argument("--controller", choices=tuple(CONTROLLERS), default="both",
                        help="which quadruples to verify (default both = hybrid and smooth)")
    verify.add_argument("--no-simulate", action="store_true",
                        help="skip the confirming simulations")
    simulate = commands.add_parser("simulate", help="simulate the closed loops (§IV-C)")
    source = simulate.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", help="parameter file (TOML)")
    source.add_argument("--preset", help="built-in parameter set: paper or fig2")
    simulate.add_argument("--controller", default="all",
                          choices=("hybrid", "smooth", "nonhybrid", "backstepping", "all"))
    simulate.add_argument("--x0", action="append", metavar="X,Y",
                          help="initial position (repeatable); default: the paper's stated start "
                               "(12, 0) and the start its Fig. 4a shows")
    simulate.add_argument("--T", type=float, default=200.0, help="flow time limit (default 200 s)")
    simulate.add_argument("--J", type=int, default=1000, help="jump limit (default 1000)")
    simulate.add_argument("--out", metavar="DIR", help="write arcs (CSV, JSON) and PNG figures here")
    simulate.add_argument("--json", metavar="PATH", help="write a summary of every run here")
    return parser


def _load(args):
    from .navigation.params import load_parameters, preset

    return preset(args.preset) if args.preset else load_parameters(args.file)


def _verify(args) -> int:
    from .navigation.certify import certify_design
    from .navigation.model import build_design
    from .search.budget import budget

    params = _load(args)
    progress = Progress()
    try:
        design = build_design(params)
        certificate = certify_design(design, CONTROLLERS[args.controller], budget(args.budget),
                                     args.seed, progress, simulate=not args.no_simulate)
    finally:
        progress.close()
    from .report.table import render_table

    print(render_table(certificate))
    verdict = {0: "every condition passed or proved", 1: "some condition is FALSIFIED",
               3: "no condition falsified, some inconclusive"}[certificate.exit_code]
    print(f"\nresult: {verdict} (exit {certificate.exit_code}); budget {args.budget}, seed {args.seed}, "
          f"{certificate.timings['total']:.1f} s")
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(certificate.to_json(), indent=2, ensure_ascii=False), encoding="utf-8")
        print(f"certificate written to {path}")
    return certificate.exit_code


def _positions(values, params):
    from .errors import ParameterError
    from .navigation.scenarios import reference_starts

    if not values:
        return list(reference_starts(params).values())
    out = []
    for text in values:
        parts = text.split(",")
        try:
            point = tuple(float(v) for v in parts)
        except ValueError:
            point = ()
        if len(point) != 2 or not all(map(math.isfinite, point)):
            raise ParameterError("--x0", "must be two finite numbers X,Y", text)
        out.append(point)
    return out


def _simulate(args) -> int:
    from .navigation.model import build_design
    from .navigation.runs import LABELS, run_controller

    params = _load(args)
    if args.T <= 0 or not math.isfinite(args.T):
        raise ValueError(f"--T: must be a finite number > 0 (got {args.T})")
    if args.J < 0:
        raise ValueError(f"--J: must be ≥ 0 (got {args.J})")
    starts = _positions(args.x0, params)
    controllers = (("hybrid", "smooth", "nonhybrid") + (("backstepping",) if params.has_backstepping else ())
                   if args.controller == "all" else (args.controller,))
    design = build_design(params, proofs=False)
    progress = Progress()
    runs = []
    try:
        for p0 in starts:
            for controller in controllers:
                progress(f"{controller} from {p0}")
                runs.append(run_controller(design, controller, p0, args.T, args.J))
    finally:
        progress.close()
    print(f"{'controller':<15}{'start':<16}{'jumps':>6}{'‖p−p_d‖ end':>13}{'θ end':>11}"
          f"{'min d_o':>10}  outcome")
    for run in runs:
        print(f"{LABELS[run.controller]:<15}{str(run.p0):<16}{run.solution.arc.jump_count:>6}"
              f"{run.final_distance:>13.3g}{run.final_theta:>11.3g}{run.min_clearance:>10.4g}  "
              f"{run.outcome} ({run.solution.termination_cause.name})")
    for note in _reproduction_notes(runs):
        print("note: " + note)
    if args.out:
        _write_runs(design, runs, Path(args.out))
        print(f"arcs and figures written to {args.out}")
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        from .checks.result import jsonable

        data = {"parameters": params.to_toml_dict(), "T": args.T, "J": args.J,
                "runs": [run.summary() for run in runs], "notes": _reproduction_notes(runs)}
        path.write_text(json.dumps(jsonable(data), indent=2, ensure_ascii=False), encoding="utf-8")
        print(f"summary written to {path}")
    return 0


def _reproduction_notes(runs):
    """Where the paper's §IV-C text and the formulas disagree, say so."""
    notes = []
    for run in runs:
        if run.controller == "nonhybrid" and run.p0 == (12.0, 0.0) and run.outcome == "converged to p_d":
            notes.append("the paper says Non-Hybrid from p(0) = (12, 0) ends at the undesired equilibrium; "
                         "with its data the gradient flow from (12, 0) reaches p_d (the straight path misses "
                         "the obstacle). The stall it shows needs a start behind the obstacle, e.g. (0, 12).")
    return notes


def _write_runs(design, runs, out):
    from .report.figures import plot_distance_and_theta, plot_hybrid_arc, plot_lyapunov, plot_paths
    from .simulation.export import write_arc_csv, write_arc_json

    out.mkdir(parents=True, exist_ok=True)
    figure_runs = []
    for run in runs:
        stem = f"{run.controller}_{run.p0[0]:g}_{run.p0[1]:g}"
        write_arc_csv(run.solution, run.coordinates, out / f"{stem}.csv")
        extra = {k: v for k, v in run.summary().items()
                 if k not in ("jump_times", "message", "termination_cause")}
        write_arc_json(run.solution, run.coordinates, out / f"{stem}.json", extra=extra)
        figure_runs.append((f"{run.controller} from {run.p0}", run.controller, run.solution))
        if run.solution.arc.jump_count:
            plot_hybrid_arc(run.solution, len(run.coordinates) - 1, "θ", out / f"hyeq_theta_{stem}.png")
    plot_paths(design.params, figure_runs, out / "paths.png")
    plot_distance_and_theta(design.params, figure_runs, out / "distance_theta.png")
    V = {name: design.quadruple(name).compiled().V for name in ("hybrid", "smooth", "backstepping")
         if design.quadruple(name) is not None}
    V["nonhybrid"] = design.hybrid.compiled().V
    plot_lyapunov(figure_runs, V, out / "lyapunov.png")


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "verify":
            return _verify(args)
        if args.command == "simulate":
            return _simulate(args)
    except SynverifyError as exc:
        print(f"synverify: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # bad option values that are not parameter errors (e.g. controller)
        print(f"synverify: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
