"""``synverify simulate``: the closed loops of §IV-C from the design's reference starts (or
``--x0``), or, for a design without reference runs, each controller's hybrid closed loop; a
table on stdout, arcs and figures with ``--out``, a summary with ``--json``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import OptionError, OutputError, shown
from ..progress import reporter
from .common import check_output, matching_certificate, require_sections, write_text
from .options import MAX_JUMPS, MAX_VALUE, add_source, ascii_number, choice, flow_time, integer, path_text

SIMULATED = ("hybrid", "smooth", "nonhybrid", "backstepping", "all")


def add_parser(commands, common):
    from ..cache import NoCache  # light: stdlib only

    simulate = commands.add_parser("simulate", help="simulate the closed loops (§IV-C)",
                                   description="Simulate the closed loops of §IV-C (Hybrid, "
                                   "Smooth-Hybrid, Non-Hybrid) and Backstepping.", **common)
    add_source(simulate)
    simulate.add_argument("--controller", type=choice(SIMULATED), default="all", metavar="NAME",
                          help="hybrid, smooth (needs [smooth]), nonhybrid, backstepping (needs "
                               "[backstepping]) or all (default: every controller the file defines)")
    simulate.add_argument("--x0", action="append", metavar="X,Y", type=_position_text,
                          help="initial state (repeatable), in 𝒳: navigation X,Y (default: the "
                               "paper's stated start (12, 0) and the start its Fig. 4a shows); "
                               "another design its x (θ = 0) or x and θ (default: starts the "
                               "design chooses)")
    simulate.add_argument("--T", type=flow_time, default=200.0,
                          help="flow time limit in seconds, in (0, 1e12] (default 200)")
    simulate.add_argument("--J", type=integer("J", 0, MAX_JUMPS, "an integer in [0, 1e9]"),
                          default=1000, help="jump limit (default 1000)")
    simulate.add_argument("--out", metavar="DIR", type=path_text,
                          help="write arcs (CSV, JSON) and PNG figures here (checked writable first)")
    simulate.add_argument("--json", metavar="PATH", type=path_text,
                          help="write a summary of every run here (checked writable first)")
    simulate.add_argument("--certificate", metavar="CERT.json", type=path_text,
                          help="a certificate of this design (verify --json): mark each start inside "
                               "or outside its certified start region {V < c*}")
    simulate.add_argument("--log-time", action="store_true",
                          help="logarithmic time axis (beyond a linear part around 0) in the --out figures")
    simulate.add_argument("--no-cache", action=NoCache)


def _position_text(text):
    parts = text.split(",") if isinstance(text, str) else []
    values = [ascii_number(part.strip(" \t")) for part in parts]
    if not values or None in values or max(map(abs, values)) > MAX_VALUE:
        raise argparse.ArgumentTypeError("must be finite numbers X,Y[,…] of at most 1e12 in "
                                         f"magnitude, ASCII digits (got {shown(text)})")
    return text, tuple(values)


def _positions(values, references):
    if not values:
        return list(references.values())
    return [point for _, point in values]


def _free_starts(kind, design, controllers, values, starts):
    """The starts to run, each in the free space as the runs will judge it (``in_domain`` of
    every controller's closed loop). A given --x0 outside it is a user error (the design's
    :meth:`~synverify.design.Design.start_rule`); a default start outside it (a large obstacle
    can cover (12, 0)) is left out with a note (``start_left_out``), and an error asks for --x0
    only when no default start is left. ``kind``: the class whose hooks serve ``design``."""
    import numpy as np

    from ..simulation.closed_loop import initial_state

    def free(p0):
        for controller in controllers:
            q = design.hybrid if controller == "nonhybrid" else design.quadruple(controller)
            if not bool(q.compiled().in_domain(initial_state(q, np.asarray(p0, dtype=float))[None])[0]):
                return False
        return True

    rule = kind.start_rule(design)
    if values:
        for text, p0 in values:
            if not free(p0):
                raise OptionError("--x0", rule, text)
        return starts, []
    kept = [p0 for p0 in starts if free(p0)]
    if not kept:
        raise OptionError("--x0", "missing: no default start lies in the free space of this design "
                          f"(starts {rule}); give one or more --x0", [list(p) for p in starts])
    notes = [kind.start_left_out(design, p0) for p0 in starts if p0 not in kept]
    return kept, notes


def _certified_region(design, path):
    """``mark(controller, z₀) -> text``: whether z₀ lies in the certified start region of the
    certificate at ``path`` (T proved on all of ∂𝒳, or V(z₀) below the proved lower bound of
    c*); without a certificate, every mark is empty."""
    if path is None:
        return lambda controller, z0: ""
    from ..certificate import load_certificate

    data = load_certificate(path)
    matching_certificate(design, data, path)

    def mark(controller, z0):
        T = data["quadruples"].get(controller, {}).get("conditions", {}).get("T")
        if T is None:
            return "not in the certificate"
        if T["status"] == "proved" and T.get("claim") != "region":
            return "yes (T holds on all of ∂𝒳)"
        level = T.get("certified_level") or {}
        lower = level.get("level_lower") if level.get("status") == "proved" else None
        if lower is None:
            return "no certified level"
        V0 = float(design.quadruple(controller).compiled().V(z0[None])[0])
        return (f"yes (V₀ = {V0:.6g} < c* ≥ {lower:.10g})" if V0 < lower
                else f"no (V₀ = {V0:.6g} ≥ the certified {lower:.10g})")

    return mark


def run(args) -> int:
    if args.out is not None:  # first: cheaper than building the design, and never after the runs
        check_output("--out", args.out, directory=True)
    if args.json is not None:
        check_output("--json", args.json, directory=False, source=args.file)
    from ..registry import hooks, simulation_design

    design = simulation_design(args.preset, args.file, args.controller)
    kind = hooks(design)  # a frozen copy's hooks are its registered class's
    labels = kind.run_labels(design)  # the design's own reference runs (none: its closed loops)
    if args.controller == "all":
        controllers = tuple(c for c in ("hybrid", "smooth", "nonhybrid", "backstepping")
                            if c in design.controllers or (c == "nonhybrid" and c in labels))
    else:
        controllers = (args.controller,)
        if args.controller == "nonhybrid" and "nonhybrid" not in labels:
            raise OptionError("--controller", "nonhybrid is the paper's comparison controller of the "
                              "navigation instance; choose hybrid, smooth or backstepping", "nonhybrid")
        require_sections(design, controllers, args.controller)
    if not labels:
        return _simulate_design(design, controllers, args)
    references = kind.reference_starts(design)
    example = next(iter(references.values()), None)
    for text, point in args.x0 or ():
        if example is not None and len(point) != len(example):
            raise OptionError("--x0", f"must be {len(example)} numbers, a start as the design's reference "
                              f"runs take it (e.g. {','.join(f'{v:g}' for v in example)})", text)
    starts = _positions(args.x0, references)
    starts, start_notes = _free_starts(kind, design, controllers, args.x0, starts)
    certified = _certified_region(design, args.certificate)
    progress = reporter()
    runs = []
    try:
        for p0 in starts:
            for controller in controllers:
                progress(f"{controller} from {p0}")
                runs.append(kind.run(design, controller, p0, args.T, args.J))
    finally:
        progress.close()
    marks = {id(run): certified(run.controller, run.solution.arc.x[0]) for run in runs}
    print(f"{'controller':<15}{'start':<16}{'jumps':>6}{'‖p−p_d‖ end':>13}{'θ end':>11}"
          f"{'min d_o':>10}  outcome" + ("; start certified collision-free?" if args.certificate else ""))
    for run in runs:
        print(f"{labels[run.controller]:<15}{str(run.p0):<16}{run.solution.arc.jump_count:>6}"
              f"{run.final_distance:>13.3g}{run.final_theta:>11.3g}{run.min_clearance:>10.4g}  "
              f"{run.outcome} ({run.solution.termination_cause.name})"
              + (f"; {marks[id(run)]}" if args.certificate else ""))
    notes = start_notes + kind.run_notes(design, runs)
    for note in notes:
        print("note: " + note)
    if args.out is not None:
        _write_runs(design, runs, Path(args.out), args.log_time)
        print(f"arcs and figures written to {args.out}")
    if args.json is not None:
        from ..checks.result import jsonable

        path = Path(args.json)
        data = {"design": design.spec, "parameters": design.parameters, "T": args.T, "J": args.J,
                "runs": [{**run.summary(), **({"certified_start": marks[id(run)]} if args.certificate else {})}
                         for run in runs], "notes": notes}
        write_text("--json", path, json.dumps(jsonable(data), indent=2, ensure_ascii=False))
        print(f"summary written to {path}")
    return 0


def _simulate_design(design, controllers, args) -> int:
    """``simulate`` for a design without reference runs: each controller's hybrid closed loop from
    each start (the design's own starts unless --x0 gives x or (x, θ)), arcs and V(t) figures."""
    import numpy as np

    from ..simulation.closed_loop import simulate
    from ..simulation.export import write_arc_csv, write_arc_json

    base = design.hybrid
    if args.x0:
        starts = {}
        for text, point in args.x0:
            if len(point) not in (base.n, base.n + base.r):
                raise OptionError("--x0", f"must have {base.n} numbers (x; θ = 0) or {base.n + base.r} "
                                  f"(x, θ) for this design's coordinates {', '.join(map(str, base.coordinates))}",
                                  text)
            z = np.concatenate([point, np.zeros(base.n + base.r - len(point))])
            z = base.compiled().project(z[None])[0]
            if not base.compiled().in_domain(z[None])[0]:
                raise OptionError("--x0", "must lie in the design's 𝒳", text)
            starts[text] = z
    else:
        starts = design.confirmation_starts(base, 3, np.zeros((0, base.n + base.r)), 0)
    progress = reporter()
    runs = []
    try:
        for label, z in starts.items():
            for controller in controllers:
                q = design.quadruple(controller)
                progress(f"{controller} from {label}")
                runs.append((controller, label, q, simulate(q, q.lift_points(z[None])[0], args.T, args.J)))
    finally:
        progress.close()
    print(f"{'controller':<14}{'start':<28}{'jumps':>6}{'distance to 𝒜':>15}  termination")
    for controller, label, q, solution in runs:
        distance = float(q.compiled().distance_to_desired(solution.final_state[None])[0])
        print(f"{controller:<14}{label[:27]:<28}{solution.arc.jump_count:>6}{distance:>15.3g}  "
              f"{solution.termination_cause.name}")
    if args.out is not None:
        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
            for k, (controller, label, q, solution) in enumerate(runs):
                names = [str(c) for c in q.coordinates]
                write_arc_csv(solution, names, out / f"{controller}_{k}.csv")
                write_arc_json(solution, names, out / f"{controller}_{k}.json", extra={"start": label})
            from ..report.figures import plot_lyapunov

            plot_lyapunov([(f"{c} from {label}", c, sol) for c, label, _, sol in runs],
                          {c: design.quadruple(c).compiled().V for c in controllers}, out / "lyapunov.png",
                          log_time=args.log_time)
        except OSError as exc:
            raise OutputError("--out", f"cannot write here: {exc.strerror or exc}", str(out)) from None
        print(f"arcs and figures written to {args.out}")
    if args.json is not None:
        from ..checks.result import jsonable

        data = {"design": design.spec, "parameters": design.parameters, "T": args.T, "J": args.J,
                "runs": [{"controller": c, "start": label, "jumps": sol.arc.jump_count,
                          "termination_cause": sol.termination_cause.name,
                          "final_state": dict(zip(map(str, q.coordinates), map(float, sol.final_state)))}
                         for c, label, q, sol in runs]}
        write_text("--json", Path(args.json), json.dumps(jsonable(data), indent=2, ensure_ascii=False))
        print(f"summary written to {args.json}")
    return 0


def _write_runs(design, runs, out, log_time=False):
    from ..registry import hooks
    from ..report.figures import plot_hybrid_arc, plot_lyapunov
    from ..simulation.export import write_arc_csv, write_arc_json

    try:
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
                plot_hybrid_arc(run.solution, len(run.coordinates) - 1, "θ", out / f"hyeq_theta_{stem}.png",
                                unit="rad", log_time=log_time)
        hooks(design).run_figures(design, figure_runs, out, log_time)
        simulated = {run.controller for run in runs}
        V = {name: design.quadruple(name).compiled().V for name in ("hybrid", "smooth", "backstepping")
             if name in simulated}
        if "nonhybrid" in simulated:
            V["nonhybrid"] = design.hybrid.compiled().V
        plot_lyapunov(figure_runs, V, out / "lyapunov.png", log_time=log_time)
    except OSError as exc:  # checked writable before the runs; the disk can still fill up
        raise OutputError("--out", f"cannot write here: {exc.strerror or exc}", str(out)) from None

