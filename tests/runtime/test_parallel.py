"""The process-pool evaluator gives exactly the serial results, seed by seed."""

from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.parallel import PoolEvaluator, default_workers, evaluator
from pbrlang.runtime.evaluate import SerialEvaluator

PROGRAMS = Path(__file__).parents[2] / "programs" / "karel"


def test_pool_evaluator_matches_serial():
    domain = make("karel-harvester")
    program = load(PROGRAMS / "harvester.pbr").linked()
    serial = SerialEvaluator().evaluate(program, domain, range(300))
    seen = []
    pooled = PoolEvaluator(2, min_seeds=1).evaluate(program, domain, range(300), progress=seen.append)
    assert pooled.episodes == serial.episodes and sum(seen) == 300


def test_small_jobs_and_one_worker_stay_in_process():
    assert isinstance(evaluator(1), SerialEvaluator)
    domain = make("karel-fourcorners")
    program = load(PROGRAMS / "fourcorners.pbr").linked()
    assert PoolEvaluator(2).evaluate(program, domain, range(10)).mean_reward == 1.0
    assert default_workers() >= 1
