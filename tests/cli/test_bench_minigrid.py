"""`pbrlang bench minigrid` on a two-step curriculum: tables written, resumable, larger rooms evaluated."""

import json

from tests.cli.test_cli import assert_clean_error, pbr

FIND = """env = "minigrid-findobject"
env_args = {size = 5}
name = "find"
actions = ["move", "turnRight"]
predicates = ["frontIsClear", "rightIs(goal)"]
sketch = "while (not rightIs(goal)) { ??C1 } ??C2"
validation.seeds = 20
search.time_budget_s = 30
output.dir = "out"
"""
AGAIN = """env = "minigrid-findobject"
env_args = {size = 5}
name = "find-again"
sketch = "??C"
actions = ["move"]
predicates = ["frontIsClear"]
search.time_budget_s = 30
output.dir = "out"
"""


def test_bench_minigrid_small_and_resumable(tmp_path):
    (tmp_path / "a.toml").write_text(FIND)
    (tmp_path / "b.toml").write_text(AGAIN)
    (tmp_path / "cur.toml").write_text('curriculum = ["a.toml", "b.toml"]\nlibrary = "lib"\nverify_seeds = 20\n')
    res = tmp_path / "res"
    args = ("bench", "minigrid", "--curriculum", tmp_path / "cur.toml", "--tasks", "find-again", "--trials", "1",
            "--eval-seeds", "20", "--workers", "1", "--out", res)
    r = pbr(*args)
    assert r.returncode == 0, r.stderr
    data = json.loads((res / "minigrid.json").read_text())
    cur = {v["task"]: v for v in data["curriculum"].values()}
    assert cur["find"]["status"] == "solved" and cur["find-again"]["eval_reward"] == 1.0
    assert cur["find-again"]["program"].startswith('import "find";')  # the second step calls the first
    assert (res / "minigrid" / "trial0" / "lib" / "find.pbr").exists()
    assert (res / "minigrid" / "trial0" / "find-again.pbr").exists()
    scratch = list(data["scratch"].values())
    assert [s["task"] for s in scratch] == ["find-again"] and scratch[0]["eval_reward"] < 1.0  # move alone fails
    larger = {v["task"]: v for v in data["larger"].values()}
    assert larger["find"]["env_args"] == {"size": 10} and 0.0 <= larger["find"]["reward"] <= 1.0
    md = (res / "minigrid.md").read_text()
    assert md.startswith("# Curriculum synthesis: ") and md.splitlines()[2].startswith("| task | reward with")
    assert "## Every step of the curriculum" in md and "| find-again | 1.000 |" in md and "## Without curriculum" in md
    table = md.split("## Every step of the curriculum")[1].split("## Without")[0]
    rows = {line.split(" | ")[0][2:]: line.rstrip(" |").split(" | ") for line in table.splitlines()
            if line.startswith("| find")}
    both = cur["find"]["search_time_s"] + cur["find-again"]["search_time_s"]  # find-again calls find
    assert rows["find-again"][4] == f"{both:.1f}" and rows["find"][4] == "-"
    headline = md.split("\n\n")[1]  # the last step is the task the curriculum is for
    assert f"| find-again | 1.000 (1/1 solved) | {both:.1f} | - |" in headline
    assert data["settings"]["steps"] == [["find", "find"], ["find-again", "find_again"]]
    page = pbr("bench", "minigrid", "--from", res / "minigrid.json", "--page", res / "again.md")
    assert page.returncode == 0 and (res / "again.md").read_text() == md  # the page from the results alone
    again = pbr(*args)  # everything is there: nothing is redone
    assert again.returncode == 0 and "curriculum trial 0" not in again.stderr
    assert json.loads((res / "minigrid.json").read_text())["curriculum"] == data["curriculum"]
    two = pbr(*args[:7], "2", *args[8:], "--only-trials", "1", "--parts", "curriculum")  # trial 1's curriculum only
    assert two.returncode == 0 and "curriculum trial 1" in two.stderr and "curriculum trial 0" not in two.stderr
    after = json.loads((res / "minigrid.json").read_text())
    assert sorted(k.split("|")[2] for k in after["curriculum"]) == ["trial=0", "trial=0", "trial=1", "trial=1"]
    assert (after["scratch"], after["larger"]) == (data["scratch"], data["larger"])  # the other parts did not run


def test_bench_minigrid_bad_arguments(tmp_path):
    assert_clean_error(pbr("bench", "minigrid", "--tables", "1"), "--tables and --methods go with the karel suite")
    assert_clean_error(pbr("bench", "minigrid", "--tasks", "nope"), "unknown task nope")
    assert_clean_error(pbr("bench", "karel", "--curriculum", "x.toml"), "--curriculum, --only-trials and --parts go")
    assert_clean_error(pbr("bench", "minigrid", "--trials", "2", "--only-trials", "2"), "unknown trial 2")
    assert_clean_error(pbr("bench", "minigrid", "--parts", "curriculum,tables"), "unknown part tables")
