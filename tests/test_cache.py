"""The persistent cache (synverify.cache): a second build compiles nothing, a changed design
never meets a stale entry, a damaged entry is not trusted, the switches turn it off, and two
processes writing one key leave a whole entry."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import sympy as sp

from synverify import cache
from synverify.model import identity
from synverify.model.compiled import structure_digest, vectorize
from synverify.navigation.model import build_quadruples
from synverify.navigation.params import preset
from synverify.proof.forms import ARB, IntervalForm

x, y, a = sp.symbols("x y a", real=True)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty cache of this test, switched on."""
    monkeypatch.setenv(cache.DIR_ENV, str(tmp_path))
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    return tmp_path


@pytest.fixture
def lambdify_calls(monkeypatch):
    """The expression lists sympy.lambdify is asked to compile (its empty-namespace calls
    excluded): a hit compiles none."""
    calls, real = [], sp.lambdify

    def counting(args, expr, *rest, **options):
        if len(args):
            calls.append(expr)
        return real(args, expr, *rest, **options)

    monkeypatch.setattr(sp, "lambdify", counting)
    return calls


def entries(folder):
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))


def evaluate_design(params):
    """Every compiled evaluator of the hybrid quadruple of ``params``, at fixed points."""
    q = build_quadruples(params, proofs=False)["hybrid"]
    c = q.compiled()
    Z = np.array([[1.0, 2.0, 0.3], [-4.0, 9.0, -1.0], [12.0, 0.5, 2.0]])
    point = [c.F_point(z) for z in Z]
    return np.hstack([c.V(Z)[:, None], c.grad_V(Z), c.F(Z), c.jac_F(Z).reshape(len(Z), -1),
                      c.V_dot(Z)[:, None], c.h(Z), np.array(point)])


def test_a_second_build_of_a_design_compiles_nothing_and_computes_the_same(cache_dir, lambdify_calls):
    first = evaluate_design(preset("paper"))
    assert lambdify_calls and entries(cache_dir)
    compiled_first, stored = len(lambdify_calls), entries(cache_dir)
    second = evaluate_design(preset("paper"))
    assert len(lambdify_calls) == compiled_first  # nothing compiled the second time
    assert entries(cache_dir) == stored
    np.testing.assert_array_equal(first, second)


def test_a_changed_parameter_value_is_bound_anew(cache_dir, monkeypatch, lambdify_calls):
    """Values are arguments of the cached code, never part of it: a hit with another k_p
    computes with that k_p, as a build without the cache does."""
    changed = preset("paper").replace(k_p=0.5)
    evaluate_design(preset("paper"))
    compiled_first = len(lambdify_calls)
    warm = evaluate_design(changed)
    assert len(lambdify_calls) == compiled_first  # every function came from the cache
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    np.testing.assert_array_equal(warm, evaluate_design(changed))


def test_a_changed_expression_term_misses(cache_dir, lambdify_calls):
    vectorize([x ** 2 + a * y], (x, y), {a: 2.0})
    before = entries(cache_dir)
    fn = vectorize([x ** 3 + a * y], (x, y), {a: 2.0})
    assert len(lambdify_calls) == 2 and len(entries(cache_dir)) == len(before) + 1
    assert fn([[2.0, 1.0]])[0, 0] == 10.0


@pytest.mark.parametrize("base, other", [
    (x ** 2 + y, x ** 3 + y),                                   # one term
    (x ** 2 + y, sp.Symbol("x", positive=True) ** 2 + y),       # an assumption
    (sp.Float("0.5", 15) * x, sp.Float("0.5", 30) * x),         # a float's precision alone
    (sp.Function("f")(x), sp.Function("g")(x)),                 # an undefined function's name
])
def test_the_digest_sees_what_srepr_sees(base, other):
    assert sp.srepr(base) != sp.srepr(other)
    assert structure_digest([other]) != structure_digest([base])


def test_equal_trees_built_apart_have_one_digest():
    assert structure_digest([sp.sympify("x**2 + y", locals={"x": x, "y": y})]) == structure_digest([x ** 2 + y])


def test_an_interval_form_misses_when_a_parameter_changes_sign(cache_dir, lambdify_calls):
    """The translation depends on the sign of each parameter (sqrt(a·x²) is defined when a ≥ 0)."""
    expr = [sp.sqrt(a * x ** 2)]
    box = ARB.box([1.0], [2.0])
    IntervalForm(expr, (x,), {a: 2.0})(box)
    IntervalForm(expr, (x,), {a: 3.0})(box)
    assert len(lambdify_calls) == 1
    low, high = IntervalForm(expr, (x,), {a: -1.0}).bounds(box)
    assert len(lambdify_calls) == 2 and np.isnan(low[0])


def test_a_cached_interval_form_encloses_as_a_fresh_one(cache_dir, lambdify_calls):
    exprs = [sp.Piecewise((sp.log(x), x >= 1), (0, True)) + x ** sp.Rational(1, 3) * y, sp.Max(x, y) ** 2]
    box = ARB.box([0.5, -1.0], [2.0, 3.0])
    fresh = IntervalForm(exprs, (x, y), {})
    cached = IntervalForm(exprs, (x, y), {})
    assert len(lambdify_calls) == 1
    assert [str(v) for v in cached(box)] == [str(v) for v in fresh(box)]


def test_an_interval_form_is_translated_once_and_each_arithmetic_runs_its_own_functions(cache_dir, lambdify_calls,
                                                                                         monkeypatch):
    """arb, crival and crival's unbounded twin print the same source (their functions have the
    same names): it is translated once, and each evaluator's form calls its own functions — a
    division by a box holding 0 is undefined in crival, unbounded in the twin, as fresh forms."""
    from synverify.proof.batch import CRIVAL, CRIVAL_UNBOUNDED

    exprs = [x ** 2 * y - sp.sqrt(x) + 1 / y]
    forms = [IntervalForm(exprs, (x, y), {}, ev) for ev in (ARB, CRIVAL, CRIVAL_UNBOUNDED)]
    assert len(lambdify_calls) == 1
    assert type(forms[0](ARB.box([1.0, 2.0], [2.0, 3.0]))[0]).__module__.startswith("flint")
    lo, hi = np.array([[1.0, 2.0], [1.0, -1.0]]), np.array([[2.0, 3.0], [2.0, 1.0]])
    for ev, form in zip((CRIVAL, CRIVAL_UNBOUNDED), forms[1:]):
        shared = ev.lower(form(ev.box(lo, hi))[0]), ev.upper(form(ev.box(lo, hi))[0])
        monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
        fresh = IntervalForm(exprs, (x, y), {}, ev)(ev.box(lo, hi))[0]
        monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
        np.testing.assert_array_equal(shared[0], ev.lower(fresh))
        np.testing.assert_array_equal(shared[1], ev.upper(fresh))
    # the box (1, [−1, 1]) holds y = 0: NaN (undefined) in crival, −∞/+∞ in its unbounded twin
    bounded = forms[1](CRIVAL.box(lo, hi))[0]
    unbounded = forms[2](CRIVAL_UNBOUNDED.box(lo, hi))[0]
    assert np.isnan(CRIVAL.lower(bounded)[1]) and CRIVAL_UNBOUNDED.lower(unbounded)[1] == -np.inf


def test_an_identity_is_decided_once(cache_dir, monkeypatch):
    true, false = sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1, sp.sin(x) ** 2 - 1
    assert identity.reduces_to_zero(true) and not identity.reduces_to_zero(false)

    def not_again(expr):
        raise AssertionError("decided again")

    monkeypatch.setattr(identity, "_reduces_to_zero", not_again)
    assert identity.reduces_to_zero(true) and not identity.reduces_to_zero(false)
    with pytest.raises(AssertionError, match="decided again"):
        identity.reduces_to_zero(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 2)


@pytest.mark.parametrize("damage", [
    lambda data: data[: len(data) // 2],                  # a torn write
    lambda data: data[:-3] + b"XYZ",                      # a changed payload
    lambda data: b"",                                     # an empty file
])
def test_a_damaged_entry_is_ignored_and_rewritten(cache_dir, lambdify_calls, damage):
    vectorize([x * y + 1], (x, y), {})
    (name,) = entries(cache_dir)
    path = cache_dir / name
    intact = path.read_bytes()
    path.write_bytes(damage(intact))
    assert cache.get(name) is None
    assert vectorize([x * y + 1], (x, y), {})([[2.0, 3.0]])[0, 0] == 7.0
    assert len(lambdify_calls) == 2 and path.read_bytes() == intact


def test_an_entry_under_another_name_is_not_trusted(cache_dir):
    cache.put("one", b"payload")
    (cache_dir / "two").write_bytes((cache_dir / "one").read_bytes())
    assert cache.get("one") == b"payload" and cache.get("two") is None


def test_the_switch_turns_reads_and_writes_off(cache_dir, monkeypatch, lambdify_calls):
    cache.put("k", b"v")
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    assert cache.get("k") is None
    vectorize([x + 2], (x,), {})
    vectorize([x + 2], (x,), {})
    assert len(lambdify_calls) == 2 and entries(cache_dir) == ["k"]


def test_verify_no_cache_sets_the_switch(cache_dir):
    from synverify.cli.parser import build_parser

    assert cache.enabled()
    args = build_parser().parse_args(["verify", "--preset", "paper", "--no-cache"])
    assert args.no_cache and not cache.enabled()


def test_the_default_directory_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.DIR_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.directory() == tmp_path / "synverify"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")
    assert cache.directory().parent.name == ".cache"


def test_an_unwritable_directory_is_a_miss_not_an_error(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(cache.DIR_ENV, str(blocker / "cache"))
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    assert vectorize([x - 1], (x,), {})([[3.0]])[0, 0] == 2.0


WRITER = textwrap.dedent("""
    import sys
    from synverify import cache
    payload = sys.argv[1].encode() * 200_000
    for _ in range(40):
        cache.put("shared", payload)
""")


def test_two_processes_writing_one_key_leave_a_whole_entry(cache_dir):
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, letter]) for letter in "AB"]
    whole = {letter.encode() * 200_000 for letter in "AB"}
    seen = set()
    while any(w.poll() is None for w in writers):
        value = cache.get("shared")
        assert value is None or value in whole  # a reader never sees a torn entry
        seen.add(value)
    assert all(w.wait() == 0 for w in writers)
    assert cache.get("shared") in whole
    assert entries(cache_dir) == ["shared"]  # no temporary file left behind
    assert not [p for p in cache_dir.iterdir() if p.name.startswith(".tmp-")]


def test_a_directory_others_can_write_to_is_neither_read_nor_written(tmp_path, monkeypatch):
    """Entries are code a hit executes: a group- or world-writable cache directory is ignored."""
    from synverify import cache

    folder = tmp_path / "shared"
    folder.mkdir(mode=0o777)
    folder.chmod(0o777)
    monkeypatch.setenv("SYNVERIFY_CACHE_DIR", str(folder))
    monkeypatch.delenv("SYNVERIFY_NO_CACHE", raising=False)
    cache.put("k", b"payload")
    assert not any(folder.iterdir())
    folder.chmod(0o700)
    cache.put("k", b"payload")
    assert cache.get("k") == b"payload"
    folder.chmod(0o770)
    assert cache.get("k") is None


# ------------------------------------------------------------------ symbolic results (issue 12)

from synverify.model import constructions, quadruple  # noqa: E402
from synverify.model.quadruple import Decomposition, Dissipation, Quadruple, cached_expressions  # noqa: E402


@pytest.fixture
def symbolic_work(monkeypatch):
    """The symbolic computations done (gradients, the constructions' expressions): a hit does none."""
    calls = []

    def counted(module, name):
        real = getattr(module, name)

        def wrapper(*args, **kwargs):
            calls.append(name)
            return real(*args, **kwargs)

        monkeypatch.setattr(module, name, wrapper)

    counted(quadruple, "gradient")
    counted(constructions, "_smooth_expressions")
    counted(constructions, "_backstepping_expressions")
    return calls


def symbolic_digests(quadruples):
    """The structure digest of every expression of each quadruple, derived ones included."""
    return {name: quadruple._digest((q.x, quadruple.symbolic_inputs(q), q.grad_V, q.closed_loop, q.V_dot))
            for name, q in quadruples.items() if q is not None}


def test_a_second_build_of_a_design_does_no_symbolic_work(cache_dir, symbolic_work, monkeypatch):
    first = symbolic_digests(build_quadruples(preset("paper"), proofs=False))
    assert {"gradient", "_smooth_expressions", "_backstepping_expressions"} <= set(symbolic_work)
    done = len(symbolic_work)
    second = symbolic_digests(build_quadruples(preset("paper"), proofs=False))
    assert len(symbolic_work) == done  # every expression came from the cache
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    assert first == second == symbolic_digests(build_quadruples(preset("paper"), proofs=False))


def test_a_changed_construction_parameter_value_is_bound_anew(cache_dir, symbolic_work):
    """γ_s is a symbol of the cached expressions, its value a parameter: a hit carries the new value."""
    hybrid = build_quadruples(preset("paper"), proofs=False)["hybrid"]
    constructions.smooth(hybrid, 2.0, 1.0, 0.01)
    done = len(symbolic_work)
    q = constructions.smooth(hybrid, 5.0, 1.0, 0.01)
    assert len(symbolic_work) == done and q.parameters[constructions.GAMMA_S] == 5.0


def small_quadruple(weight, extra=0):
    """A one-state quadruple whose numbers sit in its expressions (as a user's builder may write)."""
    t = sp.Symbol("t", real=True)
    V = weight * x ** 2 / 2 + t ** 2 / 2 + extra
    kappa = sp.Matrix([-weight * x])
    return Quadruple(
        name="hybrid", x=(x,), theta=(t,), f=sp.zeros(1, 1), g=sp.eye(1), V=V, kappa=kappa,
        varpi=sp.Matrix([-t]), Theta=((0.0,), (1.0,)), delta=0.1, desired=((0.0, 0.0),), domain=(),
        parameters={}, search_box=(np.array([-1.0, -1.0]), np.array([1.0, 1.0])),
        decomposition=Decomposition(varsigma=kappa, Upsilon=sp.eye(1), sigma=sp.Matrix([t * 0])),
        dissipation=Dissipation(w=sp.Matrix([weight * x, t]), Q=-sp.eye(2)))


@pytest.mark.parametrize("changed", [small_quadruple(sp.Float(3.0)), small_quadruple(2, extra=x ** 4)],
                         ids=["a number in an expression", "a term"])
def test_a_changed_value_or_term_in_an_expression_misses(cache_dir, symbolic_work, monkeypatch, changed):
    constructions.smooth(small_quadruple(2), 1.0, 1.0, 0.05).V_dot
    done = len(symbolic_work)
    warm = constructions.smooth(changed, 1.0, 1.0, 0.05)
    assert len(symbolic_work) > done  # computed, not read
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    fresh = constructions.smooth(changed, 1.0, 1.0, 0.05)
    assert symbolic_digests({"s": warm}) == symbolic_digests({"s": fresh})
    assert sp.simplify(warm.V_dot - fresh.V_dot) == 0


def test_a_stored_value_that_does_not_rebuild_its_tree_is_not_used(cache_dir):
    """The digest of the stored trees is kept with them: an entry that unpickles to another tree
    (another sympy's evaluation, a forged entry) is computed anew and rewritten."""
    import pickle

    assert cached_expressions("test", (x,), lambda: x + 1) == x + 1
    (name,) = entries(cache_dir)
    cache.put(name, pickle.dumps(("not the digest", x + 2)))
    assert cached_expressions("test", (x,), lambda: x + 1) == x + 1
    assert cached_expressions("test", (x,), lambda: pytest.fail("computed again")) == x + 1


def test_a_cached_symbolic_result_is_code_only_in_a_private_directory(tmp_path, monkeypatch):
    folder = tmp_path / "shared"
    folder.mkdir()
    folder.chmod(0o777)
    monkeypatch.setenv(cache.DIR_ENV, str(folder))
    monkeypatch.setenv(cache.NO_CACHE_ENV, "0")
    assert cached_expressions("test", (y,), lambda: y * 3) == y * 3
    assert not any(folder.iterdir())


def test_a_hit_answers_sympy_s_questions_as_its_original(cache_dir):
    """A hit is the computed tree: sympy works out the same assumptions about it."""
    def compute():
        expr = (x ** 2 + 1) * sp.exp(y) + sp.Symbol("b", positive=True)
        assert expr.is_positive
        return (expr,)

    cached_expressions("facts", (x, y), compute)
    sp.core.cache.clear_cache()
    (loaded,) = cached_expressions("facts", (x, y), lambda: pytest.fail("computed again"))
    assert loaded == (x ** 2 + 1) * sp.exp(y) + sp.Symbol("b", positive=True)
    assert loaded.is_positive is True and loaded.is_zero is False


@pytest.mark.parametrize("switch", [[], ["--no-cache"]])
def test_a_verify_run_leaves_no_hypothesis_directory_where_it_runs(tmp_path, switch):
    """hypothesis caches the number literals of the loaded local modules (a user's design
    module, say) in .hypothesis/ of the current directory unless told otherwise: the command
    line puts it in synverify's cache directory (a temporary one, removed, when the cache is
    off). A local module with a literal is loaded first, so that hypothesis has one to cache."""
    here, home, lib = tmp_path / "here", tmp_path / "cache", tmp_path / "lib"
    here.mkdir()
    lib.mkdir()
    (lib / "design_constants.py").write_text("GAIN = 123456.789\n")
    env = {k: v for k, v in os.environ.items() if k not in (cache.HYPOTHESIS_ENV, cache.NO_CACHE_ENV)}
    env.update({cache.DIR_ENV: str(home), "PYTHONPATH": str(lib)})
    argv = ["verify", "--preset", "paper", "--controller", "hybrid", "--budget", "quick",
            "--no-simulate", *switch]
    code = f"import sys, design_constants; from synverify.cli import main; sys.exit(main({argv!r}))"
    done = subprocess.run([sys.executable, "-c", code], cwd=here, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert list(here.iterdir()) == []
    assert (home / "hypothesis").is_dir() == (not switch)


def _table_entries(folder, before):
    return [name for name in entries(folder) if name not in before]


def test_a_cached_table_is_the_computed_one_and_a_damaged_one_is_rebuilt(cache_dir):
    """The certified 1-D table of a smoothstep weight: the second build reads its cells from the
    cache and they equal the first build's, bit for bit; an entry whose payload is not a table
    (here 4 floats, not 3N + 1 finite ones) is not used: the build computes the cells again."""
    from synverify.proof.exterior import _Table
    from types import SimpleNamespace

    s = sp.Symbol("s", real=True)
    step = sp.Piecewise((0, s <= 0), (3 * s ** 2 - 2 * s ** 3, s < 1), (1, True))
    line = SimpleNamespace(coordinates=(s,), search_box=(np.array([-0.5]), np.array([1.5])))
    first = _Table.build(step, line, ARB)
    written = entries(cache_dir)
    again = _Table.build(step, line, ARB)
    assert entries(cache_dir) == written
    for field in ("edges", "low", "high"):
        assert np.array_equal(getattr(first, field), getattr(again, field))
    assert first.range[0] <= 0 and first.range[1] >= 1 and len(first.low) > 8
    for name in written:   # every entry of the table's build; the compiled form's stay whole
        payload = cache.get(name)
        if payload is not None and len(payload) == 8 * (2 * len(first.low) + 1 + len(first.low)):
            cache.put(name, np.zeros(4).tobytes())
    rebuilt = _Table.build(step, line, ARB)
    assert np.array_equal(rebuilt.low, first.low) and np.array_equal(rebuilt.high, first.high)


def test_the_cached_engine_setup_gives_the_uncached_results(cache_dir, monkeypatch):
    """The paper's Ψ exterior (recombined rows, region-wide Piecewise decisions, tables) with a
    cold cache, a warm one and the cache off: the same status, boxes and undecided regions."""
    from synverify.proof.paving import PavingBudget
    from synverify.proof.recombine import exterior_zero_free
    from synverify.registry import preset_design

    def run():
        q = preset_design("paper", proofs=False).quadruple("hybrid")
        r = exterior_zero_free(q, PavingBudget(max_boxes=3000, seconds=None))
        return r.status, r.boxes, r.resolved, sorted(r.undecided)

    cold = run()
    assert len(entries(cache_dir)) > 0
    warm = run()
    monkeypatch.setenv(cache.NO_CACHE_ENV, "1")
    assert cold == warm == run()
