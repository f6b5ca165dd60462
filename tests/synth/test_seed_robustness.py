"""The Karel task files' settings against the training-seed draw (docs/synthesis.md, "Robustness to
the draw of training seeds"): full PBR at run seeds whose first draw stalls or overfits."""

import dataclasses
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.synth import driver
from pbrlang.synth.task import load_task

TASKS = Path(__file__).parents[2] / "tasks" / "karel"


def full_pbr(name, seed, **kw):
    task = dataclasses.replace(load_task(TASKS / f"{name}.toml"), eval_seeds=100, **kw)
    return driver.synthesize(task, make(task.env), None, seed=seed).record


def test_a_stalled_draw_of_training_seeds_restarts_on_another():
    """TopOff at run seed 4 stalls for 73k candidates on its own draw; the restart after
    2000 solves on run seed 1004's."""
    r = full_pbr("topoff", 4)
    assert r["status"] == "solved" and r["eval_reward"] == 1.0
    assert [(a["seed"], a["status"]) for a in r["attempts"]] == [(4, "budget"), (1004, "solved")]
    assert r["candidates"] < 4000


def test_without_restarts_the_same_draw_stalls():
    r = full_pbr("topoff", 4, restart_candidates=0, max_candidates=10_000)
    assert r["status"] == "budget"


def test_validation_worlds_catch_an_overfit_program_within_its_search():
    """StairClimber at run seed 3: its first program passes the 5 training seeds and scores
    0.78; the preset's 100 validation worlds reject it within the same search."""
    r = full_pbr("stairclimber", 3)
    assert r["status"] == "solved" and r["eval_reward"] == 1.0 and "rounds" not in r
    assert r["validation_seeds"] == 100
    bare = full_pbr("stairclimber", 3, validation_seeds=0, validation_rounds=0, restart_candidates=0)
    assert bare["status"] == "overfit"
