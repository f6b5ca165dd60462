"""`pbrlang bench karel` with a tiny budget: tables written, finished runs not redone."""

import json

import pytest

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


def test_bench_baselines_small_resumable_and_its_page_again(tmp_path):
    """A tiny training run through `pbrlang bench karel --methods drl`, then its page again."""
    pytest.importorskip("stable_baselines3")
    args = ("bench", "karel", "--methods", "drl", "--tasks", "maze", "--trials", "1", "--timesteps", "64",
            "--eval-seeds", "5", "--out", tmp_path)
    r = pbr(*args)
    assert r.returncode == 0, r.stderr
    page = (tmp_path / "baselines.md").read_text()
    assert page == r.stdout and page.startswith("# Deep-RL baselines against the paper")
    row = next(line for line in page.splitlines() if line.startswith("| karel/maze |"))
    assert "| 0.90 (0.00) | 64 · " in row and "DRL-abs" not in page.splitlines()[2]  # the paper's DRL beside
    assert "**Reduced budget — not the issue's fair budget.**" in page
    data = json.loads((tmp_path / "baselines-karel.json").read_text())
    assert [(r["method"], r["seed"], r["eval_seeds"]) for r in data["runs"].values()] == [("ppo", 0, 5)]
    assert (tmp_path / "baselines-karel-maze.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = pbr("bench", "baselines", "--from", tmp_path / "baselines-karel.json", "--page", tmp_path / "p" / "b.md")
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "p" / "baselines-karel-maze.png").exists()
    assert (tmp_path / "p" / "b.md").read_text().splitlines()[:6] == page.splitlines()[:6]
    rerun = pbr(*args)  # the run is already there: nothing is trained again
    assert rerun.returncode == 0 and json.loads((tmp_path / "baselines-karel.json").read_text())["runs"] == data["runs"]
    assert "trial 0" not in rerun.stderr


@pytest.mark.parametrize("args, message", [
    (("karel", "--methods", "drl,pbr"), "unknown method"),
    (("karel", "--methods", "drl", "--timesteps", "0"), "--timesteps must be at least 1"),
    (("karel", "--methods", "drl", "--budget", "5"), "--budget go with the synthesis"),
    (("karel", "--timesteps", "5"), "--timesteps goes with --methods drl,drl-abs"),
    (("baselines",), "makes the page from recorded results (--from)"),
    (("minigrid", "--methods", "drl", "--tasks", "nope"), "unknown task nope"),
])
def test_bench_baselines_bad_arguments(args, message, capsys):
    from pbrlang.cli import main

    assert main(["bench", *args]) == 2
    assert message in capsys.readouterr().err
