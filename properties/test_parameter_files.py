"""Bad parameter input, by property: every broken file or table ends in a ParameterError whose
one-line message names the key (docs/format.md), never another exception; the
CLI turns it into exit code 2 and one line on stderr."""

import contextlib
import copy
import io
import json
import math

from hypothesis import given, settings, strategies as st

from synverify.cli import main
from synverify.errors import ParameterError
from synverify.navigation.params import load_parameters, parse_parameters
from synverify.pytest_plugin import examples

POSITIVE = {("obstacle", "radius"), ("barrier", "epsilon"), ("barrier", "r_s"), ("barrier", "rho"),
            ("hybrid", "gamma_theta"), ("hybrid", "k_p"), ("hybrid", "k_theta"), ("hybrid", "delta"),
            ("smooth", "gamma_s"), ("smooth", "k_eta"), ("smooth", "delta_s"),
            ("backstepping", "gamma_b"), ("backstepping", "k_b"), ("backstepping", "delta_b")}
POINTS = {("obstacle", "center"), ("target", "destination")}
REQUIRED_SECTIONS = ("obstacle", "barrier", "target", "hybrid")  # [smooth], [backstepping] optional

_words = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=8)
_not_numbers = st.one_of(_words, st.booleans(), st.lists(st.floats(0, 1), max_size=2),
                         st.dictionaries(st.sampled_from("abc"), st.integers(0, 3), max_size=2))
_non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
_bare_keys = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True)


def _keys(data):
    return sorted((s, k) for s, table in data.items() for k in table)


@st.composite
def broken_tables(draw, valid):
    """(a copy of the valid nested dict with one thing broken, the key the error must name)."""
    data = copy.deepcopy(valid)
    section, key = draw(st.sampled_from(_keys(data)))
    name = f"{section}.{key}"
    kind = draw(st.sampled_from(["missing key", "missing section", "not a table", "unknown key",
                                 "unknown section", "wrong type", "non-finite", "too large",
                                 "out of range"]))
    if kind == "missing key":
        del data[section][key]
    elif kind == "missing section":
        required = REQUIRED_SECTIONS + (("smooth",) if "backstepping" in data else ())
        section = draw(st.sampled_from(required))
        del data[section]
        name = section if section != "smooth" else "backstepping"  # [backstepping] needs [smooth]
    elif kind == "not a table":
        data[section] = draw(st.one_of(st.integers(-5, 5), _words, st.lists(st.integers(0, 3), max_size=2)))
        name = section
    elif kind == "unknown key":
        extra = draw(_bare_keys.filter(lambda k: k not in data[section]))
        data[section][extra] = draw(st.floats(0, 1))
        name = f"{section}.{extra}"
    elif kind == "unknown section":
        extra = draw(_bare_keys.filter(lambda k: k not in ("obstacle", "barrier", "target", "hybrid",
                                                           "smooth", "backstepping")))
        data[extra] = {"x": 1.0}
        name = extra
    elif kind == "wrong type":
        if isinstance(data[section][key], list):
            where = draw(st.integers(0, max(0, len(data[section][key]) - 1)))
            bad = draw(st.one_of(st.just("whole"), st.just("entry")))
            if bad == "whole" or not data[section][key]:
                data[section][key] = draw(st.one_of(st.floats(0, 1), _words, st.booleans()))
            else:
                data[section][key][where] = draw(st.one_of(_words, st.booleans(), st.lists(st.integers(), max_size=1)))
        else:
            data[section][key] = draw(_not_numbers)
    elif kind == "non-finite":
        if isinstance(data[section][key], list):
            data[section][key][draw(st.integers(0, len(data[section][key]) - 1))] = draw(_non_finite)
        else:
            data[section][key] = draw(_non_finite)
    elif kind == "too large":
        huge = draw(st.one_of(st.floats(1.000001e12, 1e308), st.integers(10 ** 12 + 1, 10 ** 400)))
        if isinstance(data[section][key], list):
            data[section][key][draw(st.integers(0, len(data[section][key]) - 1))] = huge
        else:
            data[section][key] = huge
    else:
        name = _out_of_range(draw, data, section, key)
    return data, name


def _out_of_range(draw, data, section, key):
    """Break a standing assumption of §IV through (section, key); return the key to be named."""
    if (section, key) in POINTS:
        if draw(st.booleans()):
            data[section][key] = [draw(st.floats(-1, 1)) for _ in range(draw(st.sampled_from([0, 1, 3])))]
            return f"{section}.{key}"
        # p_d strictly inside the obstacle grown by ε (moving p_o does the same to p_d)
        po, pd = data["obstacle"]["center"], data["target"]["destination"]
        r_bar = data["obstacle"]["radius"] + data["barrier"]["epsilon"]
        radius, angle = r_bar * draw(st.floats(0, 0.99)), draw(st.floats(-math.pi, math.pi))
        offset = [radius * math.cos(angle), radius * math.sin(angle)]
        if key == "destination":
            data[section][key] = [po[0] + offset[0], po[1] + offset[1]]
        else:
            data[section][key] = [pd[0] - offset[0], pd[1] - offset[1]]
        return "target.destination"
    if (section, key) == ("hybrid", "theta_set"):
        values = data[section][key]
        data[section][key] = [] if draw(st.booleans()) or not values else values + values[:1]
        return "hybrid.theta_set"
    if (section, key) == ("barrier", "r_s") and draw(st.booleans()):
        eps = data["barrier"]["epsilon"]
        r_d = math.dist(data["obstacle"]["center"], data["target"]["destination"]) - data["obstacle"]["radius"]
        data[section][key] = draw(st.one_of(st.floats(1e-9, eps), st.floats(r_d, 10 * r_d + 1)))
        return "barrier.r_s"
    data[section][key] = draw(st.one_of(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False),
                                        st.integers(-10, 0)))
    return f"{section}.{key}"


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(map(_toml_value, value)) + "]"
    return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"


def to_toml(data):
    """TOML text of a nested dict (top-level non-tables first, as TOML requires)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for section, table in data.items():
        if isinstance(table, dict):
            lines.append(f"[{section}]")
            lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items())
    return "\n".join(lines) + "\n"


def _require_clean_error(error, key, where):
    message = str(error)
    assert isinstance(error, ParameterError), f"{where}: {type(error).__name__}: {message}"
    assert error.key == key, f"{where}: the message names {error.key!r}, the broken key is {key!r}: {message}"
    assert message.startswith(f"{key}: ") and "\n" not in message, f"{where}: not one line naming {key!r}: {message!r}"


def _error(call):
    try:
        call()
    except Exception as exc:  # noqa: BLE001 - the point is to see which exception it is
        return exc
    return None


@given(data=st.data())
def test_broken_tables_name_the_key(synverify_params, data):
    """`parse_parameters`: a missing or ill-typed key, NaN/inf, a number beyond 10¹² in
    magnitude, a broken standing assumption
    (r_s ∉ (ε, r_d), p_d in the obstacle, Θ empty or repeated, a gain ≤ 0), an unknown key or
    section: a ParameterError naming the key."""
    broken, key = data.draw(broken_tables(synverify_params.to_toml_dict()), label="broken table")
    _require_clean_error(_error(lambda: parse_parameters(broken)), key, "parse_parameters")


@given(data=st.data())
def test_broken_files_name_the_key(synverify_params, tmp_path_factory, data):
    """`load_parameters` on the same breakages written as TOML (NaN and inf as TOML floats)."""
    broken, key = data.draw(broken_tables(synverify_params.to_toml_dict()), label="broken table")
    path = tmp_path_factory.getbasetemp() / "broken.toml"
    path.write_text(to_toml(broken), encoding="utf-8")
    _require_clean_error(_error(lambda: load_parameters(path)), key, f"load_parameters:\n{to_toml(broken)}")


@given(content=st.one_of(st.text(max_size=200), st.binary(max_size=200)))
def test_garbage_files_are_parameter_errors(tmp_path_factory, content):
    """`load_parameters` on arbitrary text or bytes: a one-line ParameterError, nothing else."""
    path = tmp_path_factory.getbasetemp() / "garbage.toml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    error = _error(lambda: load_parameters(path))
    assert isinstance(error, ParameterError), f"{type(error).__name__}: {error}"
    assert "\n" not in str(error) and error.key, repr(str(error))


@settings(max_examples=examples(0.05), deadline=None)
@given(data=st.data())
def test_cli_exits_2_with_one_line(synverify_params, tmp_path_factory, data):
    """`synverify verify FILE --budget quick` on a broken file: exit code 2, one line on stderr
    naming the key, nothing on stdout (README, exit codes)."""
    broken, key = data.draw(broken_tables(synverify_params.to_toml_dict()), label="broken table")
    path = tmp_path_factory.getbasetemp() / "cli.toml"
    path.write_text(to_toml(broken), encoding="utf-8")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["verify", str(path), "--budget", "quick"])
    assert code == 2, f"exit code {code}; stderr {err.getvalue()!r}"
    assert err.getvalue().count("\n") == 1 and f"error: {key}: " in err.getvalue(), repr(err.getvalue())
    assert out.getvalue() == "", repr(out.getvalue())
