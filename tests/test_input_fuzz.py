"""Fuzzing every input a user gives: the parameter file and each option of ``verify`` and
``simulate``.

Two promises of the command line are checked on generated inputs (hypothesis, derandomized, no
example database, so every run tests the same inputs):

- **bad input is one line**: a parameter file built from a valid preset with one or more keys
  removed, misspelled, retyped, overflowed, nested, made NaN/inf, huge integers, unicode, or
  broken TOML; a bad ``--x0 --T --J --seed --budget --controller --preset``, an unwritable
  ``--json``/``--out``, an unknown option: exit code 2, exactly one stderr line
  ``synverify: error: <key or option>: …`` naming what is wrong, nothing on stdout, no
  traceback, and no work started (building the design is patched to fail loudly);
- **a design the loader accepts never ends in a traceback**: extreme but valid designs run
  ``verify FILE --budget quick --no-simulate --controller hybrid`` and end in 0, 1 or 3.

Calls are in-process (``cli.main`` with captured streams) to keep the file fast; a few real
processes check the same contract end to end.
"""

import collections
import contextlib
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
from unittest import mock

import pytest
from hypothesis import HealthCheck, assume, example, given, settings, strategies as st

from synverify.cli import main
from synverify.navigation import analysis
from synverify.navigation.params import SECTIONS, parse_parameters, preset
from synverify.registry import PRESETS

FUZZ = dict(derandomize=True, database=None, deadline=None, print_blob=True,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                   HealthCheck.data_too_large])
BAD_FILES, BAD_OPTIONS, REAL_PROCESSES, ACCEPTED = 560, 430, 12, 4

COUNTS = collections.Counter()
"""Generated inputs per test, checked by the last test of this file."""

POSITIVE = {(s, k) for s, keys in SECTIONS.items() for k in keys
            if (s, k) not in (("obstacle", "center"), ("target", "destination"), ("hybrid", "theta_set"))}
ARRAYS = {("obstacle", "center"): 2, ("target", "destination"): 2, ("hybrid", "theta_set"): None}
REQUIRED = ("obstacle", "barrier", "target", "hybrid")


# --- running the command line ---------------------------------------------------------------

@contextlib.contextmanager
def deadline(seconds):
    """A hang (e.g. a FIFO opened for reading) becomes a TimeoutError after ``seconds``."""
    if not hasattr(signal, "setitimer"):  # pragma: no cover - not POSIX
        yield
        return

    def alarm(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s: a hang")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# the last test counts what the others generated (COUNTS, a module global): the whole module
# runs on one xdist worker, in order
pytestmark = pytest.mark.xdist_group("test_input_fuzz")


def call(argv, seconds=10):
    """``main(argv)`` in-process: (exit code, stdout, stderr); a hang fails after ``seconds``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), deadline(seconds):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


@contextlib.contextmanager
def no_work():
    """Certifying or simulating fails loudly (exit 4 with 'work started'): bad input must be
    caught before any work (building the design validates its parameters, so it may run)."""
    import synverify.navigation.runs as runs
    import synverify.simulation.closed_loop as closed_loop
    import synverify.verify as verify

    forbidden = AssertionError("work started")
    with mock.patch.object(verify, "certify", side_effect=forbidden), \
            mock.patch.object(runs, "run_controller", side_effect=forbidden), \
            mock.patch.object(closed_loop, "simulate", side_effect=forbidden):
        yield


def require_one_line(code, out, err, names, what):
    """Exit 2, nothing on stdout, one stderr line ``synverify: error: <name>: …``, ``name`` in ``names``."""
    shown = f"{what}\nexit {code}\nstdout {out[-500:]!r}\nstderr {err[-2000:]!r}"
    assert code == 2, shown
    assert err.count("\n") == 1 and err.endswith("\n"), shown
    assert "Traceback" not in err and "usage:" not in err and out == "", shown
    assert err.startswith("synverify: error: "), shown
    rest = err[len("synverify: error: "):]
    assert any(rest.startswith(f"{name}: ") for name in names), f"names none of {sorted(names)}:\n{shown}"


# --- parameter files as editable TOML -------------------------------------------------------

def _literal(value):
    """A Python value as a TOML literal."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(map(_literal, value)) + "]"
    raise TypeError(value)


def _key(name):
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else json.dumps(name, ensure_ascii=False)


def _name(name):
    """How the loader names a key or section in its message."""
    return "<empty name>" if name == "" else name


class Draft:
    """A parameter file being broken: sections of ``key → TOML literal``, top-level literals,
    and the names an error message may name (one per breakage)."""

    def __init__(self, data):
        self.tables = {s: {k: _literal(v) for k, v in t.items()} for s, t in data.items()}
        self.values = {s: dict(t) for s, t in data.items()}  # the numbers, for range breakages
        self.top = {}
        self.names = set()
        self.raw_edit = None     # text → text, applied last (broken TOML)
        self.raw_bytes = None

    def text(self):
        lines = [f"{_key(k)} = {v}" for k, v in self.top.items()]
        for section, table in self.tables.items():
            lines.append(f"[{_key(section)}]")
            lines.extend(f"{_key(k)} = {v}" for k, v in table.items())
        text = "\n".join(lines) + "\n"
        return self.raw_edit(text) if self.raw_edit else text


_printable = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=10).filter(str.isprintable)
_identifier = st.one_of(st.from_regex(r"[A-Za-z_][A-Za-z0-9_-]{0,10}", fullmatch=True), _printable)
_huge_ints = st.one_of(st.integers(10 ** 12 + 1, 10 ** 400), st.integers(-(10 ** 400), -(10 ** 12) - 1))
_huge_floats = st.one_of(st.floats(1.0000001e12, 1.7e308), st.floats(-1.7e308, -1.0000001e12))
_non_finite = st.sampled_from(["nan", "+nan", "-nan", "inf", "+inf", "-inf"])
_wrong_types = st.one_of(
    _printable.map(_literal), st.booleans().map(_literal),
    st.sampled_from(["1979-05-27T07:32:00Z", "1979-05-27", "07:32:00", "{a = 1}", "{}", "[]",
                     '"12.0"', "'0.2'", '"""1"""', "[[1.0]]", '["x", 1]', "[true]"]))


def _misspell(draw, word, avoid):
    """``word`` with one random edit, not in ``avoid``."""
    letters = "abcdefghijklmnopqrstuvwxyz_0123456789θ"
    for _ in range(20):
        kind = draw(st.sampled_from(["drop", "swap", "insert", "replace", "case", "space"]))
        i = draw(st.integers(0, max(0, len(word) - 1)))
        if kind == "drop" and len(word) > 1:
            new = word[:i] + word[i + 1:]
        elif kind == "swap" and len(word) > 1:
            j = min(i + 1, len(word) - 1)
            new = word[:min(i, j)] + word[j] + word[min(i, j)] + word[j + 1:] if i != j else word[::-1]
        elif kind == "insert":
            new = word[:i] + draw(st.sampled_from(letters)) + word[i:]
        elif kind == "replace":
            new = word[:i] + draw(st.sampled_from(letters)) + word[i + 1:]
        elif kind == "case":
            new = word.upper() if draw(st.booleans()) else word.capitalize()
        else:
            new = word + " "
        if new not in avoid and new != word:
            return new
    return word + "_x"


def _pick_key(draw, draft, arrays=None):
    pairs = sorted((s, k) for s, t in draft.tables.items() for k in t
                   if s in SECTIONS and k in SECTIONS[s] and (arrays is None or ((s, k) in ARRAYS) == arrays))
    assume(pairs)
    return draw(st.sampled_from(pairs))


def _break_local(draw, draft):
    """One breakage that makes the file invalid whatever else it holds; records the name."""
    kind = draw(st.sampled_from([
        "remove key", "remove section", "not a table", "unknown key", "misspelled key",
        "unknown section", "misspelled section", "wrong type", "nested", "non-finite", "overflow",
        "huge float", "not positive", "wrong length", "theta set", "broken toml", "unicode digits",
        "deep nesting", "giant integer"]))
    if kind == "remove key":
        s, k = _pick_key(draw, draft)
        del draft.tables[s][k]
        draft.names.add(f"{s}.{k}")
    elif kind == "remove section":
        choices = [s for s in REQUIRED if s in draft.tables]
        if "smooth" in draft.tables and "backstepping" in draft.tables:
            choices.append("smooth")
        assume(choices)
        s = draw(st.sampled_from(choices))
        del draft.tables[s]
        draft.names.add("backstepping" if s == "smooth" else s)
    elif kind == "not a table":
        s = draw(st.sampled_from(sorted(t for t in draft.tables if t in SECTIONS)))
        del draft.tables[s]
        draft.top[s] = draw(st.one_of(st.integers(-3, 3).map(str), _printable.map(_literal),
                                      st.just("[1, 2]"), st.just("true")))
        draft.names.add(s)
    elif kind == "unknown key":
        s = draw(st.sampled_from(sorted(t for t in draft.tables if t in SECTIONS)))
        k = draw(_identifier.filter(lambda k: k not in SECTIONS[s] and k not in draft.tables[s]))
        draft.tables[s][k] = draw(st.one_of(st.floats(0, 1).map(repr), _wrong_types))
        draft.names.add(f"{s}.{_name(k)}")
    elif kind == "misspelled key":
        s, k = _pick_key(draw, draft)
        new = _misspell(draw, k, set(SECTIONS[s]) | set(draft.tables[s]))
        draft.tables[s] = {(new if key == k else key): v for key, v in draft.tables[s].items()}
        draft.names.add(f"{s}.{_name(new)}")
    elif kind == "unknown section":
        s = draw(_identifier.filter(lambda s: s not in SECTIONS and s not in draft.tables and s not in draft.top
                                    and s != "design"))  # [design] names the design (registry)
        draft.tables[s] = {"x": "1.0"}
        draft.names.add(_name(s))
    elif kind == "misspelled section":
        s = draw(st.sampled_from(sorted(t for t in draft.tables if t in SECTIONS)))
        new = _misspell(draw, s, set(SECTIONS) | set(draft.tables) | set(draft.top) | {"design"})
        draft.tables = {(new if name == s else name): t for name, t in draft.tables.items()}
        draft.names.add(_name(new))
    elif kind == "wrong type":
        s, k = _pick_key(draw, draft)
        if (s, k) in ARRAYS and draw(st.booleans()):
            entries = [draw(_wrong_types)] + ["0.5"] * draw(st.integers(0, 2))
            draft.tables[s][k] = "[" + ", ".join(draw(st.permutations(entries))) + "]"
        else:
            draft.tables[s][k] = draw(st.one_of(_wrong_types, st.just("12.0")) if (s, k) in ARRAYS else _wrong_types)
        draft.names.add(f"{s}.{k}")
    elif kind == "nested":
        s, k = _pick_key(draw, draft)
        depth = draw(st.integers(2, 60))
        draft.tables[s][k] = "[" * depth + "0.5" + "]" * depth
        draft.names.add(f"{s}.{k}")
    elif kind in ("non-finite", "overflow", "huge float", "not positive"):
        s, k = _pick_key(draw, draft) if kind != "not positive" else draw(
            st.sampled_from(sorted(p for p in POSITIVE if p[0] in draft.tables and p[1] in draft.tables[p[0]])))
        bad = {"non-finite": _non_finite, "overflow": _huge_ints.map(str),
               "huge float": _huge_floats.map(repr),
               "not positive": st.one_of(st.sampled_from(["0", "0.0", "-0.0", "-1", "-5e-324"]),
                                         st.floats(-1e12, 0.0).map(repr))}[kind]
        value = draw(bad)
        if (s, k) in ARRAYS:
            n = ARRAYS[s, k] or draw(st.integers(1, 3))
            entries = ["0.5"] * (n - 1) + [value]
            draft.tables[s][k] = "[" + ", ".join(draw(st.permutations(entries))) + "]"
            if ARRAYS[s, k] is None and n > 1:  # Θ must not repeat a value either
                draft.tables[s][k] = draft.tables[s][k].replace("0.5", "0.25", 1)
        else:
            draft.tables[s][k] = value
        draft.names.add(f"{s}.{k}")
    elif kind == "wrong length":
        s = draw(st.sampled_from([s for s in ("obstacle", "target") if s in draft.tables]))
        k = {"obstacle": "center", "target": "destination"}[s]
        assume(k in draft.tables[s])
        draft.tables[s][k] = _literal([0.5 * i for i in range(draw(st.sampled_from([0, 1, 3, 4])))])
        draft.names.add(f"{s}.{k}")
    elif kind == "theta set":
        assume("hybrid" in draft.tables and "theta_set" in draft.tables["hybrid"])
        draft.tables["hybrid"]["theta_set"] = draw(st.sampled_from(["[]", "[0.2, 0.2]", "[1, 1.0]", "[0.0, -0.0]"]))
        draft.names.add("hybrid.theta_set")
    elif kind == "broken toml":
        edit = draw(st.sampled_from(["unclosed header", "duplicate key", "junk line", "trailing junk",
                                     "bad underscore", "bad utf-8", "unclosed array"]))
        if edit == "bad utf-8":
            draft.raw_bytes = draw(st.sampled_from([b"\xff\xfe", b"\xc3\x28", b"\x80abc", b"\xed\xa0\x80"]))
        else:
            draft.raw_edit = {
                "unclosed header": lambda t: t.replace("]\n", "\n", 1) if t.startswith("[") else "[x\n" + t,
                "duplicate key": lambda t: t + "[hybrid]\nk_p = 1.0\n[hybrid]\nk_p = 2.0\n",
                "junk line": lambda t: t + "this is not toml\n",
                "trailing junk": lambda t: t.replace(" = ", " = 1.0 1.0 # ", 1) if " = " in t else t + "= 1\n",
                "bad underscore": lambda t: t + "[hybrid]\nk_p = 1__0\n",
                "unclosed array": lambda t: t + "zz = [1.0, 2.0\n",
            }[edit]
        draft.names.add("file")
    elif kind == "unicode digits":
        s, k = _pick_key(draw, draft)
        digits = draw(st.sampled_from(["１２", "١٢", "१२", "12\u00a0", "1\u20082", "²", "½", "٫5", "12\u200b"]))
        draft.tables[s][k] = digits
        draft.names.add("file")
    elif kind == "deep nesting":
        s, k = _pick_key(draw, draft)
        depth = draw(st.integers(500, 3000))
        draft.tables[s][k] = "[" * depth + "0.5" + "]" * depth
        draft.names.update({"file", f"{s}.{k}"})  # tomllib's recursion limit, or the loader's type rule
    else:  # an integer literal beyond Python's 4300-digit conversion limit
        s, k = _pick_key(draw, draft)
        draft.tables[s][k] = "1" + "0" * draw(st.integers(4300, 6000))
        draft.names.add("file")


def _break_range(draw, draft):
    """One breakage of a standing assumption that involves several keys (applied first)."""
    v = draft.values
    po, pd = v["obstacle"]["center"], v["target"]["destination"]
    r_o, eps = v["obstacle"]["radius"], v["barrier"]["epsilon"]
    r_d = math.dist(po, pd) - r_o
    kind = draw(st.sampled_from(["r_s below epsilon", "r_s beyond r_d", "destination inside",
                                 "epsilon above r_s"]))
    if kind == "r_s below epsilon":
        draft.tables["barrier"]["r_s"] = repr(eps * draw(st.floats(1e-6, 1.0)))
        draft.names.add("barrier.r_s")
    elif kind == "r_s beyond r_d":
        draft.tables["barrier"]["r_s"] = repr(r_d * draw(st.floats(1.0, 1e3)))
        draft.names.add("barrier.r_s")
    elif kind == "destination inside":
        radius, angle = (r_o + eps) * draw(st.floats(0, 0.99)), draw(st.floats(-math.pi, math.pi))
        draft.tables["target"]["destination"] = _literal([po[0] + radius * math.cos(angle),
                                                          po[1] + radius * math.sin(angle)])
        draft.names.add("target.destination")
    else:
        draft.tables["barrier"]["epsilon"] = repr(v["barrier"]["r_s"] * draw(st.floats(1.0, 10.0)))
        draft.names.update({"barrier.r_s", "target.destination"})


@st.composite
def broken_files(draw):
    """(file content, the names an error may name): a valid preset, optionally without its
    optional sections, with one range breakage and/or one to three local breakages."""
    data = preset(draw(st.sampled_from(["paper", "fig2"]))).to_toml_dict()
    drop = draw(st.sampled_from([(), ("backstepping",), ("smooth", "backstepping")]))
    for section in drop:
        del data[section]
    draft = Draft(data)
    ranged = draw(st.booleans())
    if ranged:
        _break_range(draw, draft)
    for _ in range(draw(st.integers(0 if ranged else 1, 3))):
        _break_local(draw, draft)
    content = draft.raw_bytes + draft.text().encode() if draft.raw_bytes else draft.text().encode("utf-8")
    return content, frozenset(draft.names)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """Valid files (with and without the optional sections), a plain file, a directory, a FIFO."""
    root = tmp_path_factory.mktemp("fuzz")
    for name, drop in (("paper", ()), ("nob", ("backstepping",)), ("nos", ("smooth", "backstepping"))):
        data = preset("paper").to_toml_dict()
        for section in drop:
            del data[section]
        draft = Draft(data)
        (root / f"{name}.toml").write_text(draft.text(), encoding="utf-8")
    (root / "plain.txt").write_text("not a directory")
    (root / "adir").mkdir()
    os.mkfifo(root / "fifo")
    return root


@settings(max_examples=BAD_FILES, **FUZZ)
@given(case=broken_files(), command=st.sampled_from(["verify", "simulate"]))
def test_broken_parameter_files_are_one_line(workdir, case, command):
    content, names = case
    path = workdir / "broken.toml"
    path.write_bytes(content)
    COUNTS["bad parameter files"] += 1
    argv = [command, path] + (["--budget", "quick", "--no-simulate"] if command == "verify" else ["--T", "1"])
    with no_work():
        code, out, err = call(argv)
    require_one_line(code, out, err, names, content.decode("utf-8", "replace")[:3000])


# --- options of verify and simulate ---------------------------------------------------------

_ascii_number = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_any_text = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=12)
_not_a_number = st.one_of(
    st.sampled_from(["", " ", "nan", "NaN", "inf", "-inf", "+inf", "1e999", "-1e999", "0x10", "1_0",
                     "1e", "e5", ".", "+", "1,5", "1.2.3", "∞", "１２", "١٢", "१२", "12\u00a0",
                     "\u200b1", "1 2", "²", "1e3\n", "\x00", "1" * 400 + "e999"]),
    st.text("０１２３４５６７８９．", min_size=1, max_size=5),
    st.text(st.characters(categories=("Nd", "No", "Nl")).filter(lambda c: not c.isascii()),
            min_size=1, max_size=4),
    _any_text.filter(lambda t: not _ascii_number.fullmatch(t)))
_bad_T = st.one_of(_not_a_number, st.sampled_from(["0", "-0", "0.0", "-1", "-1e-300", "1.0000001e12",
                                                    "1e13", "1e308"]),
                   st.floats(max_value=0, allow_nan=False, allow_infinity=False).map(repr))
_bad_J = st.one_of(_not_a_number, st.sampled_from(["-1", "1.5", "1e3", "1000000001", "9" * 5000, "+-1"]),
                   st.integers(max_value=-1).map(str), st.integers(10 ** 9 + 1).map(str))
_bad_seed = st.one_of(_not_a_number, st.sampled_from(["-1", "4294967296", "1.0", "99999999999999999999", "9" * 5000]),
                      st.integers(max_value=-1).map(str), st.integers(2 ** 32).map(str))
_bad_x0 = st.one_of(
    _not_a_number,
    st.tuples(_not_a_number, st.sampled_from(["0", "1.5"])).map(",".join),
    st.tuples(st.sampled_from(["12", "0"]), _not_a_number).map(",".join),
    st.sampled_from(["12", "12,0,0", ",", "12;0", "(12, 0)", "1e13,0", "0,-1e13", "12,", ",0", "１２,0",
                     "12,nan", "inf,0", "12 0"]))


def _bad_choice(choices):
    return st.one_of(_any_text, st.sampled_from([c.upper() for c in choices] + [c[:-1] for c in choices]
                                                + [c + " " for c in choices] + ["", " "])).filter(
        lambda t: t not in choices)


VERIFY_OPTIONS = {"--json", "--seed", "--budget", "--controller", "--no-simulate", "--preset", "-h", "--help"}
SIMULATE_OPTIONS = {"--controller", "--x0", "--T", "--J", "--out", "--json", "--preset", "-h", "--help"}


def _unknown_option(known):
    return st.one_of(st.from_regex(r"--[A-Za-z][A-Za-z0-9_-]{0,12}", fullmatch=True),
                     st.from_regex(r"-[A-Za-gi-z]", fullmatch=True),
                     st.sampled_from(["--jsn", "--sed", "--x", "--t", "--j", "--bugdet", "--controler",
                                      "--no-simulation", "--out", "--x0", "--T", "--J", "--version",
                                      "--seed", "--budget", "--no-simulate"])).filter(
        lambda o: o not in known)


def _bad_path(draw, workdir, kind):
    """A path that cannot be written as a file (``kind='file'``) or a directory (``'dir'``)."""
    plain, adir, fifo = workdir / "plain.txt", workdir / "adir", workdir / "fifo"
    name = draw(_printable.filter(lambda t: t and "/" not in t and t not in (".", "..")))
    choices = [f"{plain}/{name}", f"{plain}/sub/{name}.json", "/proc/synverify-no-such-dir/" + name,
               "", f"{workdir}/x\x00y", f"{workdir}/{'n' * 300}/x"]
    choices += [str(adir), str(fifo), str(workdir)] if kind == "file" else [str(plain), str(fifo)]
    return draw(st.sampled_from(choices))


@st.composite
def bad_invocations(draw, workdir):
    """(argv, names the one line may name): a valid command line with one thing wrong."""
    command = draw(st.sampled_from(["verify", "simulate"]))
    source = draw(st.sampled_from([["--preset", "paper"], ["--preset", "fig2"], [workdir / "paper.toml"],
                                   [workdir / "nob.toml"], [workdir / "nos.toml"]]))
    base = ["--budget", "quick", "--no-simulate"] if command == "verify" else ["--T", "1", "--x0", "12,0"]
    options = VERIFY_OPTIONS if command == "verify" else SIMULATE_OPTIONS
    kinds = ["unknown option", "missing value", "bad preset", "bad file", "no source", "both sources",
             "extra argument", "bad controller", "controller without section", "bad json"]
    kinds += (["bad seed", "bad budget", "flag with value"] if command == "verify"
              else ["bad x0", "bad T", "bad J", "bad out"])
    kind = draw(st.sampled_from(kinds))
    names, bad = set(), []
    if kind == "unknown option":
        option = draw(_unknown_option(options))
        bad = [option if draw(st.booleans()) else f"{option}={draw(st.sampled_from(['1', 'x', '']))}"]
        names.add(option)
    elif kind == "missing value":
        option = draw(st.sampled_from(sorted(options - {"--no-simulate", "-h", "--help"})))
        bad, names = [option], {option}
    elif kind == "bad preset":
        source, names = ["--preset", draw(_bad_choice(PRESETS))], {"--preset"}
    elif kind == "bad file":
        plain, fifo = workdir / "plain.txt", workdir / "fifo"
        source = [draw(st.sampled_from([workdir / "no-such.toml", workdir / "adir", fifo, f"{plain}/x.toml",
                                        "", "x\x00y.toml", workdir / ("n" * 300)]))]
        names = {"file"}
    elif kind == "no source":
        source, names = [], {"file"}
    elif kind == "both sources":
        source, names = [workdir / "paper.toml", "--preset", "paper"], {"file", "--preset"}
        if draw(st.booleans()):
            source = source[1:] + source[:1]
    elif kind == "extra argument":
        bad, names = [draw(st.sampled_from(["extra.toml", "x", "12"]))], {command, "file", "--preset"}
    elif kind == "bad controller":
        choices = (("hybrid", "smooth", "backstepping", "both", "all") if command == "verify"
                   else ("hybrid", "smooth", "nonhybrid", "backstepping", "all"))
        bad, names = ["--controller", draw(_bad_choice(choices))], {"--controller"}
    elif kind == "controller without section":
        source = [workdir / draw(st.sampled_from(["nob.toml", "nos.toml"]))]
        needs = {"nob.toml": ["backstepping"], "nos.toml": ["smooth", "backstepping"]}[source[0].name]
        if command == "verify":
            needs += ["all"] + (["both"] if "smooth" in needs else [])
        bad, names = ["--controller", draw(st.sampled_from(needs))], {"--controller"}
    elif kind == "bad json":
        bad, names = ["--json", _bad_path(draw, workdir, "file")], {"--json"}
    elif kind == "bad out":
        bad, names = ["--out", _bad_path(draw, workdir, "dir")], {"--out"}
    elif kind == "flag with value":
        bad, names = [f"--no-simulate={draw(st.sampled_from(['1', 'yes', '']))}"], {"--no-simulate"}
    else:
        option, values = {"bad seed": ("--seed", _bad_seed), "bad budget": ("--budget", _bad_choice(("quick", "standard", "thorough"))),
                          "bad x0": ("--x0", _bad_x0), "bad T": ("--T", _bad_T), "bad J": ("--J", _bad_J)}[kind]
        value = draw(values)
        bad = [f"{option}={value}"] if draw(st.booleans()) or value.startswith("-") else [option, value]
        names = {option}
    if kind in ("missing value", "extra argument", "both sources"):
        argv = [command, *source, *base, *bad]  # the option without its value comes last
    else:
        parts = [source, base, bad]
        argv = [command] + [a for i in draw(st.permutations([0, 1, 2])) for a in parts[i]]
    return [str(a) for a in argv], frozenset(names), kind


@settings(max_examples=BAD_OPTIONS, **FUZZ)
@given(data=st.data())
def test_bad_options_are_one_line(workdir, data):
    argv, names, kind = data.draw(bad_invocations(workdir), label="invocation")
    COUNTS["bad options"] += 1
    with no_work():
        code, out, err = call(argv)
    require_one_line(code, out, err, names, f"{kind}: synverify {argv!r}")


@pytest.mark.parametrize("argv,names", [
    ([], {"command"}), (["frobnicate"], {"command"}), (["--verbose", "verify"], {"--verbose"}),
    (["verify", "--preset", "paper", "-v"], {"-v"}), (["simulate", "--preset", "paper", "--x0", "0,5"], {"--x0"}),
])
def test_top_level_and_start_mistakes(argv, names):
    import synverify.navigation.runs as runs

    COUNTS["bad options"] += 1
    with mock.patch.object(runs, "run_controller", side_effect=AssertionError("a run started")):
        code, out, err = call(argv)
    require_one_line(code, out, err, names, f"synverify {argv!r}")


@settings(max_examples=REAL_PROCESSES, **FUZZ)
@given(data=st.data())
def test_real_processes_exit_2_with_one_line(workdir, data):
    """The contract end to end: exit status and stderr of a real ``python -m synverify.cli``."""
    argv, names, kind = data.draw(bad_invocations(workdir).filter(
        lambda c: not any("\x00" in a for a in c[0])), label="invocation")
    COUNTS["real processes"] += 1
    done = subprocess.run([sys.executable, "-m", "synverify.cli", *argv], capture_output=True,
                          timeout=30, env={**os.environ, "PYTHONIOENCODING": "utf-8"})
    out, err = done.stdout.decode("utf-8", "replace"), done.stderr.decode("utf-8", "replace")
    require_one_line(done.returncode, out, err, names, f"{kind}: synverify {argv!r}")


# --- designs the loader accepts -------------------------------------------------------------

def _log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


@st.composite
def accepted_designs(draw):
    """Valid parameter dicts over many orders of magnitude, with the regimes that crashed before
    (tiny r_o and ϱ, r_s just above ε, a far obstacle) over-represented."""
    far = draw(st.sampled_from([1.0, 1.0, 50.0, 500.0, 1e4]))
    po = [draw(st.floats(-10, 10)), draw(st.floats(-10, 10)) + far * draw(st.sampled_from([0.0, 1.0]))]
    r_o = draw(st.one_of(_log_uniform(1e-3, 1e2), st.just(1e-3)))
    eps = draw(_log_uniform(1e-4, 1.0))
    r_d = eps * (1 + draw(_log_uniform(1e-3, 1e3)))
    where = draw(st.sampled_from(["just above epsilon", "just below r_d", "between"]))
    r_s = {"just above epsilon": eps * (1 + 1e-6), "just below r_d": r_d * (1 - 1e-6),
           "between": eps + draw(st.floats(0.05, 0.95)) * (r_d - eps)}[where]
    angle = draw(st.floats(-math.pi, math.pi))
    pd = [po[0] + (r_o + r_d) * math.cos(angle), po[1] + (r_o + r_d) * math.sin(angle)]
    theta = draw(st.lists(st.one_of(st.floats(-math.pi, math.pi), st.sampled_from([0.0, 2 * math.pi, 50.0])),
                          min_size=1, max_size=3, unique=True))
    data = {
        "obstacle": {"center": po, "radius": r_o},
        "barrier": {"epsilon": eps, "r_s": r_s, "rho": draw(st.one_of(_log_uniform(1e-3, 1e3), st.just(1e-3)))},
        "target": {"destination": pd},
        "hybrid": {"theta_set": theta, "gamma_theta": draw(_log_uniform(1e-3, 1e3)),
                   "k_p": draw(_log_uniform(1e-3, 1e3)), "k_theta": draw(_log_uniform(1e-3, 1e2)),
                   "delta": draw(_log_uniform(1e-5, 1e1))},
    }
    if draw(st.booleans()):
        data["smooth"] = {"gamma_s": draw(_log_uniform(1e-4, 1.0)), "k_eta": draw(_log_uniform(0.1, 100.0)),
                          "delta_s": draw(_log_uniform(1e-5, 1e-1))}
    try:
        parse_parameters(data)
    except ValueError:
        assume(False)  # rounding put p_d or r_s just outside its range: not an accepted design
    return data


def _paper_with(**changes):
    data = preset("paper").to_toml_dict()
    for dotted, value in changes.items():
        section, key = dotted.split("__")
        data[section][key] = value
    return data


@settings(max_examples=ACCEPTED, **{**FUZZ, "suppress_health_check": FUZZ["suppress_health_check"]
                                    + [HealthCheck.nested_given]})  # verify's own searches use hypothesis
@given(data=accepted_designs())
@example(data=_paper_with(obstacle__radius=1e-3))
@example(data=_paper_with(barrier__rho=1e-3))
@example(data=_paper_with(barrier__r_s=0.1 * (1 + 1e-6)))
@example(data=_paper_with(obstacle__center=[0.0, 500.0]))
def test_accepted_designs_never_end_in_a_traceback(workdir, data):
    path = workdir / "accepted.toml"
    path.write_text(Draft(data).text(), encoding="utf-8")
    COUNTS["accepted designs"] += 1
    code, out, err = call(["verify", path, "--budget", "quick", "--no-simulate", "--controller", "hybrid"],
                          seconds=120)
    assert code in (0, 1, 3), f"exit {code} on\n{Draft(data).text()}\nstderr:\n{err[-4000:]}"
    assert "Traceback" not in err and "result:" in out


@pytest.mark.parametrize("r_s,rho", [(0.5, 15.0), (1e-3, 1e-3), (1e6, 1e-6), (1e-9, 1e9)])
def test_clearance_from_level_inverts_phi(r_s, rho):
    """φ⁻¹ on (0, r_s] for every level: the result z has φ(z) ≥ level/ϱ and the next float up
    has φ < level/ϱ (a lower bound, tight to one ulp); no ZeroDivisionError at any level."""
    params = parse_parameters(_paper_with(barrier__epsilon=r_s / 2, barrier__r_s=r_s, barrier__rho=rho,
                                          obstacle__center=[0.0, 3 * r_s + 10], obstacle__radius=1.0))
    for level in [1e-300, 1e-30, 1e-9, 1e-3, 1.0, 37.7, 1e3, 1e9, 1e30, 1e300]:
        z = analysis.clearance_from_level(params, level)
        target = level / rho
        assert 0 <= z <= r_s
        if z > 0:
            assert analysis.phi_value(z, r_s) >= target
            assert analysis.phi_value(math.nextafter(z, math.inf), r_s) < target or z == r_s
        else:
            assert analysis.phi_value(5e-324, r_s) < target
    assert analysis.clearance_from_level(params, 0.0) == r_s
    assert analysis.clearance_from_level(params, math.inf) == 0.0
    assert math.isnan(analysis.clearance_from_level(params, math.nan))
    assert analysis.level_keeping_epsilon(params) > 0


def test_phi_and_derivatives_are_finite_for_every_positive_float():
    for r_s in (1e-9, 0.5, 1e12):
        for z in (5e-324, 1e-300, 1e-12 * r_s, 0.25 * r_s, r_s * (1 - 1e-15), r_s):
            values = analysis.phi_value(z, r_s), analysis.dphi(z, r_s), analysis.ddphi(z, r_s)
            assert all(not math.isnan(v) for v in values), (z, r_s, values)
            assert analysis.phi_value(z, r_s) >= 0 and analysis.dphi(z, r_s) <= 0
    assert analysis.phi_value(0.0, 1.0) == math.inf and analysis.phi_value(2.0, 1.0) == 0.0


def test_generated_at_least_1000_bad_inputs():
    """Runs last: the fuzz tests above generated ≥ 1,000 bad inputs and ran the accepted designs."""
    if not COUNTS["bad parameter files"] or not COUNTS["bad options"]:
        pytest.skip("the fuzz tests of this file did not run in this session (selection)")
    bad = COUNTS["bad parameter files"] + COUNTS["bad options"] + COUNTS["real processes"]
    assert bad >= 1000, dict(COUNTS)
    print(f"\nfuzzed: {dict(COUNTS)}; bad inputs in total: {bad}")
