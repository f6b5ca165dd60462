"""The pages in docs/benchmarks/ are what `pbrlang bench --from` makes of the committed results,
each opens with its table and stays short; docs/ stays small."""

import json
import re
import shlex
from pathlib import Path

import pytest

from pbrlang import bench, bench_baselines, bench_highway, bench_interpreter, bench_minigrid
from tests.cli.test_cli import assert_clean_error, pbr

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted((ROOT / "docs" / "benchmarks").glob("*.md"))
MAKE_PAGE = {"karel": bench.page_from, "minigrid": bench_minigrid.page_from, "interpreter": bench_interpreter.page_from,
             "baselines": bench_baselines.page_from, "highway": bench_highway.page_from}


def _again(page: Path) -> tuple[str, list[str]]:
    """The `pbrlang bench SUITE --from ... --page PAGE` command the page gives for itself."""
    m = re.search(r"`pbrlang bench (\w+) ((?:--from \S+ )+)--page PAGE`", page.read_text())
    assert m, f"{page.name} does not say how to make it again"
    return m[1], shlex.split(m[2])[1::2]


def test_there_are_pages():
    assert {p.name for p in PAGES} >= {"karel.md", "minigrid.md", "interpreter.md", "sket_prog.md"}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_a_page_is_what_its_recorded_results_make(page, monkeypatch):
    monkeypatch.chdir(ROOT)  # the page names its results relative to the repository
    suite, sources = _again(page)
    again = MAKE_PAGE[suite]([Path(s) for s in sources], page.parent)
    assert again == page.read_text(), f"{page.name} drifted: make it again with the command it gives"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_a_page_opens_with_its_table_and_is_short(page):
    lines = page.read_text().splitlines()
    assert len(lines) < 150
    assert lines[0].startswith("# ") and lines[1] == "" and lines[2].startswith("| ")


def test_docs_stay_small():
    files = [p for p in (ROOT / "docs").rglob("*") if p.is_file()]
    assert len(files) < 100
    assert not [p for p in files if p.suffix in (".pbr", ".json")], "run outputs belong in results/"


def test_a_page_from_recorded_results_runs_nothing(tmp_path):
    page = tmp_path / "karel.md"
    r = pbr("bench", "karel", "--from", ROOT / "results" / "karel" / "sket_prog.json", "--page", page)
    assert r.returncode == 0, r.stderr
    assert page.read_text() == r.stdout and r.stdout.startswith("# Karel: Sket+PBR_Prog against the paper")
    assert "| cleanhouse | 1.00 (5/5 at 1.0) | 3.31 | 31.13 |" in r.stdout


def test_bad_recorded_results(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"runs": ')
    assert_clean_error(pbr("bench", "karel", "--from", bad), "bad.json: cannot read recorded results")
    assert_clean_error(pbr("bench", "karel", "--from", tmp_path / "none.json"), "none.json: cannot read")
    karel = ROOT / "results" / "karel" / "pbr.json"
    assert_clean_error(pbr("bench", "minigrid", "--from", karel), "not the results of a pbrlang bench minigrid run")
    assert_clean_error(pbr("bench", "interpreter", "--from", karel), "not the results of a pbrlang bench interp")
    assert_clean_error(pbr("bench", "karel", "--from", karel, "--tables", "1"), "--tables would change nothing")
    data = json.loads(karel.read_text())
    del data["settings"]["workers"]
    bad.write_text(json.dumps(data))
    assert_clean_error(pbr("bench", "karel", "--from", bad), "not the results of a pbrlang bench karel run")
    data = json.loads((ROOT / "results" / "minigrid" / "minigrid.json").read_text())
    next(iter(data["curriculum"].values())).pop("status")
    bad.write_text(json.dumps(data))
    assert_clean_error(pbr("bench", "minigrid", "--from", bad), "bad.json: malformed results (KeyError")


def test_bench_interpreter_writes_results_and_its_page(tmp_path):
    r = pbr("bench", "interpreter", "--tasks", "fourcorners,maze", "--eval-seeds", "20", "--trials", "1",
            "--out", tmp_path, "--page", tmp_path / "speed.md")
    assert r.returncode == 0, r.stderr
    page = (tmp_path / "speed.md").read_text()
    assert page.startswith("# Interpreter speed") and "| fourcorners | 840 |" in page and "| maze |" in page
    again = pbr("bench", "interpreter", "--from", tmp_path / "interpreter.json", "--page", tmp_path / "again.md")
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "again.md").read_text() == page
    assert_clean_error(pbr("bench", "interpreter", "--budget", "3"), "--budget go with the karel suite")


def test_the_baselines_page_states_its_budget_and_its_pictures_are_there():
    page = ROOT / "docs" / "benchmarks" / "baselines.md"
    text = page.read_text()
    runs = [r for p in _again(page)[1] for r in json.loads((ROOT / p).read_text())["runs"].values()]
    timesteps = [r["timesteps_trained"] for r in runs]
    assert timesteps and ("**Reduced budget — not the issue's fair budget.**" in text) == (min(timesteps) < 500_000)
    for picture in re.findall(r"!\[[^]]*\]\(([^)]+\.png)\)", text):
        assert (page.parent / picture).read_bytes()[:4] == b"\x89PNG"


def test_bad_recorded_baselines_results(tmp_path):
    karel = ROOT / "results" / "karel" / "pbr.json"
    assert_clean_error(pbr("bench", "baselines", "--from", karel), "not the results of a pbrlang bench baselines run")
