"""The command line: exit codes, one-line errors, the JSON certificate.

One exit code means one thing: 0 passed/proved, 1 falsified, 3 inconclusive, 2 a user mistake
(exactly one stderr line naming the key or option, checked before any work), 4 a bug in
synverify (a line saying so and the traceback).
"""

import json
import os
import subprocess
import sys

import pytest

from synverify.cli import INTERNAL_ERROR, main
from synverify.navigation.params import preset


def toml_text(data):
    """TOML text of a parameter dict (as ``NavigationParameters.to_toml_dict`` gives it)."""
    def value(v):
        return "[" + ", ".join(map(value, v)) + "]" if isinstance(v, (list, tuple)) else repr(v)
    return "\n".join(f"[{s}]\n" + "\n".join(f"{k} = {value(v)}" for k, v in t.items())
                     for s, t in data.items()) + "\n"


def design_file(tmp_path, name="design.toml", drop=(), **changes):
    """The paper preset as a file, without the sections ``drop``, with ``section__key=value``."""
    data = preset("paper").to_toml_dict()
    for section in drop:
        del data[section]
    for dotted, v in changes.items():
        section, key = dotted.split("__")
        data[section][key] = v
    path = tmp_path / name
    path.write_text(toml_text(data))
    return path


def forbid_work(monkeypatch):
    """Certifying or simulating fails the test: bad input must be refused before any work."""
    import synverify.navigation.runs as runs
    import synverify.simulation.closed_loop as closed_loop
    import synverify.verify as verify

    for module, name in ((verify, "certify"), (runs, "run_controller"), (closed_loop, "simulate")):
        monkeypatch.setattr(module, name, lambda *a, **k: pytest.fail("work started"))


def run(capsys, argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_usage_error(code, out, err, name):
    """Exit 2, nothing on stdout, one stderr line ``synverify: error: <name>: …``."""
    assert code == 2, (code, err)
    assert err.count("\n") == 1 and err.endswith("\n"), repr(err)
    assert err.startswith(f"synverify: error: {name}: "), repr(err)
    assert "Traceback" not in err and "usage:" not in err and out == "", (out, err)


def test_verify_paper_hybrid_only_exits_0(tmp_path, capsys):
    path = tmp_path / "cert.json"
    code = main(["verify", "--preset", "paper", "--budget", "quick", "--controller", "hybrid",
                 "--json", str(path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "C4   proved" in out and "T    proved" in out
    data = json.loads(path.read_text())
    assert list(data["quadruples"]) == ["hybrid"] and data["exit_code"] == 0


def test_engine_only_leaves_the_analytic_arguments_out_and_says_so(tmp_path, capsys,
                                                                 two_obstacles_engine_json):
    """--engine-only: no verdict rests on the hand-written arguments of the instance, the
    certificate says so, and a design rebuilt from it (recheck, report) is rebuilt the same way.
    (The session's two-obstacles certificate, ``verify --engine-only --json``.)"""
    from synverify.certificate import design_of

    path = two_obstacles_engine_json
    data = json.loads(path.read_text())
    assert data["analytic_arguments"] is False
    conditions = data["quadruples"]["hybrid"]["conditions"]
    assert not any("analytic argument" in r["method"] for r in conditions.values())
    assert design_of(data).proofs is False and design_of({**data, "analytic_arguments": True}).proofs
    code, out, err = run(capsys, ["report", "--preset", "paper", "--certificate", path, "--engine-only",
                                  "--out", tmp_path / "r"])
    assert_usage_error(code, out, err, "--engine-only")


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
    code, out, err = run(capsys, ["verify", "--preset", "moon"])
    assert_usage_error(code, out, err, "--preset")
    assert "circle, fig2, paper, torus-6d, two-obstacles" in err and "(got 'moon')" in err


def test_backstepping_needs_its_section(tmp_path, capsys):
    path = design_file(tmp_path, "nob.toml", drop=("backstepping",))
    code, out, err = run(capsys, ["verify", path, "--controller", "backstepping", "--budget", "quick"])
    assert_usage_error(code, out, err, "--controller")
    assert "no [backstepping] section" in err


# --- errors tree: user mistakes exit 2, bugs exit 4 ----------------------------------------

def test_an_internal_failure_is_a_bug_not_a_user_error(monkeypatch, capsys):
    import synverify.verify as verify

    def broken(*args, **kwargs):
        raise ValueError("a bug deep inside")

    monkeypatch.setattr(verify, "certify", broken)
    code, out, err = run(capsys, ["verify", "--preset", "paper", "--budget", "quick"])
    assert code == 4
    assert err.splitlines()[0] == INTERNAL_ERROR
    assert "Traceback (most recent call last)" in err and "ValueError: a bug deep inside" in err


def test_a_bug_in_simulate_is_exit_4(monkeypatch, capsys):
    import synverify.navigation.runs as runs

    monkeypatch.setattr(runs, "run_controller", lambda *a, **k: 1 / 0)
    code, out, err = run(capsys, ["simulate", "--preset", "paper", "--x0", "12,0", "--T", "1"])
    assert code == 4 and err.splitlines()[0] == INTERNAL_ERROR and "ZeroDivisionError" in err


def test_budget_error_is_the_projects_own_type():
    from synverify.errors import ParameterError, SynverifyError
    from synverify.search.budget import budget

    with pytest.raises(ParameterError, match=r"^budget: unknown budget; choose one of quick") as info:
        budget("fast")
    assert isinstance(info.value, SynverifyError) and isinstance(info.value, ValueError)


# --- optional sections: checked before any work ----------------------------------------------

@pytest.mark.parametrize("command,controller,drop", [
    ("verify", "smooth", ("smooth", "backstepping")),
    ("verify", "both", ("smooth", "backstepping")),
    ("verify", "all", ("smooth", "backstepping")),
    ("verify", "all", ("backstepping",)),
    ("simulate", "smooth", ("smooth", "backstepping")),
    ("simulate", "backstepping", ("backstepping",)),
])
def test_missing_section_is_refused_before_any_work(tmp_path, capsys, monkeypatch, command, controller, drop):
    forbid_work(monkeypatch)
    path = design_file(tmp_path, drop=drop)
    out_dir = tmp_path / "sim"
    extra = ["--out", out_dir] if command == "simulate" else ["--budget", "quick"]
    code, out, err = run(capsys, [command, path, "--controller", controller, *extra])
    assert_usage_error(code, out, err, "--controller")
    assert f"(got '{controller}')" in err and not out_dir.exists()


def test_simulate_all_runs_the_controllers_the_file_defines(tmp_path, capsys):
    path = design_file(tmp_path, drop=("backstepping",))
    out_dir, summary = tmp_path / "sim", tmp_path / "sim.json"
    code, out, err = run(capsys, ["simulate", path, "--x0", "12,0", "--T", "2", "--out", out_dir,
                                  "--json", summary])
    assert code == 0, err
    runs = json.loads(summary.read_text())["runs"]
    assert [r["controller"] for r in runs] == ["hybrid", "smooth", "nonhybrid"]
    assert (out_dir / "hybrid_12_0.csv").exists() and "Backstepping" not in out


def test_verify_hybrid_does_not_need_the_smooth_section(tmp_path, capsys):
    path = design_file(tmp_path, drop=("smooth", "backstepping"))
    code, out, err = run(capsys, ["verify", path, "--budget", "quick", "--no-simulate"])
    assert code == 0, err
    assert "hybrid quadruple" in out and "smooth quadruple" not in out


# --- designs the loader accepts do not crash ---------------------------------------------------

@pytest.mark.parametrize("change", [
    {"obstacle__radius": 1e-3},
    {"barrier__rho": 1e-3},
    {"barrier__r_s": 0.1 * (1 + 1e-6)},
    {"obstacle__center": [0.0, 500.0]},
], ids=["tiny-radius", "tiny-rho", "r_s-just-above-epsilon", "far-obstacle"])
def test_extreme_but_valid_designs_get_a_verdict(tmp_path, capsys, change):
    path = design_file(tmp_path, **change)
    code, out, err = run(capsys, ["verify", path, "--budget", "quick", "--no-simulate",
                                  "--controller", "hybrid"])
    assert code in (0, 1, 3), err
    assert "Traceback" not in err and "result:" in out


# --- bad input: one line, exit 2, before any work -------------------------------------------

@pytest.mark.parametrize("argv,name", [
    (["verify", "--preset", ""], "--preset"),
    (["verify", "a\x00b.toml"], "file"),
    (["verify", "--preset", "paper", "--budget", "fast"], "--budget"),
    (["verify", "--preset", "paper", "--seed", "-1"], "--seed"),
    (["verify", "--preset", "paper", "--seed", "１"], "--seed"),
    (["verify", "--preset", "paper", "--frobnicate"], "--frobnicate"),
    (["verify", "--preset", "paper", "--jsn", "x.json"], "--jsn"),
    (["verify"], "file"),
    ([], "command"),
    (["verfy"], "command"),
    (["simulate", "--preset", "paper", "--x0", "１２,0"], "--x0"),
    (["simulate", "--preset", "paper", "--x0", "12,0,1"], "--x0"),
    (["simulate", "--preset", "paper", "--x0", "nan,0"], "--x0"),
    (["simulate", "--preset", "paper", "--T", "0"], "--T"),
    (["simulate", "--preset", "paper", "--T", "inf"], "--T"),
    (["simulate", "--preset", "paper", "--T", "２００"], "--T"),
    (["simulate", "--preset", "paper", "--J", "-1"], "--J"),
    (["simulate", "--preset", "paper", "--J", "1.5"], "--J"),
    (["simulate", "--preset", "paper", "--T"], "--T"),
])
def test_bad_options_are_one_line(capsys, monkeypatch, argv, name):
    forbid_work(monkeypatch)
    code, out, err = run(capsys, argv)
    assert_usage_error(code, out, err, name)


def test_x0_in_the_obstacle_is_refused_before_any_run(capsys, monkeypatch):
    import synverify.navigation.runs as runs

    monkeypatch.setattr(runs, "run_controller", lambda *a, **k: pytest.fail("a run started"))
    code, out, err = run(capsys, ["simulate", "--preset", "paper", "--x0", "12,0", "--x0", "0,5"])
    assert_usage_error(code, out, err, "--x0")
    assert "free space" in err and "(got '0,5')" in err


@pytest.mark.parametrize("mutate,name", [
    (lambda t: t.replace("k_p = 12.0", "k_p = 1" + "0" * 400), "hybrid.k_p"),
    (lambda t: t.replace("k_p = 12.0", "k_p = 1e308"), "hybrid.k_p"),
    (lambda t: t.replace("theta_set = [0.2]", "theta_set = [1e308]"), "hybrid.theta_set"),
    (lambda t: t.replace("center = [0.0, 5.0]", "center = [0.0, 1e308]"), "obstacle.center"),
    (lambda t: t.replace("theta_set = [0.2]", "theta_set = " + "[" * 500 + "0.2" + "]" * 500), "file"),
    (lambda t: t.replace("theta_set", "thetaset"), "hybrid.thetaset"),
])
def test_bad_files_are_one_line(tmp_path, capsys, mutate, name):
    path = tmp_path / "bad.toml"
    path.write_text(mutate(toml_text(preset("paper").to_toml_dict())))
    code, out, err = run(capsys, ["verify", path, "--budget", "quick", "--no-simulate"])
    assert_usage_error(code, out, err, name)
    if name == "hybrid.thetaset":
        assert err == "synverify: error: hybrid.thetaset: unknown key; did you mean theta_set?\n"


def test_outputs_are_checked_writable_before_any_work(tmp_path, capsys, monkeypatch):
    forbid_work(monkeypatch)
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    design = design_file(tmp_path)
    before = design.read_text()
    for argv, name in [
        (["verify", "--preset", "paper", "--json", a_file / "cert.json"], "--json"),
        (["verify", "--preset", "paper", "--json", tmp_path], "--json"),
        (["verify", "--preset", "paper", "--json", fifo], "--json"),
        (["verify", "--preset", "paper", "--json", "/proc/synverify-no-such-dir/cert.json"], "--json"),
        (["simulate", "--preset", "paper", "--out", a_file], "--out"),
        (["simulate", "--preset", "paper", "--out", a_file / "sub"], "--out"),
        (["simulate", "--preset", "paper", "--json", a_file / "x" / "sim.json"], "--json"),
        (["verify", design, "--json", design], "--json"),
        (["simulate", design, "--json", design.parent / "." / design.name], "--json"),
    ]:
        code, out, err = run(capsys, argv)
        assert_usage_error(code, out, err, name)
    assert a_file.read_text() == "x" and design.read_text() == before


def test_a_fifo_is_refused_not_read(tmp_path, capsys):
    fifo = tmp_path / "design.toml"
    os.mkfifo(fifo)  # no writer: opening it for reading the ordinary way would block forever
    code, out, err = run(capsys, ["verify", fifo, "--budget", "quick"])
    assert_usage_error(code, out, err, "file")
    assert "regular file" in err


# --- help and version --------------------------------------------------------------------------

def test_help_documents_exit_codes_budget_and_controller(capsys):
    assert main(["--help"]) == 0
    top = capsys.readouterr().out
    assert "exit codes:" in top and "4  internal error" in top and "2  bad input" in top
    assert main(["verify", "--help"]) == 0
    text = capsys.readouterr().out.split("options:")[1]
    budget_help = text.split("--budget NAME")[1].split("--controller")[0]
    controller_help = text.split("--controller NAME")[1].split("--no-simulate")[0]
    assert "quick" in budget_help and "thorough" in budget_help and "samples" in budget_help
    assert "backstepping" in controller_help and "[smooth]" in controller_help
    assert main(["simulate", "--help"]) == 0
    assert "nonhybrid" in capsys.readouterr().out


HEAVY = ("numpy", "scipy", "sympy", "matplotlib", "flint", "hypothesis")


@pytest.mark.parametrize("flag", ["--version", "--help"])
def test_version_and_help_import_nothing_heavy(flag):
    """(How fast they are: benchmarks/bench_startup.py.)"""
    code = (f"import sys; from synverify.cli import main; code = main([{flag!r}]); "
            f"heavy = [m for m in {HEAVY!r} if m in sys.modules]; "
            "assert code == 0 and not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("module", ["synverify", "synverify.cli"])
def test_python_m_runs_the_command(module):
    """``python -m synverify`` and ``python -m synverify.cli`` are the ``synverify`` command: its
    output, its exit codes (2 and one line for a mistake)."""
    import synverify

    done = subprocess.run([sys.executable, "-m", module, "--version"], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == f"synverify {synverify.__version__}"
    done = subprocess.run([sys.executable, "-m", module, "verfy"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("synverify: error: command: ")

def test_one_line_contract_in_a_real_process(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(toml_text(preset("paper").to_toml_dict()).replace("k_p = 12.0", "k_p = 1e308"))
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    for argv, name in [
        (["verify", bad], "hybrid.k_p"),
        (["verify", fifo], "file"),
        (["verify", "--preset", "paper", "--budget", "fast"], "--budget"),
        (["simulate", "--preset", "paper", "--x0", "１２,0"], "--x0"),
        (["verify", "--preset", "paper", "--what"], "--what"),
    ]:
        done = subprocess.run([sys.executable, "-m", "synverify.cli", *map(str, argv)],
                              capture_output=True, text=True, timeout=30)
        assert done.returncode == 2, done.stderr
        assert done.stderr.count("\n") == 1 and done.stderr.startswith(f"synverify: error: {name}: ")
        assert done.stdout == ""


def test_default_starts_inside_a_large_obstacle_are_left_out(tmp_path, capsys):
    path = design_file(tmp_path, obstacle__center=[0.0, 25.0], obstacle__radius=20.0)
    code, out, err = run(capsys, ["simulate", path, "--controller", "hybrid", "--T", "1"])
    assert code == 0, err
    assert "note: default start (0, 32) lies in the obstacle" in out and "(12.0, 0.0)" in out
    path = design_file(tmp_path, "huge.toml", obstacle__center=[10.0, 0.0], obstacle__radius=8.0)
    code, out, err = run(capsys, ["simulate", path, "--controller", "hybrid", "--T", "1"])
    assert_usage_error(code, out, err, "--x0")
    assert "no default start lies in the free space" in err


def test_the_command_leaves_fast_with_everything_written_and_cleaned_up(tmp_path):
    """The console command (`run`) freezes the collector's objects and exits: the exit handlers
    ran (the temporary hypothesis directory of a --no-cache run is gone), the piped output is whole
    and the certificate is complete JSON; the exit code is main's."""
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    out = tmp_path / "certificate.json"
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_STORAGE_DIRECTORY"}
    env["TMPDIR"] = str(temporary)
    done = subprocess.run([sys.executable, "-m", "synverify.cli", "verify", "--preset", "paper",
                           "--controller", "hybrid", "--budget", "quick", "--no-simulate", "--no-cache",
                           "--json", str(out)], capture_output=True, text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.rstrip().splitlines()[-1] == f"certificate written to {out}"
    assert "result: every condition passed or proved (exit 0)" in done.stdout
    assert json.loads(out.read_text())["exit_code"] == 0
    assert not list(temporary.glob("synverify-hypothesis-*"))


@pytest.mark.parametrize("buffered", [True, False])
def test_a_closed_output_pipe_is_exit_141_without_a_traceback(buffered):
    """Output to a pipe whose reader left: exit 141 and nothing on stderr, whether the write
    fails in a print (unbuffered) or at the final flush (buffered)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    done = subprocess.Popen([sys.executable, "-m", "synverify.cli", "simulate", "--preset", "paper",
                             "--controller", "hybrid", "--x0", "0,12", "--T", "1"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    done.stdout.close()  # before the command writes: its reader is gone
    assert done.wait(timeout=120) == 141
    assert done.stderr.read() == ""


def test_report_refuses_a_certificate_whose_exit_code_is_not_its_verdicts(tmp_path, paper_certificate):
    """A certificate edited to exit 0 while a condition is falsified: report says so in one line
    (exit 2) instead of printing "every condition passed"."""
    data = paper_certificate.to_json()
    assert data["exit_code"] == 1  # smooth T is falsified
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps({**data, "exit_code": 0}))
    code = main(["report", "--preset", "paper", "--certificate", str(edited), "--out", str(tmp_path / "out")])
    assert code == 2
    garbled = json.loads(json.dumps(data))
    garbled["quadruples"]["hybrid"]["conditions"]["C3"]["status"] = "probably"  # no verdict
    edited.write_text(json.dumps(garbled))
    code = main(["report", "--preset", "paper", "--certificate", str(edited), "--out", str(tmp_path / "out")])
    assert code == 2


def test_the_command_waits_for_a_thread_the_interpreter_would_wait_for(tmp_path):
    """run() waits for the non-daemon threads, as any exit does: one that a design module
    started still finishes (here: writes its file) before the process ends."""
    done_file = tmp_path / "done.txt"
    code = ("import sys, threading, time\n"
            "import synverify.cli as cli\n"
            "def late():\n"
            f"    time.sleep(0.5); open({str(done_file)!r}, 'w').write('finished')\n"
            "real = cli.main\n"
            "def main():\n"
            "    threading.Thread(target=late).start()\n"
            "    return real(['--version'])\n"
            "cli.main = main\n"
            "cli.run()\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done_file.read_text() == "finished"
