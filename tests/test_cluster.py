"""The proof engine on Dask (synverify.cluster): the same certificate in this process and on a
local cluster of 1 and 2 workers, a worker killed mid-run changes nothing, and recheck accepts
a certificate computed on a cluster. The six-coordinate torus-6d preset is the design (its Ψ
paving is the one docs/cluster.md measures); the quick budget cuts its Ψ paving, so the rule
that splits the budget over tasks is what is compared, not only a complete tree.

Everything that starts Dask runs in a child process: a Dask client leaves threads behind in its
process, beside which synverify.simulation.pool no longer forks (tests/test_pool.py would run on
this xdist worker without its workers)."""

import contextlib
import io
import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from synverify.cli import main
from synverify.search.budget import budget

pytestmark = [pytest.mark.slow, pytest.mark.e2e, pytest.mark.xdist_group("cluster")]

UNTIMED = ("seconds", "timings", "created")
"""What may differ between two runs of one verification: how long it took, and when."""

RUNNERS = {"here": [], "1 worker": ["--scheduler", "local", "--workers", "1"],
           "2 workers": ["--scheduler", "local", "--workers", "2"]}


def untimed(data):
    if isinstance(data, dict):
        return {k: untimed(v) for k, v in data.items() if k not in UNTIMED}
    if isinstance(data, list):
        return [untimed(v) for v in data]
    return data


def python(*args, timeout=600):
    """``python ARGS`` in a child process: (exit code, stdout, stderr)."""
    done = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=timeout)
    return done.returncode, done.stdout, done.stderr


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``synverify verify --preset torus-6d --budget quick --no-simulate --json …`` in this
    process (``main``) and on local clusters of 1 and 2 workers (child processes):
    {runner: (data, path, stdout)}."""
    folder = tmp_path_factory.mktemp("cluster")
    out = {}
    for name, options in RUNNERS.items():
        path = folder / f"{name.replace(' ', '-')}.json"
        argv = ["verify", "--preset", "torus-6d", "--budget", "quick", "--no-simulate", "--json", str(path),
                *options]
        if options:  # Dask only in a child process (the module's docstring)
            code, stdout, stderr = python("-m", "synverify", *argv)
        else:
            printed, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(err):
                code = main(argv)
            stdout, stderr = printed.getvalue(), err.getvalue()
        assert code == 3, stdout + stderr        # Ψ, C2, C4 inconclusive at quick (proved at standard)
        out[name] = json.loads(path.read_text()), path, stdout
    return out


@pytest.mark.parametrize("name", ["1 worker", "2 workers"])
def test_the_certificate_is_the_same_on_a_local_cluster(runs, name):
    data, _, stdout = runs[name]
    assert f"the pavings ran on a Dask local cluster of {name.split()[0]} processes" in stdout, stdout
    here = untimed(runs["here"][0])
    assert untimed(data) == here
    psi = here["quadruples"]["hybrid"]["critical_set"]["interval_engine"]
    assert psi["stopped"] == "box budget reached" and psi["boxes_evaluated"] == budget("quick").proof_boxes


def test_recheck_accepts_a_certificate_computed_on_a_cluster(runs):
    code, stdout, stderr = python("-m", "synverify", "recheck", str(runs["2 workers"][1]))
    assert code == 0, stdout + stderr


def test_the_quick_lower_bound_counts_an_angle_once(runs):
    """torus-6d has 2³ − 1 = 7 undesired critical points (x ∈ {0, π}³ ∖ {0}, θ = 0: the module's
    docstring). At quick Ψ is the searched lower bound, whose points come from root finders:
    x₂ = −π and x₂ = 3.1415926535897896 (a float just below π) are one angle, counted once."""
    points = runs["here"][0]["quadruples"]["hybrid"]["critical_set"]["critical_points"]
    undesired = [p["point"] for p in points if not p["desired"]]
    assert len(undesired) == 7, undesired
    assert sorted(round(abs(p[f"x{i}"]) / np.pi) for p in undesired for i in (1, 2, 3)).count(1) == 12


KILL = textwrap.dedent('''
    import os, signal
    import numpy as np
    from synverify import cluster
    from synverify.checks.critical import _zeros_in_box
    from synverify.proof import krawczyk
    from synverify.registry import preset_design
    from synverify.search.budget import budget

    if __name__ == "__main__":
        krawczyk.TASK = 256          # many waves of several tasks
        q = preset_design("torus-6d").hybrid
        alone = _zeros_in_box(q, budget("standard"))
        killed, original = [], cluster.Runner.map

        def map_killing_a_worker(self, fn, tasks, *args, **kwargs):
            if self.distributed and not killed:
                pid = sorted(self.connect().run(os.getpid).values())[0]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            return original(self, fn, tasks, *args, **kwargs)

        cluster.Runner.map = map_killing_a_worker
        runner = cluster.Runner(cluster.LOCAL, workers=2)
        try:
            with cluster.using(runner):
                found = _zeros_in_box(q, budget("standard"))
        finally:
            runner.close()
        summary = lambda zeros: {k: v for k, v in zeros.summary().items() if k != "seconds"}
        same = summary(found) == summary(alone) and len(found.enclosures) == len(alone.enclosures) and all(
            np.array_equal(a, c) and np.array_equal(b, d) for (a, b), (c, d) in zip(found.enclosures, alone.enclosures))
        print("killed", len(killed), "complete", found.complete, "same", same, summary(found), summary(alone))
''')


def test_a_worker_killed_mid_run_changes_nothing(tmp_path):
    """Tasks of 256 boxes, so the search has many waves of several tasks; a worker is killed
    (SIGKILL) as the first wave that goes to the cluster starts: Dask runs its tasks again and
    the search is box for box the one of this process."""
    script = tmp_path / "kill.py"
    script.write_text(KILL, encoding="utf-8")
    code, stdout, stderr = python(str(script))
    assert code == 0, stdout + stderr[-3000:]
    assert "killed 1 complete True same True" in stdout, stdout


FAILING_TASK = textwrap.dedent('''
    from synverify import cluster

    def fails(shared, task):
        if task == 2:
            raise ValueError("task 2 fails")
        return task

    if __name__ == "__main__":
        runner = cluster.Runner(cluster.LOCAL, workers=1)
        try:
            runner.map(fails, [1, 2, 3], shared="system", stop=lambda: False)
            print("no error")
        except ValueError as error:
            print("raised", error)
        finally:
            runner.close()
''')


def test_a_task_that_fails_on_a_worker_raises_and_is_never_a_task_left_undone(tmp_path):
    """The engine reads a task map returned None as a box the safety stop left undecided; a
    task that raised on a worker must be the error it is (an internal failure), not that."""
    script = tmp_path / "fails.py"
    script.write_text(FAILING_TASK, encoding="utf-8")
    code, stdout, stderr = python(str(script))
    assert code == 0 and "raised task 2 fails" in stdout, stdout + stderr[-3000:]


def test_a_scheduler_nobody_answers_at_is_one_line():
    code, _, err = python("-c", "import sys; from synverify import cluster; from synverify.cli import main; "
                          "cluster.CONNECT_TIMEOUT = '1s'; sys.exit(main(['verify', '--preset', 'torus-6d', "
                          "'--budget', 'quick', '--scheduler', 'tcp://127.0.0.1:9']))")
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith("synverify: error: --scheduler") and "cannot reach a Dask scheduler" in err, err


def test_workers_without_a_local_cluster_is_refused(capsys):
    code = main(["verify", "--preset", "torus-6d", "--budget", "quick", "--workers", "2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--scheduler local" in err, err


def test_a_scheduler_for_a_report_that_reads_a_certificate_is_refused(tmp_path, capsys):
    code = main(["report", "--preset", "torus-6d", "--certificate", str(tmp_path / "c.json"),
                 "--scheduler", "local", "--out", str(tmp_path / "report")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--scheduler" in err and "drop --scheduler" in err, err
