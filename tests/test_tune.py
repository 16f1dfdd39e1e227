"""synverify tune: known optima (1-D stationarity, LP vs brute force), the paper preset end to
end, circle and a user design, bad input, and Dask results independent of the worker count."""

import json
import math
import textwrap

import numpy as np
import pytest
from scipy.optimize import brentq

from synverify.cli import main
from synverify.navigation.tuning import NavigationGap
from synverify.registry import load_design, preset_design
from synverify.tune.lp import InnerLP
from synverify.tune.search import Scorer, optimize_theta
from synverify.tune.space import parse_constraint
from synverify.cluster import INPROCESS

PAPER_GAP = 0.18561959  # the paper preset's δ_{V,Θ} (README, C4)


@pytest.fixture(scope="module")
def paper():
    return preset_design("paper")


@pytest.fixture(scope="module")
def model(paper):
    return NavigationGap(paper.params)


@pytest.mark.parametrize("gamma", [0.5, 2.0264, 6.0])
def test_one_element_optimum_is_the_stationary_point(model, gamma):
    """Θ = {θ̄}, γ_θ fixed: the tuner's θ̄ solves d₁d₂ sin θ̄ = γ_θ θ̄ (the derivative of
    d₁d₂(1 − cos θ̄) − γ_θθ̄²/2) on (0, π), found independently by a bracketing root solve.
    Tolerance 1e-6: the polish runs Nelder–Mead to 1e-12 on the closed form itself."""
    lp = InnerLP("gap", {}, {"gamma_theta": gamma, "delta": 0.0365})
    found = optimize_theta(Scorer(model, lp), 1, 1, 1e-3, math.pi - 1e-3)
    root = brentq(lambda t: model.d1d2 * math.sin(t) - gamma * t, 1e-3, math.pi - 1e-9, xtol=1e-15)
    assert found.feasible
    assert found.theta_set[0] == pytest.approx(root, abs=1e-6)
    exact = model.d1d2 * (1 - math.cos(root)) - gamma * root ** 2 / 2
    assert found.measures["gap"] == pytest.approx(exact, abs=1e-6)


def test_lp_optimum_matches_a_brute_force_grid(model):
    """Fixed Θ = {1.2}; γ_θ, δ, γ_s, δ_s varied with the paper's bounds and Prop. 1's
    requirement; objective margin. The LP's value is at least the best feasible grid point
    (the grid's points are candidates) and at most that plus the grid's step times the
    objective's slope in γ_θ (one grid cell)."""
    theta = np.array([[[1.2]]])
    A, W = (x[0] for x in model.affine_gap(theta))
    c = float(model.c_kappa(theta)[0])
    p = preset_design("paper").params
    paper = 4 * p.obstacle_radius * math.dist(p.obstacle_center, p.destination) / math.pi ** 2
    bounds = {"gamma_theta": (0.2, 4.0), "delta": (0.01, 1.0), "gamma_s": (0.001, 0.1),
              "delta_s": (0.001, 0.01)}
    lp = InnerLP("margin", bounds, {}, smooth=True, paper=paper)
    result = lp.solve(A, W, c, 1.2)
    assert result.ok
    g, d, gs, ds = np.meshgrid(*(np.linspace(*bounds[k], 41) for k in bounds), indexing="ij")
    gap = A[0] - W[0] * g
    rho = 1e-3
    ok = (((1 - rho) * gap >= d) & ((1 - rho) * d - gs * c >= ds) & (g <= (1 - rho) * paper)
          & (d <= (paper / 2 - g / 2) * 1.2 ** 2))
    grid_best = float(np.max(np.where(ok, gap - d, -np.inf)))
    step = (4.0 - 0.2) / 40 * W[0] + (1.0 - 0.01) / 40
    assert grid_best - 1e-9 <= result.value <= grid_best + step
    assert result.binding  # the duals name what binds


def _run(capsys, *argv):
    code = main(["tune", *argv, "--scheduler", INPROCESS])
    out, err = capsys.readouterr()
    return code, out, err


def test_paper_preset_larger_certified_gap(tmp_path, capsys):
    """The paper preset: the report says how much larger a gap is certified and at what
    settling time, and the recommended file verifies with exit 0 for the hybrid controller."""
    out = tmp_path / "tune"
    code, stdout, _ = _run(capsys, "--preset", "paper", "--theta-size", "1", "--front-points", "3",
                           "--sweep-points", "4", "--out", str(out))
    assert code == 0
    data = json.loads((out / "tune.json").read_text())
    best = data["recommended"]
    assert best["gap"] > 10 * PAPER_GAP and math.isfinite(best["settling_time"])
    assert data["verification"]["exit_code"] == 0
    assert data["verification"]["verdicts"]["hybrid"]["C4"] == "proved"
    assert "the design's 0.18562" in stdout and "settling time" in stdout
    for name in ("pareto.svg", "pareto.png", "heatmap.svg", "front.csv", "sensitivity.csv",
                 "recommended.toml", "certificate.json", "tune.md"):
        assert (out / name).is_file()
    again = load_design(out / "recommended.toml")
    assert NavigationGap(again.params).gap(np.array([[[t] for t in again.params.theta_set]]),
                                           np.array([again.params.gamma_theta]))[0] == pytest.approx(best["gap"])


def test_circle_gap_agrees_with_its_closed_form(tmp_path, capsys):
    """The generic path (Ψ machinery) on the circle: the tuned Θ's gap is the circle's own
    closed form max_θ̄ (1 − cos θ̄ − γθ̄²/2) to 1e-9 (both evaluate μ at (−e₁, 0))."""
    from synverify.circle import gap_closed_form

    out = tmp_path / "circle"
    code, stdout, _ = _run(capsys, "--preset", "circle", "--vary", "theta_set", "--theta-size", "1",
                           "--front-points", "2", "--sweep-points", "0", "--out", str(out))
    data = json.loads((out / "tune.json").read_text())
    assert code == data["verification"]["exit_code"]
    best = data["recommended"]
    values = {"gamma": 0.2, "theta_set": best["values"]["theta_set"]}
    assert best["gap"] == pytest.approx(gap_closed_form(values), abs=1e-9)
    assert best["gap"] > data["initial"]["gap"]
    assert "Ψ machinery" in stdout


@pytest.mark.slow
def test_user_design_file(tmp_path, capsys):
    """A user's design (README's valleys): tuning Θ runs through the Ψ machinery and never
    lowers the gap below the design's own."""
    (tmp_path / "my_design.py").write_text(textwrap.dedent('''
        import numpy as np
        import sympy as sp
        from synverify import Dissipation, Quadruple

        def build(parameters):
            table = parameters["valleys"]
            x, theta, s = sp.symbols("x theta s", real=True)
            W = s**2 / 2 + table["height"] * s**2 * sp.exp(-(s - 2) ** 2)
            V = W.subs(s, x - theta) + theta**2 / 20
            V_x, V_theta = sp.diff(V, x), sp.diff(V, theta)
            return Quadruple(
                name="hybrid", x=(x,), theta=(theta,), f=sp.Matrix([0]), g=sp.Matrix([1]), V=V,
                kappa=sp.Matrix([-V_x]), varpi=sp.Matrix([-V_theta]),
                Theta=tuple((float(t),) for t in table["theta_set"]), delta=float(table["delta"]),
                desired=((0.0, 0.0),), domain=(), parameters={},
                search_box=(np.array([-10.0, -10.0]), np.array([10.0, 10.0])),
                dissipation=Dissipation(w=sp.Matrix([V_x, V_theta]), Q=-sp.eye(2)))
        '''))
    (tmp_path / "my_design.toml").write_text('[design]\nmodule = "my_design.py:build"\n'
                                             '[valleys]\nheight = 4.0\ntheta_set = [3.0]\ndelta = 1.0\n')
    out = tmp_path / "user"
    code, _, _ = _run(capsys, str(tmp_path / "my_design.toml"), "--vary", "theta_set", "--theta-size", "1",
                      "--bound", "theta_set=0.5:6", "--front-points", "2", "--sweep-points", "0",
                      "--out", str(out))
    data = json.loads((out / "tune.json").read_text())
    assert code in (0, 3) and data["status"] == "optimal"
    assert data["recommended"]["gap"] >= data["initial"]["gap"] - 1e-9


@pytest.mark.parametrize("argv, needle", [
    (["--vary", "gamma_theta,bogus"], "--vary: unknown parameter of this design"),
    (["--vary", "theta_set,theta_set"], "--vary: names a parameter twice"),
    (["--bound", "gamma_theta=0:1"], "--bound: gamma_theta is a positive parameter"),
    (["--constraint", "settling_time<40"], "--constraint: must read MEASURE<=VALUE"),
    (["--paper-bounds", "--preset", "circle", "--vary", "theta_set"], "--paper-bounds: the paper's sufficient"),
    (["--bound", "gamma_theta=3:1"], "--bound: empty bounds"),
    (["--bound", "theta_set=-4:1"], "--bound: theta_set's elements must lie in"),
    (["--constraint", "speed<=3"], "--constraint: unknown measure"),
    (["--vary", "theta_set", "--bound", "delta=0.1:1"], "--bound: names a parameter that --vary does not vary"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, needle):
    preset = [] if "--preset" in argv else ["--preset", "paper"]
    code, _, err = _run(capsys, *preset, *argv, "--out", str(tmp_path / "x"))
    assert code == 2
    assert err.count("\n") == 1 and needle in err


def test_infeasible_constraint_is_named(tmp_path, capsys):
    """No design in the bounds reaches gap ≥ 1000 (the largest is 2d₁d₂ ≈ 72): exit 2, one
    stderr line naming that constraint, and the report of what was tried in DIR."""
    out = tmp_path / "infeasible"
    code, _, err = _run(capsys, "--preset", "paper", "--theta-size", "1", "--constraint", "gap>=1000",
                        "--out", str(out))
    assert code == 2 and err.count("\n") == 1 and "gap>=1000" in err
    assert json.loads((out / "tune.json").read_text())["culprit"] == "gap>=1000"


def test_constraint_parser():
    c = parse_constraint("settling_time<=40")
    assert (c.measure, c.sense, c.value, c.simulated) == ("settling_time", "<=", 40.0, True)
    assert c.slack(30) == 10


SWEEP_ON_DASK = """
import numpy as np
from dask.distributed import LocalCluster
from synverify.cluster import INPROCESS, Runner
from synverify.registry import preset_design
from synverify.tune.tasks import design_data, gap_task

if __name__ == "__main__":
    data = design_data(preset_design("paper"))
    axis = np.linspace(0.1, 3.0, 5)
    tasks = [{"design": data, "thetas": [[[a], [b]] for b in axis], "gamma": [2.0] * 5} for a in axis]
    here = Runner(INPROCESS).map(gap_task, tasks)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        runner = Runner(cluster.scheduler_address)
        try:
            there = runner.map(gap_task, tasks)
        finally:
            runner.close()
    print("identical", here == there, len(here))
"""


def test_dask_sweep_identical_for_any_worker_count(tmp_path):
    """The same gap tasks in this process and on a cluster of 2 worker processes reached by its
    address (as --scheduler does): identical numbers, in task order. In a child process: a Dask
    client leaves threads behind, beside which synverify.simulation.pool no longer forks."""
    import subprocess
    import sys

    script = tmp_path / "sweep.py"
    script.write_text(SWEEP_ON_DASK, encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "identical True 5" in done.stdout, done.stdout + done.stderr[-3000:]


def test_smooth_lp_keeps_prop1_and_names_what_binds(model):
    """--controller smooth: the LP's (δ, γ_s, δ_s) meet Prop. 1's δ_s ≤ δ − γ_s c_κ with the
    0.1 % margin, and the smooth gap (gap − γ_s(1 − cos θ̄)d₂²) stays above δ_s."""
    from synverify.tune.search import measures

    theta = np.array([[2.0]])
    A, W = (x[0] for x in model.affine_gap(theta[None]))
    c = float(model.c_kappa(theta[None])[0])
    lp = InnerLP("margin", {"delta": (0.01, 1.0), "gamma_s": (0.01, 0.1), "delta_s": (0.001, 0.01)},
                 {"gamma_theta": 2.0264}, smooth=True)
    result = lp.solve(A, W, c, 2.0)
    v = result.values
    assert result.ok and v["delta_s"] <= (1 - 1e-3) * v["delta"] - v["gamma_s"] * c + 1e-9
    assert measures(model, theta, v)["smooth_gap"] > v["delta_s"]
    # the margin objective pushes δ down until Prop. 1 binds, with γ_s and δ_s at their floors
    assert set(result.binding) == {"Prop. 1: δ_s ≤ δ − γ_s c_κ", "gamma_s ≥ lower bound",
                                   "delta_s ≥ lower bound"}
    assert v["delta"] == pytest.approx((0.01 * c + 0.001) / (1 - 1e-3), rel=1e-6)


def test_recommended_file_round_trips():
    from synverify.tomlfile import parse_toml
    from synverify.tune.output import toml_text

    data = {"design": {"name": "circle"}, "circle": {"gamma": 0.1, "theta_set": [-2.5, 2.5], "delta": 0.3}}
    assert parse_toml(toml_text(data, "a header")) == data


def test_progress_bar_has_an_eta():
    import time

    from synverify.tune.sweep import bar

    text = bar(5, 20, time.perf_counter() - 1.0)
    assert text.startswith("[#####---------------] 5/20, ETA ") and text.endswith(" s")


def test_importing_the_package_is_cheap():
    import subprocess
    import sys

    code = ("import sys, synverify.tune; heavy = [m for m in ('numpy', 'scipy', 'cvxpy', 'dask') "
            "if m in sys.modules]; assert not heavy, heavy")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True).returncode == 0


@pytest.mark.slow
def test_a_settling_time_no_design_meets_is_named(tmp_path, capsys):
    """settling_time ≤ 1 s: no family member settles that fast (the paper's design needs ~57 s)."""
    out = tmp_path / "slow"
    code, _, err = _run(capsys, "--preset", "paper", "--theta-size", "1", "--front-points", "2",
                        "--constraint", "settling_time<=1", "--out", str(out))
    assert code == 2 and err.count("\n") == 1 and "settling_time<=1" in err
    assert (out / "tune.md").is_file()


def test_search_finds_a_small_feasible_region(model):
    """Fixed γ_θ = 0.20264 and δ = 21 leave only |θ̄| ≳ 2.7 feasible (the largest gap is 21.71
    at ±3.0864): a population started with no feasible member must still find it (with a flat
    penalty it had no spread and differential evolution stopped at its first generation)."""
    lp = InnerLP("gap", {}, {"gamma_theta": 0.20264, "delta": 21.0})
    scorer = Scorer(model, lp)
    far, near = (scorer.score(np.array([t]), (1, 1)) for t in (0.5, 2.5))
    assert far > near > 0  # infeasible Θ are graded by their shortfall
    found = optimize_theta(scorer, 2, 1, -math.pi + 1e-6, math.pi - 1e-6, seed=0, effort=0.5)
    assert found.feasible
    assert found.measures["gap"] == pytest.approx(21.71, abs=0.01)


def test_search_starts_from_the_design(model):
    """Seeded with the design's own Θ, the search never returns a worse Θ of that size."""
    lp = InnerLP("gap", {}, {"gamma_theta": 2.0264, "delta": 0.0365})
    found = optimize_theta(Scorer(model, lp), 1, 1, 0.15, 0.25, seed=0, effort=0.1, start=[[0.2]])
    assert found.feasible and found.measures["gap"] >= PAPER_GAP - 1e-9


def test_a_size_without_design_is_named(tmp_path, capsys):
    """Every size searched gets a line: one the search found no design of says so and why."""
    out = tmp_path / "none"
    code, stdout, _ = _run(capsys, "--preset", "paper", "--theta-size", "1,2", "--constraint", "gap>=1000",
                           "--out", str(out))
    assert code == 2
    for size in (1, 2):
        assert f"|Θ| = {size}: NO DESIGN — the search found no Θ of {size} element(s)" in stdout
    assert "missing" in json.loads((out / "tune.json").read_text())["sizes"]["2"]


@pytest.mark.slow
def test_two_obstacles_theta_of_two_elements(tmp_path, capsys):
    """The two-obstacles preset (θ ∈ ℝ², 1.1 % of the default box feasible): |Θ| = 2 is found,
    with a gap above the preset's own 1.675 (a plain differential evolution finds 5.24)."""
    out = tmp_path / "two"
    code, stdout, _ = _run(capsys, "--preset", "two-obstacles", "--vary", "theta_set", "--theta-size", "2",
                           "--front-points", "2", "--sweep-points", "0", "--out", str(out))
    data = json.loads((out / "tune.json").read_text())
    assert data["status"] == "optimal" and code == data["verification"]["exit_code"]
    assert data["recommended"]["gap"] > 5.0


def _verdicts(c4, exit_code, simulation=None):
    from types import SimpleNamespace

    from synverify.checks.result import Verdict

    confirmations = {} if simulation is None else {"hybrid": SimpleNamespace(status=Verdict(simulation))}
    return SimpleNamespace(results={"hybrid": {"C4": SimpleNamespace(status=Verdict(c4))}},
                           confirmations=confirmations, exit_code=exit_code)


@pytest.mark.parametrize("c4, exit_code, simulation, start, rest", [
    ("proved", 0, "passed", "certified gap 5 (C4 proved) (×", None),
    ("proved", 3, "inconclusive", "certified gap 5 (C4 proved); verification inconclusive (exit 3: "
                                  "hybrid simulation inconclusive)", None),
    ("passed", 0, None, "gap 5 (C4 passed by search, not proved) (×", None),
    ("inconclusive", 3, None, "gap (model) 5, C4 inconclusive; verification inconclusive (exit 3: "
                              "hybrid C4 inconclusive)", None),
    ("falsified", 1, None, "gap (model) 5, C4 FALSIFIED", "exit 1: hybrid C4 falsified"),
])
def test_headline_follows_the_verdicts(c4, exit_code, simulation, start, rest):
    """"certified" only where the verification proved C4; otherwise the words say what it is."""
    from synverify.tune.driver import TuneResult

    row = {"gap": 5.0, "settling_time": 10.0, "values": {"gamma_theta": 1.0}}
    result = TuneResult("optimal", "", "gap", "closed form", {"gap": 1.0, "settling_time": 5.0}, row,
                        [], {}, [], None)
    result.record(_verdicts(c4, exit_code, simulation))
    assert result.message.startswith(start)
    assert rest is None or rest in result.message
    assert ("certified" in result.message) == (c4 == "proved")


def test_verification_horizon_fits_the_predicted_settling():
    """Arcs predicted to settle after 90 % of the budget's horizon get a horizon they settle
    within 90 % of (rounded up to 10 s); none predicted (+∞) keeps the budget's."""
    from synverify.search.budget import budget
    from synverify.tune.driver import verification_horizon

    quick = budget("quick")
    assert verification_horizon(quick, {"confirmation_settling": 68.9}) == quick.horizon
    assert verification_horizon(quick, {"confirmation_settling": 131.2}) == 150.0
    assert verification_horizon(quick, {"confirmation_settling": math.inf}) == quick.horizon


def test_settling_guard_is_kept_at_a_fixed_gamma(tmp_path, capsys):
    """γ_θ = 1.2 fixed (not varied): the optimum Θ = {2.84} does not settle within the 150 s
    simulated; the tuner shrinks Θ until the confirming arcs settle within 135 s (90 % of them),
    and verifies the file with arcs that fit that settling time: exit 0, no arc cut short."""
    text = (__import__("importlib.resources").resources.files("synverify") / "presets" / "paper.toml").read_text()
    lines = ["gamma_theta = 1.2" if line.startswith("gamma_theta") else line for line in text.splitlines()]
    (tmp_path / "slow.toml").write_text("\n".join(lines) + "\n")
    out = tmp_path / "fixed"
    code, stdout, _ = _run(capsys, str(tmp_path / "slow.toml"), "--vary", "theta_set", "--theta-size", "1",
                           "--front-points", "2", "--sweep-points", "0", "--out", str(out))
    data = json.loads((out / "tune.json").read_text())
    best = data["recommended"]
    assert best["values"]["gamma_theta"] == 1.2
    assert best["confirmation_settling"] <= 0.9 * 150
    assert data["horizon"] >= best["confirmation_settling"] / 0.9
    assert code == data["verification"]["exit_code"] == 0
    assert f"confirming arcs of {data['horizon']:g} s" in stdout
