"""The command line: exit codes, one-line errors, the JSON certificate."""

import json

import pytest

from synverify.cli import main


def test_verify_paper_hybrid_only_exits_0(tmp_path, capsys):
    path = tmp_path / "cert.json"
    code = main(["verify", "--preset", "paper", "--budget", "quick", "--controller", "hybrid",
                 "--json", str(path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "C4   proved" in out and "T    proved" in out
    data = json.loads(path.read_text())
    assert list(data["quadruples"]) == ["hybrid"] and data["exit_code"] == 0


@pytest.mark.parametrize("content,pattern", [
    ("[obstacle\n", "is not valid TOML"),
    ("[obstacle]\ncenter = [0.0, 5.0]\n", "barrier: missing section"),
])
def test_bad_file_exits_2_with_one_line(tmp_path, capsys, content, pattern):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    code = main(["verify", str(path), "--budget", "quick"])
    captured = capsys.readouterr()
    assert code == 2
    assert pattern in captured.err and captured.err.count("\n") == 1
    assert "Traceback" not in captured.err and captured.out == ""


def test_unknown_preset_exits_2(capsys):
    assert main(["verify", "--preset", "moon"]) == 2
    assert "unknown preset" in capsys.readouterr().err


def test_backstepping_needs_its_section(tmp_path, capsys):
    from synverify.navigation.params import preset

    data = preset("paper").to_toml_dict()
    del data["backstepping"]
    text = "\n".join(f"[{s}]\n" + "\n".join(f"{k} = {list(v) if isinstance(v, (list, tuple)) else v}"
                                            for k, v in t.items()) for s, t in data.items())
    path = tmp_path / "nob.toml"
    path.write_text(text)
    assert main(["verify", str(path), "--controller", "backstepping", "--budget", "quick"]) == 2
    assert "no [backstepping] section" in capsys.readouterr().err
