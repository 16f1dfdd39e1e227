"""synverify report: the committed reports/paper is the README command's output, the page renders
in headless Chromium from disk, any design reports, and a certificate of something else is
refused in one line."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from compare import comparable, differences, verdicts
from matplotlib.testing.compare import compare_images

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
COMMITTED = ROOT / "reports" / "paper"
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
FIGURES = ("maps", "boundary", "certified_region", "trajectories", "hybrid_time")  # the paper's
NUMBERS_RTOL, NUMBERS_ATOL = 1e-9, 1e-12
PIXELS_RMS = 0.5
"""A PNG's root-mean-square difference (0–255) that still counts as the same figure: 9 pixels
anti-aliased apart give 0.0015; the figure shifted by one pixel gives 21."""


def _run(args, cwd):
    return subprocess.run([sys.executable, "-m", "synverify.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=900)


def _readme_command():
    match = re.search(r"^(synverify report --preset paper [^\n]*--out reports/paper)$", README.read_text("utf-8"), re.M)
    assert match, "README's report section gives the command that writes reports/paper"
    return match.group(1).split()[1:]


def _readme_file(name):
    match = re.search(rf"<!-- file: {re.escape(name)} -->\n```\w+\n(.*?)```", README.read_text("utf-8"), re.S)
    assert match, f"README has no block for {name}"
    return match.group(1)


@pytest.fixture(scope="module")
def paper_report(tmp_path_factory):
    """The README's command for reports/paper, run in a fresh directory."""
    cwd = tmp_path_factory.mktemp("paper")
    run = _run(_readme_command(), cwd)
    assert run.returncode == 1, run.stdout + run.stderr   # the smooth quadruple's T is falsified
    return cwd / "reports" / "paper", run


def _without_volatile(text):
    text = re.sub(r'<span class="volatile">.*?</span>', "<span/>", text, flags=re.S)
    return re.sub(r"<!--v-->.*?<!--/v-->", "<!--v-->", text, flags=re.S)


def _certificate(path):
    return comparable(json.loads(path.read_text("utf-8")))


def _versions(index):
    match = re.search(r"<td>versions</td><td><span class=\"volatile\">(.*?)</span>", index.read_text("utf-8"))
    return match.group(1) if match else None


def test_committed_paper_report_is_the_readme_commands_output(paper_report):
    fresh, _ = paper_report
    assert COMMITTED.is_dir(), "reports/paper is committed (run the README's report command)"
    files = sorted(p.relative_to(COMMITTED).as_posix() for p in COMMITTED.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(fresh).as_posix() for p in fresh.rglob("*") if p.is_file())
    assert {"index.html", "report.md", "certificate.json"} <= set(files)
    assert {f"figures/{stem}.{ext}" for stem in FIGURES for ext in ("svg", "png")} <= set(files)
    committed, now = _certificate(COMMITTED / "certificate.json"), _certificate(fresh / "certificate.json")
    # every verdict and how it was reached, whatever the versions
    assert verdicts(committed) == verdicts(now)
    assert committed["exit_code"] == now["exit_code"]
    if _versions(COMMITTED / "index.html") != _versions(fresh / "index.html"):
        # the searches' numbers (worst samples, witnesses) follow hypothesis', numpy's and scipy's
        # releases; no tolerance bounds them across versions, so only the verdicts are compared
        pytest.skip("reports/paper was written with other versions of synverify or its dependencies "
                    f"({_versions(COMMITTED / 'index.html')}); its verdicts agree, its numbers and "
                    "figures are not compared")
    # same releases, but maybe another CPU: numpy's vector kernels and libm move the last bits
    # (the C1 search's α by 6e-14 relative between two machines here), so numbers agree to 1e-9
    found = differences(committed, now, rel_tol=NUMBERS_RTOL, abs_tol=NUMBERS_ATOL)
    assert not found, "\n".join(found[:40])
    for name in ("index.html", "report.md"):
        assert _without_volatile((COMMITTED / name).read_text("utf-8")) == \
            _without_volatile((fresh / name).read_text("utf-8")), f"{name} differs; regenerate reports/paper"
    for path in (COMMITTED / "figures").iterdir():
        if path.suffix == ".png":  # the rasterizer's anti-aliasing follows those bits (9 pixels apart)
            assert compare_images(str(path), str(fresh / "figures" / path.name), PIXELS_RMS) is None, path.name
        else:
            assert path.read_bytes() == (fresh / "figures" / path.name).read_bytes(), f"{path.name} differs"


def test_report_prints_its_time_beside_the_verification(paper_report):
    _, run = paper_report
    match = re.search(r"time: verification ([0-9.]+) s \(verified\), report ([0-9.]+) s \(\+\d+ %\)", run.stdout)
    assert match, run.stdout
    assert "report written to reports/paper/" in run.stdout


def test_markdown_links_are_relative_and_exist(paper_report):
    fresh, _ = paper_report
    text = (fresh / "report.md").read_text("utf-8")
    links = re.findall(r"\]\(([^)#][^)]*)\)", text)
    assert links and all(not re.match(r"[a-z]+:", link) for link in links)
    assert all((fresh / link).is_file() for link in links), links
    data = json.loads((fresh / "certificate.json").read_text("utf-8"))
    for name, q in data["quadruples"].items():
        assert text.count(f"| {next(iter(q['conditions']))} | ") >= 1


def test_html_is_self_contained(paper_report):
    fresh, _ = paper_report
    text = (fresh / "index.html").read_text("utf-8")
    assert "<script" not in text and not re.search(r"(?:src|href)=\"(?:https?:)?//", text)
    assert "url(" not in text and "@import" not in text
    sources = re.findall(r'<img[^>]* src="([^"]*)"', text)
    assert len(sources) == len(FIGURES) and all(s.startswith("data:image/svg+xml;base64,") for s in sources)
    assert re.findall(r'<figure id="figure-(\w+)"', text) == list(FIGURES)
    for href in re.findall(r'href="([^"]*)"', text):
        assert href.startswith("#") or (fresh / href).is_file(), href


def _chromium(args, tmp_path):
    return subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                           "--no-first-run", "--disable-background-networking", "--disable-component-update",
                           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
                           "--host-resolver-rules=MAP * ~NOTFOUND", *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
def test_html_renders_in_headless_chromium(paper_report, tmp_path):
    fresh, _ = paper_report
    page = tmp_path / "page"
    shutil.copytree(fresh, page)
    # a copy that records, once loaded, each image's decoded size (the report itself has no script)
    probe = page / "probe.html"
    probe.write_text((page / "index.html").read_text("utf-8").replace(
        "</body>", "<script>addEventListener('load', () => { for (const i of document.images) "
        "i.setAttribute('data-size', i.naturalWidth + 'x' + i.naturalHeight); "
        "document.body.setAttribute('data-loaded', 'yes'); });</script></body>"), encoding="utf-8")
    dom = _chromium(["--virtual-time-budget=10000", "--dump-dom", probe.as_uri()], tmp_path)
    assert 'data-loaded="yes"' in dom.stdout, dom.stderr[-2000:]
    sizes = re.findall(r'data-size="(\d+)x(\d+)"', dom.stdout)
    assert len(sizes) == len(FIGURES) and all(int(w) > 0 and int(h) > 0 for w, h in sizes), sizes
    data = json.loads((page / "certificate.json").read_text("utf-8"))
    for name, q in data["quadruples"].items():
        table = re.search(rf'<table class="verdicts" data-quadruple="{name}">(.*?)</table>', dom.stdout, re.S)
        assert table, name
        rows = re.findall(r'<tr class="\w+" data-condition="([^"]+)"', table.group(1))
        assert sorted(rows) == sorted(q["conditions"]) and len(rows) == len(set(rows)), (name, rows)

    shot = tmp_path / "shot.png"
    run = _chromium(["--window-size=1280,2000", f"--screenshot={shot}", (page / "index.html").as_uri()], tmp_path)
    assert shot.is_file() and shot.stat().st_size > 0, run.stderr[-2000:]
    from matplotlib.image import imread

    pixels = imread(shot)
    assert len({tuple(p) for p in pixels[::17, ::13].reshape(-1, pixels.shape[-1]).tolist()}) > 1


def _files(out):
    return sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())


@pytest.fixture(scope="module")
def circle_report(tmp_path_factory):
    """``report --preset circle --budget quick``: the interval engine runs there."""
    cwd = tmp_path_factory.mktemp("circle")
    run = _run(["report", "--preset", "circle", "--budget", "quick", "--out", "r"], cwd)
    return cwd, run


def test_circle_preset_reports(circle_report):
    cwd, run = circle_report
    # the interval engine proves every condition on S¹ × ℝ at quick (C2 as V − λ(1 − |x|²))
    assert run.returncode == 0, run.stdout + run.stderr
    out = cwd / "r"
    assert {"index.html", "report.md", "certificate.json"} <= set(_files(out))
    stems = sorted(p.stem for p in (out / "figures").glob("*.svg"))
    assert stems == sorted(["maps", "trajectories", "hybrid_time", "pavings"])  # 𝒳 is a circle: no ∂𝒳
    assert sorted(p.stem for p in (out / "figures").glob("*.png")) == stems
    text = (out / "index.html").read_text("utf-8")
    assert '<tr class="proved" data-condition="C2">' in text and "interval engine" in text
    assert "(x₁, x₂)" in text and "states no sufficient conditions" in text


def test_circle_report_draws_the_recorded_boxes(circle_report):
    """The C2 paving's boxes are in the certificate, bounded, and drawn."""
    from synverify.checks.paving import DRAWN_BOXES
    from synverify.report.pavings import paving_records

    cwd, _ = circle_report
    data = json.loads((cwd / "r" / "certificate.json").read_text("utf-8"))
    records = paving_records(data)
    assert records and any(condition == "C2" for _, condition, _ in records)
    for _, _, summary in records:
        drawn = summary["drawn"]
        assert drawn["axes"] == ["x1", "x2"]
        for kind, limit in DRAWN_BOXES.items():
            assert len(drawn[kind]) == min(limit, summary["boxes"][kind])
            assert drawn["left_off"][kind] == summary["boxes"][kind] - len(drawn[kind])
            assert all(len(box) == 4 and box[0] <= box[2] and box[1] <= box[3] for box in drawn[kind])
    assert "Interval engine boxes" in (cwd / "r" / "index.html").read_text("utf-8")


def _pdf_pages(data: bytes) -> int:
    return len(re.findall(rb"/Type\s*/Page[^s]", data))


def test_pdf_is_a_pdf_with_a_page_per_figure(circle_report):
    cwd, _ = circle_report
    run = _run(["report", "--preset", "circle", "--certificate", "r/certificate.json", "--format", "pdf",
                "--out", "p"], cwd)
    assert run.returncode == 0, run.stdout + run.stderr
    assert _files(cwd / "p") == sorted(["certificate.json", "report.pdf"] + [
        f"figures/{p.name}" for p in (cwd / "r" / "figures").iterdir()])
    pdf = (cwd / "p" / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF")
    assert _pdf_pages(pdf) == 1 + len(list((cwd / "r" / "figures").glob("*.svg")))  # verdicts + figures
    for path in (cwd / "r" / "figures").iterdir():  # drawn in this process, not in a forked child
        assert path.read_bytes() == (cwd / "p" / "figures" / path.name).read_bytes(), path.name
    assert "report.pdf" in run.stdout


@pytest.fixture()
def user_design(tmp_path):
    (tmp_path / "my_design.py").write_text(_readme_file("my_design.py"), encoding="utf-8")
    (tmp_path / "my_design.toml").write_text(_readme_file("my_design.toml"), encoding="utf-8")
    return tmp_path


def test_user_design_reports(user_design):
    run = _run(["report", "my_design.toml", "--budget", "quick", "--out", "r", "--format", "md", "--log-time"],
               user_design)
    assert run.returncode == 0, run.stdout + run.stderr   # every condition proved (the README)
    out = user_design / "r"
    assert "index.html" not in _files(out) and "report.md" in _files(out)
    text = (out / "report.md").read_text("utf-8")
    assert "(x, θ)" in text and "saddle of V" in text      # the (x, θ) plane: the hump
    # (no --engine-only: a user design has no analytic arguments to leave out)
    assert "synverify report my_design.toml --budget quick --seed 0 --format md --log-time --out r" in text
    assert "asked for with --log-time" in text


def test_report_from_a_certificate(circle_report):
    tmp_path, _ = circle_report
    cert = tmp_path / "r" / "certificate.json"
    run = _run(["report", "--preset", "circle", "--certificate", str(cert), "--out", "r1"], tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "(read), report" in run.stdout
    assert json.loads((tmp_path / "r1" / "certificate.json").read_text("utf-8")) == json.loads(cert.read_text("utf-8"))

    other = _run(["report", "--preset", "paper", "--certificate", str(cert), "--out", "r2"], tmp_path)
    assert other.returncode == 2 and other.stdout == ""
    assert other.stderr.count("\n") == 1 and other.stderr.startswith("synverify: error: --certificate: "
                                                                     "is a certificate of another design")
    data = json.loads(cert.read_text("utf-8"))
    data["parameters"]["circle"]["delta"] = 0.7
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(data), encoding="utf-8")
    edited = _run(["report", "--preset", "circle", "--certificate", str(tampered), "--out", "r3"], tmp_path)
    assert edited.returncode == 2 and edited.stderr.count("\n") == 1, edited.stderr
    assert "circle.delta = 0.7" in edited.stderr and "not a certificate of these parameters" in edited.stderr
    assert not (tmp_path / "r2").exists() and not (tmp_path / "r3").exists()
    budget = _run(["report", "--preset", "circle", "--certificate", str(cert), "--budget", "standard",
                   "--out", "r4"], tmp_path)
    assert budget.returncode == 2 and budget.stderr.startswith("synverify: error: --budget: ")


@pytest.mark.parametrize("args, option", [
    (["--out", "r", "--format", "html,txt"], "--format"),
    (["--out", "r", "--format", "html,html"], "--format"),
    ([], "--out"),
])
def test_bad_report_options_are_one_line(tmp_path, args, option):
    run = _run(["report", "--preset", "circle", *args], tmp_path)
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
    assert run.stderr.startswith(f"synverify: error: {option}")
