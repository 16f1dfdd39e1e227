"""Parameter files: presets, round trips, and every bad input ends in a ParameterError naming the key."""

import math
import os
import tomllib

import pytest

from synverify.errors import ParameterError
from synverify.navigation.params import load_parameters, parse_parameters, preset


def paper_dict():
    return preset("paper").to_toml_dict()


def test_paper_preset_matches_section_IV_C():
    p = preset("paper")
    assert p.obstacle_center == (0.0, 5.0) and p.obstacle_radius == 2.0
    assert (p.epsilon, p.r_s, p.rho) == (0.1, 0.5, 15.0)
    assert p.theta_set == (0.2,) and p.gamma_theta == 2.0264 and p.k_p == 12.0
    assert (p.k_theta, p.delta, p.gamma_s, p.delta_s, p.k_eta) == (0.02, 0.0365, 0.0659, 0.0036, 100.0)
    assert p.r_d == pytest.approx(3.0)


def test_fig2_preset_has_the_caption_data():
    p = preset("fig2")
    assert (p.r_s, p.rho, p.obstacle_center, p.obstacle_radius, p.destination) == (1.0, 16.0, (4.0, 0.0), 1.0, (0.0, 0.0))



def test_file_round_trip(tmp_path):
    text = "\n".join(f"[{section}]\n" + "\n".join(f"{k} = {v!r}" for k, v in table.items())
                     for section, table in paper_dict().items())
    path = tmp_path / "design.toml"
    path.write_text(text.replace("(", "[").replace(")", "]"))
    assert load_parameters(path) == preset("paper")


def broken(section, key, value):
    data = paper_dict()
    if value is KeyError:
        del data[section][key]
    else:
        data[section][key] = value
    return data


@pytest.mark.parametrize("section,key,value,pattern", [
    ("barrier", "rho", KeyError, r"barrier\.rho: missing key"),
    ("hybrid", "k_p", "twelve", r"hybrid\.k_p: must be a number"),
    ("hybrid", "k_p", True, r"hybrid\.k_p: must be a number"),
    ("hybrid", "delta", math.nan, r"hybrid\.delta: must be finite"),
    ("smooth", "k_eta", math.inf, r"smooth\.k_eta: must be finite"),
    ("hybrid", "k_theta", 0.0, r"hybrid\.k_theta: must be > 0"),
    ("smooth", "gamma_s", -1.0, r"smooth\.gamma_s: must be > 0"),
    ("hybrid", "theta_set", [], r"hybrid\.theta_set: must be a non-empty"),
    ("hybrid", "theta_set", [0.2, 0.2], r"hybrid\.theta_set: must not repeat"),
    ("obstacle", "center", [0.0], r"obstacle\.center: must have exactly 2"),
    ("barrier", "r_s", 0.05, r"barrier\.r_s: must lie in \(ε, r_d\)"),
    ("barrier", "r_s", 3.5, r"barrier\.r_s: must lie in \(ε, r_d\)"),
    ("target", "destination", [0.0, 4.0], r"target\.destination: p_d must lie in the free space"),
    ("hybrid", "colour", 1.0, r"hybrid\.colour: unknown key"),
])
def test_bad_values_name_the_key(section, key, value, pattern):
    with pytest.raises(ParameterError, match=pattern):
        parse_parameters(broken(section, key, value))


def test_breaking_lemma_3_is_not_an_input_error():
    data = broken("hybrid", "gamma_theta", 10.0)
    data["hybrid"]["theta_set"] = [4.0]
    assert parse_parameters(data).gamma_theta == 10.0


def test_garbage_file_is_a_parameter_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[obstacle\ncenter = ")
    with pytest.raises(ParameterError, match="is not valid TOML"):
        load_parameters(path)
    with pytest.raises(ParameterError, match="cannot read"):
        load_parameters(tmp_path / "missing.toml")


def test_missing_section_and_unknown_section():
    data = paper_dict()
    del data["hybrid"]
    with pytest.raises(ParameterError, match=r"^hybrid: missing section"):
        parse_parameters(data)
    data = paper_dict()
    data["extra"] = {}
    with pytest.raises(ParameterError, match=r"^extra: unknown section"):
        parse_parameters(data)


def test_smooth_section_is_optional():
    data = paper_dict()
    del data["smooth"], data["backstepping"]
    p = parse_parameters(data)
    assert not p.has_smooth and not p.has_backstepping
    assert (p.gamma_s, p.k_eta, p.delta_s) == (None, None, None)
    assert "smooth" not in p.to_toml_dict() and "backstepping" not in p.to_toml_dict()
    assert parse_parameters(p.to_toml_dict()) == p
    assert preset("paper").has_smooth and preset("paper").has_section("smooth")
    assert not p.has_section("smooth") and p.has_section("hybrid")


def test_backstepping_needs_smooth():
    data = paper_dict()
    del data["smooth"]
    with pytest.raises(ParameterError, match=r"^backstepping: needs a \[smooth\] section"):
        parse_parameters(data)


def test_misspelled_key_is_unknown_not_missing():
    data = paper_dict()
    data["hybrid"]["thetaset"] = data["hybrid"].pop("theta_set")
    with pytest.raises(ParameterError) as info:
        parse_parameters(data)
    assert str(info.value) == "hybrid.thetaset: unknown key; did you mean theta_set?"
    data = paper_dict()
    data["hybird"] = data.pop("hybrid")
    with pytest.raises(ParameterError, match=r"^hybird: unknown section; did you mean hybrid\?$"):
        parse_parameters(data)
    data = paper_dict()
    data["hybrid"]["gamma_s"] = 1.0
    with pytest.raises(ParameterError, match=r"^hybrid\.gamma_s: unknown key; gamma_s belongs in \[smooth\]$"):
        parse_parameters(data)


@pytest.mark.parametrize("section,key,value", [
    ("hybrid", "k_p", 10 ** 400),
    ("hybrid", "k_p", 1e308),
    ("hybrid", "k_p", 1e13),
    ("hybrid", "theta_set", [0.2, 1e308]),
    ("obstacle", "center", [0.0, -1e308]),
    ("target", "destination", [-10 ** 30, 0]),
])
def test_numbers_beyond_1e12_name_the_key(section, key, value):
    with pytest.raises(ParameterError, match=rf"^{section}\.{key}: (every entry )?must be at most 1e12 "
                                             r"in magnitude .*\(got .{1,80}\)$"):
        parse_parameters(broken(section, key, value))


def test_extreme_but_valid_values_are_accepted():
    assert parse_parameters(broken("hybrid", "k_p", 10 ** 12)).k_p == 1e12
    assert parse_parameters(broken("obstacle", "radius", 1e-3)).obstacle_radius == 1e-3
    assert parse_parameters(broken("barrier", "r_s", 0.1 * (1 + 1e-6))).r_s > 0.1
    assert parse_parameters(broken("obstacle", "center", [0, 500])).obstacle_center == (0.0, 500.0)


def test_file_rules(tmp_path):
    with pytest.raises(ParameterError, match=r"^file: must not contain a NUL byte"):
        load_parameters("a\x00b.toml")
    with pytest.raises(ParameterError, match=r"^file: must be a regular file"):
        load_parameters(tmp_path)
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(ParameterError, match=r"^file: must be a regular file"):
        load_parameters(fifo)  # a FIFO with no writer: refused at once, never a hang
    deep = tmp_path / "deep.toml"
    deep.write_text("[hybrid]\ntheta_set = " + "[" * 500 + "0.2" + "]" * 500 + "\n")
    with pytest.raises(ParameterError, match=r"^file: .*nested too deeply"):
        load_parameters(deep)
    huge = tmp_path / "huge.toml"
    huge.write_text("[hybrid]\nk_p = 1" + "0" * 5000 + "\n")
    with pytest.raises(ParameterError, match=r"^file: "):
        load_parameters(huge)


def test_unknown_preset():
    with pytest.raises(ParameterError, match="unknown preset"):
        preset("nope")


def test_nan_literal_in_toml_is_rejected(tmp_path):
    text = (tmp_path / "x.toml")
    body = [f"[{s}]\n" + "\n".join(f"{k} = {v!r}".replace("(", "[").replace(")", "]") for k, v in t.items())
            for s, t in paper_dict().items()]
    text.write_text("\n".join(body).replace("rho = 15.0", "rho = nan"))
    assert tomllib.loads(text.read_text())["barrier"]["rho"] != 15.0
    with pytest.raises(ParameterError, match=r"barrier\.rho: must be finite"):
        load_parameters(text)


def test_plugin_skips_a_construction_whose_section_is_absent(tmp_path):
    """`pytest properties --synverify-config FILE` on a file without [backstepping]: the
    backstepping case of a construction property is skipped with the reason, not failed."""
    import subprocess
    import sys
    from pathlib import Path

    from synverify.pytest_plugin import quadruple_or_skip
    from synverify.navigation.design import build_design

    data = paper_dict()
    del data["backstepping"]
    body = "\n".join(f"[{s}]\n" + "\n".join(f"{k} = {list(v) if isinstance(v, (list, tuple)) else v!r}"
                                            for k, v in t.items()) for s, t in data.items())
    path = tmp_path / "nob.toml"
    path.write_text(body + "\n")
    design = build_design(parse_parameters(data), proofs=False)
    assert quadruple_or_skip(design, "smooth") is design.smooth
    with pytest.raises(pytest.skip.Exception, match=r"no \[backstepping\] section"):
        quadruple_or_skip(design, "backstepping")
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider",
                           "properties/test_lemmas.py::test_constructed_gap_loses_at_most_gamma_s_c_k",
                           "--synverify-config", str(path)], cwd=root, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout[-3000:]
    assert "1 passed, 1 skipped" in done.stdout and "no [backstepping] section" in done.stdout
