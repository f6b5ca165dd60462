"""Worker pools start by fork, forkserver or spawn, and give the same results under each."""

from __future__ import annotations

import multiprocessing as mp
import sys
from pathlib import Path

import pytest

from pbrlang import parallel
from pbrlang.domains import base
from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.parallel import PoolAttempts, PoolEvaluator, PoolLeaves, start_method
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.synth import driver
from pbrlang.synth.leaves import SerialLeaves
from pbrlang.synth.sketch import ROOT, expand, nearest_leaf
from pbrlang.synth.task import Task

REPO = Path(__file__).parents[1]
METHODS = [m for m in ("fork", "forkserver", "spawn") if m in mp.get_all_start_methods()]
EXAMPLE = REPO / "examples" / "frozenlake"


def test_fork_by_default_and_forkserver_once_a_fork_unsafe_domain_was_made(monkeypatch):
    monkeypatch.delenv(parallel.START_METHOD_VAR, raising=False)
    monkeypatch.setattr(base, "_FORK_UNSAFE", set())
    monkeypatch.delitem(sys.modules, "torch", raising=False)  # the rl tests import it in this process
    assert start_method() == "fork"
    make("karel-maze")
    assert start_method() == "fork"  # Karel (and MiniGrid) are fork-safe
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.setitem(base._REGISTRY, "gl-lake", base.DomainSpec("gl-lake", "tests.test_pool_start:gl_lake"))
    make("gl-lake")
    assert base.fork_unsafe_domains() == {"gl-lake"} and start_method() == "forkserver"
    monkeypatch.setenv(parallel.START_METHOD_VAR, "spawn")
    assert start_method() == "spawn"
    monkeypatch.setenv(parallel.START_METHOD_VAR, "teleport")
    with pytest.raises(ValueError, match="PBRLANG_START_METHOD='teleport'"):
        start_method()


def gl_lake(**env_args):
    """The FrozenLake example, declared unsafe to fork (as a domain holding a GL context)."""
    from pbrlang_frozenlake import make_domain

    domain = make_domain(**env_args)
    domain.fork_safe = False
    return domain


@pytest.mark.parametrize("method", METHODS)
def test_evaluation_is_the_serial_one_under_each_start_method(method, monkeypatch):
    monkeypatch.setenv(parallel.START_METHOD_VAR, method)
    domain = make("karel-harvester")
    program = load(REPO / "programs" / "karel" / "harvester.pbr").linked()
    serial = SerialEvaluator().evaluate(program, domain, range(40))
    assert PoolEvaluator(2, min_seeds=1).evaluate(program, domain, range(40)).episodes == serial.episodes


def test_a_domain_registered_at_run_time_is_rebuilt_in_spawned_workers(monkeypatch):
    """Neither built in nor an entry point: the workers learn its registry entry."""
    monkeypatch.delenv(parallel.START_METHOD_VAR, raising=False)
    monkeypatch.setattr(base, "_FORK_UNSAFE", set())
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.setitem(base._REGISTRY, "gl-lake", base.DomainSpec("gl-lake", "tests.test_pool_start:gl_lake"))
    domain = make("gl-lake", map_name="8x8")
    assert start_method() == "forkserver"
    program = load(EXAMPLE / "frozenlake.pbr").linked()
    serial = SerialEvaluator().evaluate(program, domain, range(6))
    assert PoolEvaluator(2, min_seeds=1).evaluate(program, domain, range(6)).episodes == serial.episodes


@pytest.mark.parametrize("method", [m for m in METHODS if m != "fork"])
def test_leaf_searches_and_attempts_are_the_serial_ones_in_fresh_processes(method, monkeypatch):
    monkeypatch.setenv(parallel.START_METHOD_VAR, method)
    task = Task(env="karel-fourcorners", name="fc", predicates=("frontIsClear", "leftIsClear", "present(marker)"))
    domain = make(task.env)
    config = driver.configure(task, domain, 0)
    leaves = [nearest_leaf(expand(ROOT, c)) for c in ((0, True), (3, False))]
    serial = SerialLeaves(task.env, {}, config, domain=domain).simulate([(x, 60) for x in leaves])
    pool = PoolLeaves(task.env, {}, config, "prog", workers=2)
    try:
        got = pool.simulate([(x, 60) for x in leaves])
    finally:
        pool.close()
    assert [(r.quality, r.status, r.program, r.stats.candidates) for r in got] == [
        (r.quality, r.status, r.program, r.stats.candidates) for r in serial]

    attempts = PoolAttempts(task.env, {}, None, "pbr", 1)
    try:
        attempts.start(0, task, 0)
        msgs = []
        while not any(m[0] == "done" for m in msgs):
            msgs += attempts.receive(30)
    finally:
        attempts.close()
    result, _ = driver.Search(task, domain, None, 0, "pbr", 1).run(lambda s: None, lambda: False)
    done = next(m for m in msgs if m[0] == "done")
    assert done[2].program == result.program and done[2].stats.candidates == result.stats.candidates
