"""Loop-cycle skipping (CycleWatch) gives exactly the results of running every iteration."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pbrlang.domains.base import make
from pbrlang.lang.parser import parse
from pbrlang.runtime.interpreter import Interpreter
from pbrlang.runtime.outcome import Budget
from pbrlang.synth.program import Act, If, Program, While, from_ast, to_ast
from pbrlang.synth.rules import run_plain

ENVS = ["karel-cleanhouse", "karel-harvester", "karel-topoff", "karel-doorkey", "karel-stairclimber"]


def runs(domain, program: Program, seed: int, horizon: int | None = None):
    """(plain with cycle skipping, plain without, skill calls actually made with skipping)."""
    calls = [0]

    def counted(f):
        def g(world, *args):
            calls[0] += 1
            return f(world, *args)
        return g

    names = {n for n, _ in domain.signature.ground_skills()}
    skills = {n: counted(domain.skill(n)) for n in names}
    plain_skills = {n: domain.skill(n) for n in names}
    b = Budget(horizon=horizon).resolve(domain.horizon)
    alpha, mask = domain.abstraction(), (1 << len(domain.signature.ground_predicates())) - 1
    fast = run_plain(program, domain.reset(seed), skills, alpha, mask, b.horizon, b.fuel, cycles=domain.cycle_keys())
    slow = run_plain(program, domain.reset(seed), plain_skills, alpha, mask, b.horizon, b.fuel)
    return fast, slow, calls[0]


def same(fast, slow):
    assert (fast.status, fast.hole, fast.steps) == (slow.status, slow.hole, slow.steps)
    assert fast.reward == slow.reward
    assert fast.world.snapshot() == slow.world.snapshot()


@pytest.mark.parametrize("text", [
    "while (not present(marker)) { turnLeft(); }",  # spins in place: a cycle of 4 iterations
    "while (frontIsClear()) { put(marker); pickUp(marker); }",  # zero-reward round trip
    "while (not present(marker)) { move(); }",  # walks into a wall, then no-ops
    "while (not present(marker)) { while (frontIsClear()) { move(); } turnLeft(); }",
])
def test_spinning_loops_skip_to_the_budget_exactly(text):
    domain = make("karel-cleanhouse")
    prog = from_ast(parse(text), domain.signature)
    for seed in range(5):
        fast, slow, calls = runs(domain, prog, seed)
        same(fast, slow)
        # also equal to the reference interpreter (Fig. 8)
        ref = Interpreter(to_ast(prog, domain.signature, annotations=False), domain).run(domain.reset(seed))
        assert (ref.reward, ref.steps, ref.status) == (slow.reward, slow.steps, slow.status)
        if slow.status.is_budget:
            assert calls < slow.steps  # rounds were skipped, not run


ACTIONS = [("move", ()), ("turnLeft", ()), ("turnRight", ()), ("put", ("marker",)), ("pickUp", ("marker",))]
LITS = st.tuples(st.integers(0, 3), st.booleans())


def stmts(depth):
    act = st.sampled_from(ACTIONS).map(lambda a: Act(*a))
    if depth == 0:
        return st.lists(act, min_size=1, max_size=4).map(tuple)
    inner = stmts(depth - 1)
    stmt = st.one_of(
        act,
        st.builds(lambda c, b: While(c, b), LITS, inner),
        st.builds(lambda c, t, e: If(c, t, e), LITS, inner, st.one_of(st.just(()), inner)),
    )
    return st.lists(stmt, min_size=1, max_size=4).map(tuple)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(stmts(2), st.sampled_from(ENVS), st.integers(0, 50), st.sampled_from([None, 37, 500]))
def test_random_programs_same_with_and_without_skipping(body, env, seed, horizon):
    domain = make(env)
    fast, slow, _ = runs(domain, Program(body, 0), seed, horizon)
    same(fast, slow)
