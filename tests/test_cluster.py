"""The proof engine on Dask (synverify.cluster): the same certificate in this process and on a
local cluster of 1 and 2 workers, a worker killed mid-run changes nothing, and recheck accepts
a certificate computed on a cluster. The six-coordinate torus-6d preset is the design (its Ψ
paving is the one docs/cluster.md measures); the quick budget cuts its Ψ paving, so the rule
that splits the budget over tasks is what is compared, not only a complete tree."""

import contextlib
import io
import json
import os
import signal

import numpy as np
import pytest

from synverify import cluster
from synverify.checks.critical import _zeros_in_box
from synverify.cli import main
from synverify.proof import krawczyk
from synverify.registry import preset_design
from synverify.search.budget import budget
from synverify.verify import certify

pytestmark = [pytest.mark.slow, pytest.mark.e2e, pytest.mark.xdist_group("cluster")]

UNTIMED = ("seconds", "timings", "created")
"""What may differ between two runs of one verification: how long it took, and when."""


def untimed(data):
    if isinstance(data, dict):
        return {k: untimed(v) for k, v in data.items() if k not in UNTIMED}
    if isinstance(data, list):
        return [untimed(v) for v in data]
    return data


@pytest.fixture(scope="module")
def torus():
    return preset_design("torus-6d")


@pytest.fixture(scope="module")
def here(torus):
    return untimed(certify(torus, ("hybrid",), budget("quick"), 0, simulate=False).to_json())


@pytest.fixture(scope="module")
def local_json(tmp_path_factory):
    """``synverify verify --preset torus-6d --budget quick --no-simulate --scheduler local
    --workers 2 --json …``: (its data, its path, its stdout)."""
    path = tmp_path_factory.mktemp("cluster") / "torus.json"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["verify", "--preset", "torus-6d", "--budget", "quick", "--no-simulate",
                     "--scheduler", "local", "--workers", "2", "--json", str(path)])
    assert code == 3, out.getvalue()       # Ψ, C2, C4 inconclusive at quick (proved at standard)
    return json.loads(path.read_text()), path, out.getvalue()


def test_the_certificate_is_the_same_on_a_local_cluster_of_two_workers(here, local_json):
    data, _, out = local_json
    assert "the pavings ran on a Dask local cluster of 2 processes" in out, out
    assert untimed(data) == here
    psi = here["quadruples"]["hybrid"]["critical_set"]["interval_engine"]
    assert psi["stopped"] == "box budget reached" and psi["boxes_evaluated"] == budget("quick").proof_boxes


def test_the_certificate_is_the_same_on_one_worker(torus, here):
    runner = cluster.Runner(cluster.LOCAL, workers=1)
    try:
        with cluster.using(runner):
            there = untimed(certify(torus, ("hybrid",), budget("quick"), 0, simulate=False).to_json())
        assert runner.worker_count == 1
    finally:
        runner.close()
    assert there == here


def test_recheck_accepts_a_certificate_computed_on_a_cluster(local_json, capsys):
    _, path, _ = local_json
    assert main(["recheck", str(path)]) == 0, capsys.readouterr().out


def test_a_worker_killed_mid_run_changes_nothing(torus, monkeypatch):
    """Tasks of 256 boxes, so the search has many waves of several tasks; a worker is killed
    (SIGKILL) as the first wave that goes to the cluster starts: Dask runs its tasks again and
    the search is box for box the one of this process."""
    monkeypatch.setattr(krawczyk, "TASK", 256)
    q = torus.hybrid
    alone = _zeros_in_box(q, budget("standard"))
    killed = []
    original = cluster.Runner.map

    def map_killing_a_worker(self, fn, tasks, *args, **kwargs):
        if self.distributed and not killed:
            pids = sorted(self.connect().run(os.getpid).values())
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])
        return original(self, fn, tasks, *args, **kwargs)

    monkeypatch.setattr(cluster.Runner, "map", map_killing_a_worker)
    runner = cluster.Runner(cluster.LOCAL, workers=2)
    try:
        with cluster.using(runner):
            found = _zeros_in_box(q, budget("standard"))
    finally:
        runner.close()
    assert killed
    summary = lambda zeros: {k: v for k, v in zeros.summary().items() if k != "seconds"}
    assert summary(found) == summary(alone) and found.complete
    assert all(np.array_equal(a, c) and np.array_equal(b, d)
               for (a, b), (c, d) in zip(found.enclosures, alone.enclosures, strict=True))


def test_a_scheduler_nobody_answers_at_is_one_line(capsys, monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", "1s")
    code = main(["verify", "--preset", "torus-6d", "--budget", "quick", "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith("synverify: error: --scheduler") and "cannot reach a Dask scheduler" in err, err


def test_workers_without_a_local_cluster_is_refused(capsys):
    code = main(["verify", "--preset", "torus-6d", "--budget", "quick", "--workers", "2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--scheduler local" in err, err


def test_the_quick_lower_bound_counts_an_angle_once(here):
    """torus-6d has 2³ − 1 = 7 undesired critical points (x ∈ {0, π}³ ∖ {0}, θ = 0: the module's
    docstring). At quick Ψ is the searched lower bound, whose points come from root finders:
    x₂ = −π and x₂ = 3.1415926535897896 (a float just below π) are one angle, counted once."""
    points = here["quadruples"]["hybrid"]["critical_set"]["critical_points"]
    undesired = [p["point"] for p in points if not p["desired"]]
    assert len(undesired) == 7, undesired
    assert sorted(round(abs(p[f"x{i}"]) / np.pi) for p in undesired for i in (1, 2, 3)).count(1) == 12
