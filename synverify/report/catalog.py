"""The figures of a report: what they are drawn from (:class:`ReportContext`), which there are
(:data:`FIGURES`, one :class:`FigureSpec` each) and how they are saved (:func:`render`).

To add a figure: (1) write ``figure_NAME(ctx) -> Figure | None`` (None when it does not apply
to the design) in a module of this package, (2) write its caption ``ctx -> str``, (3) append a
:class:`FigureSpec` to :data:`FIGURES`, with ``uses_runs=True`` if it reads ``ctx.runs`` (the
others may be drawn before the runs exist, beside their simulation: :func:`render_with_runs`). The page, the Markdown, the PDF
and the files in ``figures/`` follow the registry's order.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cached_property
from pathlib import Path
from typing import Callable

from . import boundary, hybrid_time, pavings, plots, region
from .figures import FONTS, _save

__all__ = ["ReportContext", "FigureSpec", "FIGURES", "Rendered", "render", "render_with_runs"]


@dataclasses.dataclass
class ReportContext:
    """What every figure is drawn from: the design, the certificate's JSON data, the runs
    (:class:`~synverify.report.runs.Run`: every controller from every reference start), the
    time axis asked for (``log_time``: True forces a logarithmic axis, None applies the
    automatic rule) and the starts ``{label: {controller: z₀}}`` (known before the runs are
    simulated; by default those of the runs)."""

    design: object
    data: dict
    runs: list
    log_time: bool | None = None
    starts: dict | None = None

    def __post_init__(self):
        self._planes, self._points = {}, {}
        if self.starts is None:
            self.starts = {}
            for run in self.runs:
                self.starts.setdefault(run.label, {})[run.controller] = run.solution.arc.x[0]

    @property
    def controllers(self) -> tuple:
        """The controllers the runs are of, in the design's order."""
        present = {name for by_controller in self.starts.values() for name in by_controller}
        return tuple(name for name in self.design.controllers if name in present)

    @cached_property
    def units(self) -> dict:
        """{coordinate: unit} the design states (:meth:`~synverify.design.Design.units`)."""
        return dict(self.design.units())

    @property
    def length_unit(self) -> str:
        """`` m`` where the instance states its positions' unit, else empty."""
        return f" {self.units['p1']}" if "p1" in self.units else ""

    @property
    def speed_unit(self) -> str:
        return f"{self.units['p1']}/{self.units['t']}" if {"p1", "t"} <= set(self.units) else ""

    @cached_property
    def verified(self) -> tuple:
        """The quadruples of the certificate, in its order."""
        return tuple(self.data["quadruples"])

    def quadruple(self, name):
        return self.design.quadruple(name)

    def plane(self, name) -> plots.Plane:
        """The plane of quadruple ``name`` (its base's, lifted, for a construction), computed once."""
        if name not in self._planes:
            self._planes[name] = plots.Plane(self.quadruple(name), self.units)
        return self._planes[name]

    def points(self, name) -> list:
        """The critical points of quadruple ``name`` in the certificate, with their types."""
        if name not in self._points:
            self._points[name] = plots.critical_points(self.quadruple(name),
                                                       self.data["quadruples"][name]["critical_set"])
        return self._points[name]


@dataclasses.dataclass(frozen=True)
class FigureSpec:
    """One figure of the report: its file stem, title, drawing function, caption, and whether
    it draws the runs (the others are drawn while the runs are simulated)."""

    stem: str
    title: str
    draw: Callable
    caption: Callable
    uses_runs: bool = False


def _plane_text(ctx, name="hybrid"):
    _, _, names, where = plots.plane_of(ctx.quadruple(name))
    return f"({', '.join(plots.coordinate(n) for n in names)})" + (f" (slice {where})" if where else "")


def _maps_caption(ctx):
    rows = [f"{name} over {_plane_text(ctx, name)}" for name in ctx.verified
            if name == "hybrid" or ctx.quadruple(name).base is not None]
    return ("Left: level sets of V with every critical point of Ψ found and its type (from V's Hessian); "
            "the red dashed level passes through the undesired critical point; a point off the drawn "
            "slice is a hollow circle at its projection. Right: μ_{V,Θ}(z) = "
            "V(z) − min_{θ̄∈Θ} V(x, θ̄), hatched red the jump set D = {μ ≥ δ} where the controller "
            "switches θ. One row per quadruple, each with its own δ; a constructed quadruple over its "
            f"base's plane lifted to where its 𝒜 and Ψ lie: {'; '.join(rows)}.")


def _thresholds(ctx):
    """'smooth: ρ* = 36.2133, exact; …' from the certificate's T of each construction."""
    out = []
    for name in ctx.verified:
        T = ctx.data["quadruples"][name]["conditions"].get("T", {})
        exact, found = T.get("holds_within_exact"), T.get("holds_within")
        if ctx.quadruple(name).base is not None and (exact, found) != (None, None):
            out.append(f"{name}: ρ* = {exact if exact is not None else found:.6g}"
                       + (", exact" if exact is not None else ", sampled"))
    return "; ".join(out)


def _boundary_caption(ctx):
    speed = f" in {ctx.speed_unit}" if ctx.speed_unit else ""
    thresholds = _thresholds(ctx)
    return (f"Along ∂𝒳, against the boundary angle φ: the normal speed ∇h·(f + gκ)/‖∇h‖{speed} of "
            "each verified quadruple (θ = 0 and each θ ∈ Θ; a constructed quadruple on its lift "
            "η = σ(x, θ), where x moves as under the nominal feedback, so its curve lies on the "
            "nominal one); red where it is negative (the velocity points out of 𝒳). Maps: for "
            "each construction, the smallest normal speed over all w of norm r, w the coordinates "
            "𝒳 leaves free (η; and u for backstepping): T holds below the black contour; the "
            "dashed line is the certificate's threshold ρ*" + (f" ({thresholds})." if thresholds else "."))


def _solver_text():
    from .runs import FIGURE_SOLVER

    exponent = round(math.log10(FIGURE_SOLVER["rtol"]))
    return (f"solved again for the figures by {FIGURE_SOLVER['method']} (rtol 10{str(exponent).translate(_SUPERSCRIPT)}; "
            "a run whose end, jumps or termination differ from the certificate's arc is solved as the "
            "confirmation solved it: DOP853, rtol 10⁻⁸)")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _controllers_text(ctx):
    unverified = [name for name in ctx.controllers if name not in ctx.verified]
    return ("" if not unverified else
            f" {' and '.join(unverified)} {'is' if len(unverified) == 1 else 'are'} defined by the design but "
            "not verified in this certificate: drawn for comparison.")


def _trajectories_caption(ctx):
    styles = {"hybrid": "solid and widest", "smooth": "solid, narrower, on top",
              "backstepping": "thin and dashed, on top of both"}
    drawn = ", ".join(f"{name} {styles[name]}" for name in ctx.controllers)
    construction = ("; a construction's path is drawn in the nominal coordinates "
                    f"({', '.join(plots.coordinate(n) for n in ctx.plane('hybrid').names)}) of its longer state"
                    if len(ctx.controllers) > 1 else "")
    return (f"Every controller of the design from each reference start of the certificate (one panel "
            f"per start with its own limits, numbered as in every figure and the table below): "
            f"{drawn}{construction}. "
            f"Runs {_solver_text()}; crosses mark jumps.{_controllers_text(ctx)}")


def _hybrid_time_caption(ctx):
    logarithmic, threshold = hybrid_time.log_time_wanted(hybrid_time.run_values(ctx), ctx.log_time)
    names = ", ".join(name.split(" (")[0] for name, _ in hybrid_time.quantities(ctx))
    unit = f" {ctx.units['t']}" if "t" in ctx.units else ""
    if not logarithmic:
        axis = "linear"
    elif ctx.log_time:
        axis = f"logarithmic beyond {threshold:g}{unit}, asked for with --log-time"
    else:
        axis = (f"logarithmic beyond {threshold:g}{unit}, chosen automatically: every run settles "
                f"within {hybrid_time.SETTLED:.0%} of its V decrease before {hybrid_time.EARLY:.0%} "
                "of the horizon")
    return (f"{names} along the same runs in the HyEQ convention, one block per start, every controller "
            f"in its color (backstepping dashed): against flow time t (time axis {axis}) and against the "
            "jump counter j; flows solid, jumps dashed from the pre-jump value (open) to the post-jump value "
            "(filled). Each "
            "controller's V is its own quadruple's: it does not increase in flows and drops by at least "
            f"that quadruple's δ at every jump.{_controllers_text(ctx)}")


def _pavings_caption(ctx):
    return ("The interval engine's boxes for each condition it paved: green proved, yellow undecided "
            "(the budget ran out), red refuted; the largest boxes of each kind as the check recorded "
            "them, projected onto the first two coordinates (boxes at other values of the remaining "
            "coordinates overlap).")


FIGURES = (
    FigureSpec("maps", "Level sets of V, μ_{V,Θ} and the jump set D", plots.figure_maps, _maps_caption),
    FigureSpec("boundary", "Along ∂𝒳: normal speed and where T holds", boundary.figure_boundary,
               _boundary_caption),
    FigureSpec("certified_region", "Certified start region {V < c*}", region.figure_certified_region,
               region.caption),
    FigureSpec("trajectories", "Trajectories", plots.figure_trajectories, _trajectories_caption,
               uses_runs=True),
    FigureSpec("hybrid_time", "Hybrid time: against t and j", hybrid_time.figure_hybrid_time,
               _hybrid_time_caption, uses_runs=True),
    FigureSpec("pavings", "Interval engine boxes", pavings.figure_pavings, _pavings_caption),
)
"""Every figure a report can have, in the page's order."""


@dataclasses.dataclass
class Rendered:
    """A figure drawn and saved: its spec, caption, SVG bytes and (for the PDF) the Figure."""

    spec: FigureSpec
    caption: str
    svg: bytes
    figure: object


def _saved(ctx, spec, directory, figure) -> Rendered:
    svg = Path(directory) / f"{spec.stem}.svg"
    if figure is not None:
        for path, fmt in ((svg, "svg"), (svg.with_suffix(".png"), "png")):
            _save(figure, (path, fmt))
    return Rendered(spec, spec.caption(ctx), svg.read_bytes(), figure)


def render(ctx: ReportContext, directory, specs=FIGURES, progress=None) -> list:
    """Draw every figure of ``specs`` that applies, once, in this process, and save it to
    ``directory/STEM.svg`` and ``.png``; returns the :class:`Rendered` list."""
    import matplotlib

    out = []
    for spec in specs:
        if progress is not None:
            progress(f"report: figure {spec.stem}")
        with matplotlib.rc_context(FONTS):
            figure = spec.draw(ctx)
        if figure is not None:
            out.append(_saved(ctx, spec, directory, figure))
    return out


def render_with_runs(ctx: ReportContext, directory, specs, simulate, progress=None) -> tuple[list, float]:
    """Simulate the runs (``simulate() -> runs``) and draw every figure of ``specs``, on the
    verification's :class:`~synverify.simulation.pool.WorkPool`: a worker simulates while the
    figures that do not need the runs are drawn, split between it and this process (this one
    from the back, the pool's rule); then those that need them, the same way. Sets ``ctx.runs``
    and returns (the :class:`Rendered` figures in ``specs``' order — a worker's with ``figure``
    None: it lived there — and the simulation's seconds). Without a worker (one core,
    ``SYNVERIFY_JOBS=1``, no fork) everything runs here, in order; an error of either is
    raised here."""
    from ..simulation.pool import WorkPool

    def drawn(group, runs=None):
        tasks = [pool.submit(_drawn, "report", str(directory), spec.stem, runs) for spec in group]
        for spec, stem in zip(group, pool.results(tasks)):
            if progress is not None:
                progress(f"report: figure {spec.stem}")
            if stem is not None:
                rendered[spec.stem] = _saved(ctx, spec, directory, None)

    rendered = {}
    with WorkPool({"report": (ctx, {spec.stem: spec for spec in specs}), "simulate": simulate}) as pool:
        simulation = pool.submit(_simulated, "simulate")
        drawn([spec for spec in specs if not spec.uses_runs])
        runs, seconds = simulation.result()
        ctx.runs = runs
        drawn([spec for spec in specs if spec.uses_runs], runs)
    return [rendered[spec.stem] for spec in specs if spec.stem in rendered], seconds


def _simulated(simulate):
    """A pool task: the runs as the figures read them, and the seconds they took."""
    import time

    start = time.perf_counter()
    runs = simulate()
    return _portable(runs), time.perf_counter() - start


def _drawn(shared, directory, stem, runs):
    """A pool task on ``shared`` = (ctx, {stem: FigureSpec}): draw the figure ``stem`` (with
    ``runs`` if given) into ``directory``; its stem, or None when it does not apply."""
    import matplotlib

    ctx, specs = shared
    spec = specs[stem]
    if runs is not None:
        ctx.runs = runs
    with matplotlib.rc_context(FONTS):
        figure = spec.draw(ctx)
    if figure is None:
        return None
    _saved(ctx, spec, Path(directory), figure)
    return stem


def _portable(runs) -> list:
    """The runs as the figures read them: the samples without their dense interpolants."""
    from ..simulation.arcs import HybridArc

    return [run._replace(solution=dataclasses.replace(run.solution, arc=HybridArc(
        run.solution.arc.t, run.solution.arc.j, run.solution.arc.x))) for run in runs]
