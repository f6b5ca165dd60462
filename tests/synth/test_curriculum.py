"""Curriculum synthesis: each solved task lifted into the library, later tasks call it, resumable."""

import json

import pytest

from pbrlang.synth.curriculum import is_curriculum, load_curriculum
from tests.cli.test_cli import assert_clean_error, pbr

STEP1 = """env = "karel-fourcorners"
name = "corners"
sketch = "while (not present(marker)) { ??C1 } ??C2"
actions = ["move", "turnLeft", "put(marker)"]
output.eval_seeds = 20
output.dir = "out"
"""
STEP2 = """env = "karel-fourcorners"
name = "corners-again"
sketch = "??C"
actions = ["move"]
output.eval_seeds = 20
output.dir = "out"
"""


def test_curriculum_lifts_calls_and_resumes(tmp_path, monkeypatch):
    (tmp_path / "a.toml").write_text(STEP1)
    (tmp_path / "b.toml").write_text(STEP2)
    cur = tmp_path / "cur.toml"
    cur.write_text('curriculum = ["a.toml", "b.toml"]\nlibrary = "lib"\nverify_seeds = 20\n')
    assert is_curriculum(cur) and not is_curriculum(tmp_path / "a.toml")
    r = pbr("synth", cur, "--json", "--workers", "1")
    assert r.returncode == 0, r.stderr
    steps = json.loads(r.stdout)
    assert [s["status"] for s in steps] == ["solved", "solved"]
    assert steps[1]["call"] == "corners_again(marker)" and steps[1]["eval_reward"] == 1.0
    lib = tmp_path / "lib"
    second = (lib / "corners_again.pbr").read_text()
    assert 'import "corners";' in second and "corners(o1);" in second  # step 2 called step 1's procedure
    assert "def corners(o1: Marker)" in (lib / "corners.pbr").read_text()
    # each task's whole program is written too, and runs on its own against the library
    assert (tmp_path / "out" / "corners.json").exists()
    run = pbr("run", tmp_path / "out" / "corners-again.pbr", "--env", "karel-fourcorners", "--lib", lib,
              "--seeds", "5", "--json", "--no-episodes")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["mean_reward"] == 1.0
    again = pbr("synth", cur, "--json", "--workers", "1")
    assert [s["status"] for s in json.loads(again.stdout)] == ["skipped", "skipped"]
    assert "still solves it" in again.stderr
    # a procedure whose import is gone no longer verifies (it is synthesized again, not a crash)
    from pbrlang.synth.curriculum import verify
    from pbrlang.synth.task import load_task

    (lib / "corners.pbr").rename(tmp_path / "corners.pbr")
    assert verify(lib, load_task(tmp_path / "b.toml"), 20) is None
    (tmp_path / "corners.pbr").rename(lib / "corners.pbr")
    assert verify(lib, load_task(tmp_path / "b.toml"), 20) == ("corners_again(marker)", 1.0)
    # re-checked apart from the evaluation seeds: resuming looks at none of them
    from pbrlang.runtime.evaluate import SerialEvaluator
    from pbrlang.synth.driver import VERIFY_SEED_BASE

    seen: list[int] = []
    plain = SerialEvaluator.evaluate

    def recording(self, program, domain, seeds, *args, **kwargs):
        seeds = list(seeds)
        seen.extend(seeds)
        return plain(self, program, domain, seeds, *args, **kwargs)

    monkeypatch.setattr(SerialEvaluator, "evaluate", recording)
    verify(lib, load_task(tmp_path / "b.toml"), 20)
    assert seen == list(range(VERIFY_SEED_BASE, VERIFY_SEED_BASE + 20))
    # synthesized again (its old procedure no longer verifying), a step is not offered that
    # procedure, nor any that calls it: lifted, its program would call itself
    from pbrlang.domains.base import make
    from pbrlang.synth.curriculum import _with_library

    for name, expect in (("b.toml", {"corners(marker)"}), ("a.toml", set())):
        offered = _with_library(load_task(tmp_path / name), lib, make("karel-fourcorners"))
        assert {a for a in offered.actions if a.startswith("corners")} == expect
    # a task file naming the library is offered its procedures outside a curriculum too,
    # even with an explicit action list
    (tmp_path / "direct.toml").write_text(STEP2.replace('name = "corners-again"', 'name = "direct"')
                                          + 'library = "lib"\nprocedures = ["corners"]\n')
    direct = pbr("synth", tmp_path / "direct.toml", "--json", "--workers", "1")
    assert direct.returncode == 0, direct.stderr
    rec = json.loads(direct.stdout)
    assert rec["status"] == "solved" and "corners(marker);" in rec["program"]


def test_bad_curriculum_files(tmp_path):
    bad = tmp_path / "c.toml"
    bad.write_text('curriculum = []\n')
    assert_clean_error(pbr("synth", bad), "non-empty list")
    bad.write_text('curriculum = ["a.toml"]\nlibray = "x"\n')
    assert_clean_error(pbr("synth", bad), "unknown key 'libray'")


@pytest.mark.parametrize("file, steps", [("curriculum.toml", 7), ("curriculum-handwritten.toml", 27)])
def test_shipped_minigrid_curriculum_loads(file, steps):
    from pathlib import Path

    from pbrlang.synth.curriculum import procedure_name
    from pbrlang.synth.task import load_task

    cur = load_curriculum(Path(__file__).parents[2] / "tasks" / "minigrid" / file)
    assert len(cur.tasks) == steps and all(t.exists() for t in cur.tasks)
    lifted: set[str] = set()
    for file in cur.tasks:  # a step is offered only procedures that earlier steps lift
        task = load_task(file)
        assert set(task.procedures or ()) <= lifted, (task.name, set(task.procedures) - lifted)
        lifted.add(procedure_name(task))


def test_library_procedures_are_offered_on_the_objects_the_task_names(tmp_path):
    from pathlib import Path

    from pbrlang.domains.base import make
    from pbrlang.lang.parser import parse
    from pbrlang.synth.curriculum import _with_library
    from pbrlang.synth.lift import lift, write_procedure
    import dataclasses

    from pbrlang.synth.task import load_task

    domain = make("minigrid-doorkey-key")
    write_procedure(lift(parse("while (not present(goal)) {\n    move();\n}\n"), "seek", domain.signature), tmp_path)
    step = load_task(Path(__file__).parents[2] / "tasks" / "minigrid" / "doorkey-key.toml")
    task = _with_library(dataclasses.replace(step, procedures=None), tmp_path, domain)
    assert [a for a in task.actions if a.startswith("seek(")] == ["seek(key)"]  # the task names only the key
    # a step's `procedures` key picks which library procedures it is offered
    for procedures, offered in ((("seek",), ["seek(key)"]), (("other",), []), ((), [])):
        task = _with_library(dataclasses.replace(step, procedures=procedures), tmp_path, make("minigrid-doorkey-key"))
        assert [a for a in task.actions if a.startswith("seek(")] == offered
    # two objects give two parameters, so a call repeats none of them
    write_procedure(lift(parse("while (not present(goal)) {\n    move();\n}\npickUp(key);\n"), "fetch",
                         domain.signature), tmp_path)
    two = dataclasses.replace(step, procedures=("fetch",), predicates=(*step.predicates, "present(goal)"))
    task = _with_library(two, tmp_path, make("minigrid-doorkey-key"))
    calls = [a for a in task.actions if a.startswith("fetch(")]
    assert sorted(calls) == ["fetch(goal, key)", "fetch(key, goal)"]


def test_an_unsolved_step_is_reported_and_not_lifted(tmp_path):
    (tmp_path / "a.toml").write_text(STEP1.replace('actions = ["move", "turnLeft", "put(marker)"]',
                                                   'actions = ["turnLeft"]\nsearch.max_candidates = 50'))
    (tmp_path / "b.toml").write_text(STEP1.replace('name = "corners"', 'name = "corners2"'))
    cur = tmp_path / "cur.toml"
    cur.write_text('curriculum = ["a.toml", "b.toml"]\nlibrary = "lib"\nverify_seeds = 20\n')
    r = pbr("synth", cur, "--json", "--workers", "1")
    assert r.returncode == 0, r.stderr
    steps = json.loads(r.stdout)
    assert steps[0]["status"] != "solved" and steps[0]["call"] == "" and steps[1]["status"] == "solved"
    assert sorted(p.name for p in (tmp_path / "lib").iterdir()) == ["corners2.pbr"]
    assert "not added to the library" in r.stderr


def test_shipped_karel_doorkey_curriculum_loads():
    from pathlib import Path

    from pbrlang.synth.curriculum import procedure_name
    from pbrlang.synth.task import load_task

    cur = load_curriculum(Path(__file__).parents[2] / "tasks" / "karel" / "doorkey-curriculum" / "curriculum.toml")
    key, final = (load_task(f) for f in cur.tasks)
    assert (key.env, final.env) == ("karel-doorkey", "karel-doorkey")
    assert procedure_name(key) == "doorkey_key" and key.threshold == 0.5  # HPRL's reward for the key
    assert final.threshold > 0.99 and final.sketch is None and final.leading_hole


def test_recorded_karel_doorkey_curriculum_solves_doorkey():
    """results/karel-doorkey-curriculum (pbrlang bench minigrid --curriculum ...): in every
    recorded trial, each solved step's program, linked against that trial's library, gets the
    reward recorded for it over seeds 0..999 (the key step 0.5, DoorKey 1.0)."""
    from pathlib import Path

    rec = Path(__file__).parents[2] / "results" / "karel-doorkey-curriculum"
    runs = json.loads((rec / "minigrid.json").read_text())["curriculum"]
    solved = [(k, r) for k, r in runs.items() if r["status"] == "solved"]
    assert {r["task"] for _, r in solved} == {"doorkey-key", "doorkey"}
    for key, r in solved:
        trial = rec / "minigrid" / f"trial{r['seed']}"
        out = pbr("run", trial / f"{r['task']}.pbr", "--env", "karel-doorkey", "--lib", trial / "lib",
                  "--seeds", "1000", "--json", "--no-episodes")
        assert out.returncode == 0, out.stderr
        ev = json.loads(out.stdout)
        want = 1.0 if r["task"] == "doorkey" else 0.5
        assert r["eval_reward"] == want and ev["mean_reward"] == want and ev["min_reward"] == want, key
