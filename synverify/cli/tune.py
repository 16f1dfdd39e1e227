"""``synverify tune`` (docs/tuning.md): its options and the checks before the run; the run
itself is :func:`synverify.tune.command.run`."""

from __future__ import annotations

from ..progress import reporter
from .common import check_output, load
from .options import SEED, add_source, choice, integer, path_text


def add_parser(commands, common):
    from ..search.budget import BUDGETS as efforts  # light: dataclasses only

    tune = commands.add_parser(
        "tune", help="choose γ_θ, Θ (δ, k_θ, γ_s, δ_s) for the largest certified gap",
        description="Search the design's parameters for the largest synergy gap (or margin), "
        "show the trade-offs (Pareto fronts gap vs settling time and gap vs c_κ, sensitivities, "
        "a heat map over Θ), write the recommended parameter file and verify it as verify does. "
        "Exit code: the verification's; 2 for bad input or constraints no design meets.", **common)
    add_source(tune)
    tune.add_argument("--vary", default="gamma_theta,theta_set", metavar="LIST",
                      help="parameters to vary, e.g. gamma_theta,theta_set,delta,k_theta,gamma_s,delta_s "
                           "(any numeric key of the design; default gamma_theta,theta_set)")
    tune.add_argument("--bound", action="append", metavar="NAME=LO:HI",
                      help="bounds of a varied parameter (repeatable; theta_set: each element's); "
                           "default: the theory's standing assumptions, else a decade around the value")
    tune.add_argument("--theta-size", type=lambda t: tuple(integer("size", 1, 6, "sizes 1–6")(p)
                                                          for p in t.split(",")),
                      default=None, metavar="LIST", help="sizes |Θ| to search (default 1,2,3)")
    tune.add_argument("--objective", type=choice(("gap", "margin")), default="gap", metavar="NAME",
                      help="gap (δ_{V,Θ}, default) or margin (gap − δ)")
    tune.add_argument("--constraint", action="append", metavar="EXPR",
                      help="e.g. settling_time<=60, path_length<=30, c_kappa<=5, gap>=1 (repeatable)")
    tune.add_argument("--paper-bounds", action="store_true",
                      help="keep the paper's sufficient conditions (Lemma 3, Prop. 3/4) as constraints")
    tune.add_argument("--controller", type=choice(("hybrid", "smooth", "both")), default="hybrid",
                      metavar="NAME", help="controllers tuned and verified: hybrid (default), smooth, both")
    tune.add_argument("--out", metavar="DIR", type=path_text, required=True,
                      help="directory of the fronts, tables, recommended.toml and its certificate")
    tune.add_argument("--budget", type=choice(tuple(efforts)), default="quick", metavar="NAME",
                      help="effort of the verification (and of the Ψ search): " + ", ".join(efforts)
                           + " (default quick)")
    tune.add_argument("--seed", type=SEED, default=0, help="seed of the searches (default 0)")
    tune.add_argument("--scheduler", metavar="ADDRESS", default=None,
                      help="Dask scheduler address (default: a local cluster of processes; "
                           "'inprocess': no Dask)")
    tune.add_argument("--workers", type=integer("workers", 1, 64, "an integer in [1, 64]"), default=None,
                      help="workers of the local cluster (default: min(4, CPUs))")
    tune.add_argument("--front-points", type=integer("front-points", 2, 50, "an integer in [2, 50]"),
                      default=6, help="designs per trade-off family (default 6)")
    tune.add_argument("--sweep-points", type=integer("sweep-points", 0, 400, "an integer in [0, 400]"),
                      default=24, help="heat map resolution per axis (default 24; 0: no heat map)")


def run(args) -> int:
    check_output("--out", args.out, directory=True)  # first, and never after the run
    design = load(args)
    from ..tune.command import run as tune

    progress = reporter()
    try:
        return tune(design, args, progress)
    finally:
        progress.close()
