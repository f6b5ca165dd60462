"""The interpreter (Fig. 8 semantics), its budgets, holes, return, procedures and traces,
and the compiled fast path's agreement with it."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pbrlang.domains.base import make
from pbrlang.lang import ast as A
from pbrlang.lang.parser import parse
from pbrlang.runtime.compiler import CompiledProgram
from pbrlang.runtime.interpreter import Interpreter, run_reference
from pbrlang.runtime.outcome import Budget, Status
from tests.strategies import programs


@pytest.fixture(scope="module")
def harvester():
    return make("karel-harvester")


def both(src_or_prog, domain, seed=0, budget=Budget()):
    prog = parse(src_or_prog) if isinstance(src_or_prog, str) else src_or_prog
    ref = run_reference(prog, domain, seed, budget)
    fast = CompiledProgram(prog, domain, budget).run_seed(seed)
    return ref, fast


def same(ref, fast):
    assert (ref.status, ref.steps, ref.iterations) == (fast.status, fast.steps, fast.iterations)
    assert ref.reward == pytest.approx(fast.reward, abs=1e-12)
    assert ref.world.snapshot() == fast.world.snapshot()
    assert ref.node is fast.node or (ref.node == fast.node and ref.node.span == fast.node.span)


def test_action_sequence_collects_rewards(harvester):
    ref, fast = both("pickUp(marker); move(); pickUp(marker);", harvester)
    same(ref, fast)
    assert ref.status is Status.FINISHED and ref.steps == 3
    assert ref.reward == pytest.approx(2 / 36)


def test_horizon_ends_a_loop_that_spins(harvester):
    ref, fast = both("while (present(marker)) { turnLeft(); turnLeft(); }", harvester, budget=Budget(horizon=50))
    same(ref, fast)
    assert ref.status is Status.HORIZON and ref.steps == 50
    assert ref.node == A.Call("turnLeft") and ref.node.span.line == 1
    assert "horizon" in ref.describe() and "1:" in ref.describe()


def test_fuel_ends_a_loop_without_actions(harvester):
    ref, fast = both("while (frontIsClear()) { if (not frontIsClear()) { move(); } }", harvester, budget=Budget(fuel=1234))
    same(ref, fast)
    assert ref.status is Status.FUEL and ref.iterations == 1234 and ref.steps == 0
    assert isinstance(ref.node, A.While)


def test_depth_limit_ends_infinite_recursion(harvester):
    ref, fast = both("def f() { f(); } f();", harvester, budget=Budget(max_depth=40))
    same(ref, fast)
    assert ref.status is Status.DEPTH and ref.steps == 0


def test_recursion_that_acts_ends_by_a_budget(harvester):
    ref, fast = both("def f() { turnLeft(); f(); } f();", harvester)
    same(ref, fast)
    assert ref.status.is_budget


def test_hole_stops_with_the_state_reached(harvester):
    ref, fast = both("pickUp(marker); move(); ??C2 move();", harvester)
    same(ref, fast)
    assert ref.status is Status.HOLE and ref.node == A.Hole("C", 2) and ref.steps == 2
    assert ref.world.pos == harvester.reset(0).pos + 1  # moved one cell east
    assert not ref.complete


def test_return_ends_the_program_but_only_the_procedure_inside_one(harvester):
    ref, fast = both("pickUp(marker); return; move();", harvester)
    same(ref, fast)
    assert ref.status is Status.RETURNED and ref.steps == 1
    ref, fast = both("def f() { turnLeft(); return; turnLeft(); } f(); move();", harvester)
    same(ref, fast)
    assert ref.status is Status.FINISHED and ref.steps == 2


def test_procedure_object_parameters(harvester):
    ref, fast = both("def take(o) { if (present(o)) { pickUp(o); } } take(marker); move(); take(marker);", harvester)
    same(ref, fast)
    assert ref.reward == pytest.approx(2 / 36)


def test_episode_end_stops_the_program():
    sc = make("karel-stairclimber")
    prog = parse((__import__("pathlib").Path(__file__).parents[1] / "data/paper/fig25_stairclimber.pbr").read_text())
    ref, fast = both(prog, sc, seed=3)
    same(ref, fast)
    assert ref.status is Status.TERMINATED and ref.reward == 1.0


def test_trace_records_actions_rewards_and_abstract_states(harvester):
    prog = parse("pickUp(marker); turnLeft();")
    out = Interpreter(prog, harvester).run(harvester.reset(0), trace=True)
    assert [s.action for s in out.trace] == ["pickUp(marker)", "turnLeft()"]
    assert out.trace[0].reward == pytest.approx(1 / 36)
    alpha = harvester.abstraction()
    present_bit = 1 << 3  # ground predicates: front, left, right, present(marker)
    assert out.trace[0].alpha_before & present_bit and not out.trace[0].alpha_after & present_bit
    assert out.trace[1].alpha_after == alpha(out.world)
    assert [s.span.column for s in out.trace] == [1, 17]


def test_deeply_nested_programs_compile(harvester):
    depth = 90
    src = "while (frontIsClear()) { if (present(marker)) {" * (depth // 2) + "pickUp(marker); move();" + "} }" * (depth // 2)
    ref, fast = both(src, harvester)
    same(ref, fast)
    assert ref.steps > 0


# ----- fuel for calls, simulator steps and seconds ------------------------------------------


def expo(levels: int) -> str:
    """Procedures that each call the next twice and never act: 2^levels calls."""
    defs = "".join(f"def f{i}() {{ f{i + 1}(); f{i + 1}(); }}\n" for i in range(levels))
    return defs + f"def f{levels}() {{ skip; }}\nf0();"


def test_fuel_counts_procedure_calls(harvester):
    ref, fast = both(expo(12), harvester, budget=Budget(fuel=1000))
    same(ref, fast)
    assert ref.status is Status.FUEL and ref.iterations == 1000 and ref.steps == 0
    assert "procedure calls" in ref.describe()
    ref, fast = both(expo(40), harvester)  # 2^40 calls: the default fuel ends it at once
    same(ref, fast)
    assert ref.status is Status.FUEL and ref.iterations == Budget().resolve(harvester.horizon).fuel


def test_calls_and_iterations_share_the_fuel(harvester):
    src = "def f() { skip; } while (frontIsClear()) { f(); }"
    ref, fast = both(src, harvester, budget=Budget(fuel=100))
    same(ref, fast)
    assert ref.status is Status.FUEL and ref.iterations == 100
    assert isinstance(ref.node, A.While)  # 50 iterations and 50 calls; the 51st iteration has none left


class TickWorld:
    """A world whose skills run several simulator steps, as a controller skill does."""

    def __init__(self):
        self.done, self.sim_steps = False, 0

    def copy(self):
        new = TickWorld()
        new.done, new.sim_steps = self.done, self.sim_steps
        return new


class TickDomain(__import__("pbrlang.domains.base", fromlist=["Domain"]).Domain):
    """``go()`` runs 3 simulator steps, ``wait()`` one; ``clear()`` always holds."""

    from pbrlang.lang.signature import PredicateSig, Signature, SkillSig

    signature = Signature((), (PredicateSig("clear"),), (SkillSig("go"), SkillSig("wait")))
    horizon = 100
    STEPS = {"go": 3, "wait": 1}

    def reset(self, seed):
        return TickWorld()

    def predicate(self, name):
        return lambda world: True

    def skill(self, name):
        n = self.STEPS[name]

        def run(world):
            world.sim_steps += n
            return 0.5

        return run


def test_sim_steps_budget_counts_the_worlds_steps():
    ref, fast = both("while (clear()) { go(); wait(); }", TickDomain(), budget=Budget(sim_steps=10))
    # go() to 3, wait() to 4, 7, 8, 11: the next wait() finds the budget spent
    assert (ref.status, ref.steps, ref.sim_steps, ref.reward) == (Status.SIM_STEPS, 5, 11, 2.5)
    assert (fast.status, fast.steps, fast.sim_steps, fast.reward) == (ref.status, 5, 11, 2.5)
    assert fast.iterations == ref.iterations == 3 and fast.node is ref.node == A.Call("wait")
    assert "11 steps" in ref.describe()


def test_sim_steps_are_skill_calls_for_a_world_without_a_counter(harvester):
    ref, fast = both("while (frontIsClear()) { turnLeft(); turnRight(); }", harvester, budget=Budget(sim_steps=7))
    same(ref, fast)
    assert ref.status is Status.SIM_STEPS and ref.steps == ref.sim_steps == 7
    ref, fast = both("pickUp(marker); move();", harvester, budget=Budget(sim_steps=7))
    same(ref, fast)
    assert ref.status is Status.FINISHED and ref.sim_steps == 2


@pytest.mark.parametrize("src", ["while (frontIsClear()) { turnLeft(); turnRight(); }",
                                 "while (frontIsClear()) { if (not frontIsClear()) { move(); } }",
                                 expo(40)])
def test_seconds_budget_ends_a_run_in_time(harvester, src):
    budget = Budget(horizon=10**12, fuel=10**12, seconds=0.05)
    ref, fast = both(src, harvester, budget=budget)
    for out in (ref, fast):
        assert out.status is Status.SECONDS and 0.05 <= out.seconds < 2
        assert "time budget" in out.describe()


def test_a_run_reports_its_seconds_under_a_time_budget(harvester):
    ref, fast = both("pickUp(marker); move();", harvester, budget=Budget(seconds=5))
    assert ref.status is fast.status is Status.FINISHED and 0 < ref.seconds < 1 and 0 < fast.seconds < 1
    ref, fast = both("pickUp(marker); move();", harvester)
    assert ref.seconds is fast.seconds is None  # no clock reads without a time budget


def budgets():
    """Budgets in the deterministic units (seconds are tested on their own above)."""
    return st.builds(Budget, st.just(200) | st.integers(0, 200), st.just(300) | st.integers(0, 300),
                     st.just(8) | st.integers(0, 8), st.none() | st.integers(0, 60))


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(programs(annotations=False, recursive=True),
       st.sampled_from(["karel-harvester", "karel-fourcorners", "karel-maze", "karel-topoff"]), st.integers(0, 50),
       budgets())
def test_compiled_agrees_with_reference(prog, env_id, seed, budget):
    """On random programs whose procedures call each other (recursion included), under
    budgets in every unit."""
    ref, fast = both(prog, make(env_id), seed, budget)
    same(ref, fast)
    assert ref.sim_steps == fast.sim_steps == ref.steps


def test_an_evaluation_counts_budget_stops_by_unit(harvester):
    from pbrlang.runtime.evaluate import SerialEvaluator

    prog = parse("while (frontIsClear()) { turnLeft(); turnRight(); }")
    ev = SerialEvaluator().evaluate(prog, harvester, range(3), Budget(sim_steps=5))
    assert ev.budget_stops == 3 and ev.budget_stops_by == {"sim_steps": 3}
    assert ev.total_sim_steps == 15 and [e.sim_steps for e in ev.episodes] == [5, 5, 5]
    summary = ev.summary()
    assert summary["budget_stops_by"] == {"sim_steps": 3} and summary["total_sim_steps"] == 15
    ev = SerialEvaluator().evaluate(parse("def f() { f(); } f();"), harvester, range(2), Budget(max_depth=3))
    assert ev.budget_stops_by == {"depth": 2}
