"""The search-loop protocol: every search stops at its time budget and at a stop request,
also in the middle of a large step (an MCTS round whose leaf search has a huge budget)."""

import dataclasses
import json
import math
import time

import pytest

from pbrlang.domains.base import make
from pbrlang.parallel import PoolLeaves
from pbrlang.synth import driver
from pbrlang.synth.enum_sketches import EnumSketches
from pbrlang.synth.leaves import SerialLeaves
from pbrlang.synth.loop import Limits, Status
from pbrlang.synth.mcts import PBRSket
from pbrlang.synth.task import Task

NOPICK = Task(env="karel-cleanhouse", name="nopick", actions=("move", "turnLeft", "turnRight", "put(marker)", "return"),
              predicates=("frontIsClear", "leftIsClear", "rightIsClear", "present(marker)"), sim_candidates=10**18)
"""CleanHouse without pickUp(marker): never solved; one leaf search of 10**18 candidates."""

SLACK_S = 3.0


def setup(task=NOPICK):
    domain = make(task.env)
    config = driver.configure(task, domain, 0)
    return domain, config, driver.sket_config(task, config, domain)


def test_status_values_are_the_record_strings():
    assert [s.value for s in Status] == ["solved", "budget", "exhausted", "interrupted", "overfit"]
    assert json.dumps({"status": Status.BUDGET}) == '{"status": "budget"}' and Status.SOLVED == "solved"


def test_limits_reject_a_nan_time_budget():
    with pytest.raises(ValueError, match="NaN"):
        Limits(math.nan, None, None)


def test_the_time_budget_holds_inside_an_mcts_round():
    domain, config, sk = setup()
    search = PBRSket(SerialLeaves(NOPICK.env, {}, config, domain=domain), sk)
    t = time.perf_counter()
    r = search.run(time_budget=0.5)
    assert time.perf_counter() - t < 0.5 + SLACK_S
    assert r.status == Status.BUDGET and r.best is not None and r.stats.candidates > 0


def test_a_stop_request_holds_inside_an_mcts_round_of_a_pool():
    domain, config, sk = setup()
    leaves = PoolLeaves(NOPICK.env, {}, config, "prog", 2)
    try:
        search = PBRSket(leaves, dataclasses.replace(sk, batch=2))
        t = time.perf_counter()
        r = search.run(should_stop=lambda: time.perf_counter() - t > 0.5)
        assert time.perf_counter() - t < 0.5 + SLACK_S
    finally:
        leaves.close()
    assert r.status == Status.INTERRUPTED and r.best is not None and r.best.status == Status.INTERRUPTED


def test_the_time_budget_holds_inside_a_leaf_of_enums_prog():
    domain, config, sk = setup()
    search = EnumSketches(domain, config, sk)
    t = time.perf_counter()
    r = search.run(time_budget=0.5)
    assert time.perf_counter() - t < 0.5 + SLACK_S and r.status == Status.BUDGET


def test_a_task_solved_by_the_empty_program_is_refused_not_reported_solved():
    from pbrlang.lang.errors import PbrError

    task = Task(env="karel-fourcorners", name="nothing", threshold=-1.0, eval_seeds=3)
    with pytest.raises(PbrError, match="solved before any action"):
        driver.synthesize(task, make(task.env), None, method="pbr")
