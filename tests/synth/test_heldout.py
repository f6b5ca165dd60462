"""``solved`` means the evaluation seeds, not only the training seeds (pbrlang.synth.heldout).

The hand-built case: TopOff on one training seed (run seed 4) is passed within 14
candidates by a program that scores 0.29 over the first 100 evaluation seeds.
"""

import pytest

from pbrlang.domains.base import make
from pbrlang.synth import driver, heldout
from pbrlang.synth.loop import Status
from pbrlang.synth.task import Task

SKETCH = "while (frontIsClear()) { ??C1 } ??C2"


def one_seed_topoff(**kw):
    return Task(env="karel-topoff", sketch=SKETCH, name="topoff", train_seeds=1, eval_seeds=100, time_budget_s=60, **kw)


def run(task, seed=4, **kw):
    return driver.synthesize(task, make(task.env), task.sketch, seed=seed, **kw)


def test_a_program_that_passes_its_training_seeds_but_not_the_evaluation_is_overfit():
    r = run(one_seed_topoff(validation_rounds=0)).record
    assert r["status"] == "overfit"
    assert r["train_reward"] == 1.0 and r["seeds_solved"] == 1
    assert r["evaluated"] and r["eval_reward"] < 0.5 and r["eval_target"] == 1.0
    assert "rounds" not in r


def test_an_overfit_search_starts_again_with_more_validation_worlds_and_solves():
    r = run(one_seed_topoff()).record
    assert r["status"] == "solved" and r["eval_reward"] == 1.0
    first, second = r["rounds"]
    assert (first["validation_seeds"], first["status"], first["train_reward"]) == (0, "overfit", 1.0)
    assert first["eval_reward"] < 0.5
    assert (second["validation_seeds"], second["status"]) == (heldout.VALIDATION_MIN, "solved")
    assert r["candidates"] == first["candidates"] + second["candidates"]
    assert r["validation_seeds"] == heldout.VALIDATION_MIN
    # the kept round is the one a search with that many validation worlds from the start gives
    direct = run(one_seed_topoff(validation_seeds=heldout.VALIDATION_MIN, validation_rounds=0))
    assert direct.program_text == run(one_seed_topoff()).program_text
    assert direct.record["candidates"] == second["candidates"]


def test_when_the_budget_ends_the_next_round_the_overfit_program_is_kept():
    r = run(one_seed_topoff(max_candidates=20)).record
    assert [x["status"] for x in r["rounds"]] == ["overfit", "budget"]
    assert r["status"] == "overfit" and r["validation_seeds"] == 0
    assert r["eval_reward"] == r["rounds"][0]["eval_reward"] and r["train_reward"] == 1.0


def test_the_task_sets_the_evaluation_target():
    r = run(one_seed_topoff(eval_target=0.2)).record
    assert r["status"] == "solved" and r["eval_reward"] < 0.5 and r["eval_target"] == 0.2


def test_the_search_never_runs_a_program_on_an_evaluation_seed(monkeypatch):
    task = one_seed_topoff()
    domain = make(task.env)
    reset, evaluator = domain.reset, driver.evaluator
    evaluating = [False]
    searched: list[int] = []

    def watched_reset(seed, *a, **kw):
        if not evaluating[0]:
            searched.append(seed)
        return reset(seed, *a, **kw)

    class Watched:
        def __init__(self, workers):
            self.inner = evaluator(workers)

        def evaluate(self, *a, **kw):
            evaluating[0] = True
            try:
                return self.inner.evaluate(*a, **kw)
            finally:
                evaluating[0] = False

    monkeypatch.setattr(domain, "reset", watched_reset)
    monkeypatch.setattr(driver, "evaluator", Watched)
    s = driver.synthesize(task, domain, task.sketch, seed=4)
    assert len(s.record["rounds"]) == 2 and searched
    assert min(searched) >= task.eval_seeds
    validation = set(driver.validation_seeds(driver.dataclasses.replace(task, validation_seeds=100), 4))
    assert validation & set(searched)  # the second round trained on validation worlds


def test_held_out_status_changes_only_a_solved_search_whose_evaluation_misses():
    task = one_seed_topoff(eval_target=0.9)
    assert heldout.held_out_status(task, Status.SOLVED, 0.89) == Status.OVERFIT
    assert heldout.held_out_status(task, Status.SOLVED, 0.9) == Status.SOLVED
    assert heldout.held_out_status(task, Status.SOLVED, None) == Status.SOLVED  # not evaluated: a stop
    assert heldout.held_out_status(task, Status.BUDGET, 0.1) == Status.BUDGET


@pytest.mark.parametrize("before, after", [(0, 100), (30, 100), (100, 200), (200, 400), (90_000, 100_000)])
def test_each_round_has_more_validation_worlds(before, after):
    assert heldout.next_validation(before) == after


def test_full_pbr_gives_the_same_rounds_and_program_on_any_number_of_workers():
    """StairClimber, full PBR, run seed 9: the first program passes the 5 training seeds
    and scores well below 1.0 on the evaluation seeds."""
    task = Task(env="karel-stairclimber", name="stairclimber", eval_seeds=200, time_budget_s=120)
    one, two = (driver.synthesize(task, make(task.env), None, seed=9, workers=w) for w in (1, 2))
    untimed = [[{k: v for k, v in x.items() if k != "search_time_s"} for x in s.record["rounds"]] for s in (one, two)]
    assert untimed[0] == untimed[1] and untimed[0][0]["status"] == "overfit"
    assert one.record["status"] == two.record["status"] == "solved"
    assert one.program_text == two.program_text


def test_a_stop_during_the_evaluation_ends_the_rounds():
    evaluated = []
    s = run(one_seed_topoff(), eval_progress=evaluated.append, should_stop=lambda: bool(evaluated))
    assert s.record["status"] == "overfit" and "rounds" not in s.record and s.record["evaluated"]
