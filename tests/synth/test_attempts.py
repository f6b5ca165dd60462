"""Restart attempts side by side (``parallel_restarts``): the same attempts and program as
one after another."""

import time

from pbrlang.domains.base import make
from pbrlang.synth import driver
from pbrlang.synth.task import Task

SKETCH = "while (not present(marker)) { ??C1 } ??C2"


def fourcorners(**kw):
    return Task(env="karel-fourcorners", sketch=SKETCH, name="fourcorners", eval_seeds=10, **kw)


def untimed(record):
    return [{k: v for k, v in a.items() if k != "search_time_s"} for a in record["attempts"]]


def run(task, workers, seed=2, **kw):
    return driver.synthesize(task, make(task.env), SKETCH, seed=seed, workers=workers, **kw)


def test_side_by_side_attempts_give_the_serial_attempts_and_program():
    for task in (fourcorners(restart_candidates=4, time_budget_s=60, parallel_restarts=True),
                 fourcorners(restart_candidates=4, restart_schedule="luby", time_budget_s=60)):
        serial, side = run(task, 1), run(task, 2)
        assert len(serial.record["attempts"]) > 2 and serial.record["status"] == "solved"
        assert side.record["attempt_workers"] == 2 and "attempt_workers" not in serial.record
        assert untimed(side.record) == untimed(serial.record)
        assert side.program_text == serial.program_text
        for key in ("status", "candidates", "evaluations", "train_seeds", "train_reward", "eval_reward"):
            assert side.record[key] == serial.record[key], key


def test_an_attempt_whose_limit_depends_on_the_ones_before_waits_for_them():
    """With ``max_candidates``, attempt k gets what attempts 0..k-1 left of it: the same as
    one after another, though the attempts before it stopped early (a batch past their limit)."""
    task = fourcorners(restart_candidates=4, max_candidates=21, time_budget_s=60, parallel_restarts=True)
    serial, side = run(task, 1), run(task, 2)
    assert untimed(side.record) == untimed(serial.record)
    assert sum(a["candidates"] for a in serial.record["attempts"]) >= 21 > 4 + 8
    assert side.program_text == serial.program_text


def test_the_default_runs_equal_and_luby_attempts_side_by_side():
    assert driver.parallel_restarts(fourcorners(restart_candidates=4, restart_growth=1))
    assert driver.parallel_restarts(fourcorners(restart_candidates=4, restart_schedule="luby"))
    assert not driver.parallel_restarts(fourcorners(restart_candidates=4))
    assert not driver.parallel_restarts(fourcorners(restart_candidates=4, restart_growth=1, parallel_restarts=False))


def test_a_stop_ends_the_attempts_running_and_reports_interrupted():
    task = Task(env="karel-cleanhouse", name="cleanhouse", eval_seeds=2, restart_candidates=10**6, restart_growth=1,
                time_budget_s=120)  # full PBR on CleanHouse: far longer than the stop takes
    start = time.perf_counter()
    s = driver.synthesize(task, make(task.env), None, seed=0, workers=2,
                          should_stop=lambda: time.perf_counter() > start + 1.0)
    assert time.perf_counter() - start < 20
    assert s.record["status"] == "interrupted" and s.record["attempt_workers"] == 2
    assert [a["status"] for a in s.record["attempts"]] == ["interrupted"]  # attempt 1 ran too: not used
