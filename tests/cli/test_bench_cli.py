"""`pbrlang bench karel` with a tiny budget: tables written, finished runs not redone."""

import json

from tests.cli.test_cli import assert_clean_error, pbr


def test_bench_karel_small_and_resumable(tmp_path):
    args = ("bench", "karel", "--tables", "4,6", "--tasks", "fourcorners", "--trials", "1",
            "--budget", "20", "--eval-seeds", "20", "--workers", "1", "--out", tmp_path)
    r = pbr(*args)
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "karel.md").read_text()
    assert "Table 6" in md and "Table 4" in md and "| Sket+PBR_Prog |" in md and "| PBR |" in md
    data = json.loads((tmp_path / "karel.json").read_text())
    runs = data["runs"]
    assert {r["variant"] for r in runs.values()} == {"Sket+EnumR", "Sket+PBR_Prog", "PBR"}
    assert all(r["eval_reward"] == 1.0 for r in runs.values() if r["variant"] != "Sket+EnumR")
    assert list(data["large"].values())[0]["reward"] == 1.0
    assert data["settings"]["tables"] == ["4", "6"] and data["settings"]["budget"] == 20
    page = pbr("bench", "karel", "--from", tmp_path / "karel.json", "--page", tmp_path / "again.md")
    assert page.returncode == 0 and (tmp_path / "again.md").read_text() == md  # the page from the results alone
    again = pbr(*args)  # every run is already there: nothing is redone
    assert again.returncode == 0 and json.loads((tmp_path / "karel.json").read_text())["runs"] == runs
    assert "trial 0" not in again.stderr


def test_bench_bad_arguments():
    assert_clean_error(pbr("bench", "karel", "--tables", "3"), "unknown table 3")
    assert_clean_error(pbr("bench", "karel", "--tasks", "nope"), "unknown task nope")
    assert_clean_error(pbr("bench", "karel", "--trials", "0"), "--trials")
