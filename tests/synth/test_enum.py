"""The enumerative baselines EnumS and EnumR."""

from pbrlang.domains.base import make
from pbrlang.synth import driver
from pbrlang.synth.enum import EnumR, EnumS
from pbrlang.synth.program import Act, Hole, If, Program, While, cost
from pbrlang.synth.task import Task

TASK = Task(env="karel-fourcorners", name="fc", actions=("move", "turnLeft", "put(marker)"),
            predicates=("frontIsClear", "present(marker)"))


def setup():
    domain = make(TASK.env)
    return domain, driver.configure(TASK, domain, 0)


def test_enums_enumerates_by_increasing_cost_without_repeats():
    domain, config = setup()
    e = EnumS(domain, config)
    assert list(e.of_cost(1)) == [(Act("move"),), (Act("turnLeft"),), (Act("put", ("marker",)),)]
    two = list(e.of_cost(2))
    # 3 * 3 action pairs, plus if/while with a one-action body for 4 conditions each
    assert len(two) == 9 + 2 * 4 * 3 and len(set(two)) == len(two)
    assert all(cost(p) == 2 for p in two)
    r = e.run(max_candidates=200)
    assert r.status == "budget" and e.stats.candidates == 200 and e.level >= 2


def test_enumr_expands_every_production_at_the_reached_hole():
    domain, config = setup()
    e = EnumR(domain, Program((Hole(0),), 1), config)
    prods = list(e.statements(0, 1))
    kinds = [type(p[0][0]) if p[0] else None for p in prods]
    assert kinds.count(None) == 1 and kinds.count(Act) == 3
    assert kinds.count(If) == 8 and kinds.count(While) == 4  # if, if-else per condition; loops
    assert EnumR(domain, Program((Hole(0),), 1), config, loops=False).statements(0, 1).__class__  # generator
    assert not any(isinstance(p[0][0], While) for p in EnumR(domain, Program((Hole(0),), 1), config, loops=False).statements(0, 1) if p[0])


def test_sket_enumr_solves_fourcorners_on_its_sketch():
    task = Task(env="karel-fourcorners", name="fc", sketch="while (not present(marker)) { ??C1 } ??C2", eval_seeds=50)
    domain = make(task.env)
    r = driver.synthesize(task, domain, task.sketch, 0, method="sket+enumr", workers=1).record
    assert r["status"] == "solved" and r["eval_reward"] == 1.0 and r["method_label"] == "Sket+EnumR"
