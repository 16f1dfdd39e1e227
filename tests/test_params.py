"""Parameter files: presets, round trips, and every bad input ends in a ParameterError naming the key."""

import math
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
    del data["smooth"]
    with pytest.raises(ParameterError, match=r"^smooth: missing section"):
        parse_parameters(data)
    data = paper_dict()
    data["extra"] = {}
    with pytest.raises(ParameterError, match=r"^extra: unknown section"):
        parse_parameters(data)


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
