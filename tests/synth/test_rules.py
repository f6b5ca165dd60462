"""Each synthesis rule on a small hand-built case, REDUCE's control rules, and Theorem 4.1."""

import dataclasses
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pbrlang.domains.base import make
from pbrlang.domains.karel.maps import load
from pbrlang.lang import ast as A
from pbrlang.lang.parser import parse
from pbrlang.runtime.abstraction import Conjunction
from pbrlang.runtime.compiler import CompiledProgram
from pbrlang.runtime.interpreter import run_reference
from pbrlang.runtime.outcome import Budget, Status
from pbrlang.synth import rules as R
from pbrlang.synth.complete import PBRProg, SearchConfig
from pbrlang.synth.library import Library
from pbrlang.synth.program import Act, Hole, If, Program, Skip, While, from_ast
from tests.strategies import programs

DOMAIN = make("karel-fourcorners")
SIG = DOMAIN.signature
FRONT, LEFT, RIGHT, PRESENT = 0, 1, 2, 3  # ground predicate order
ALL = 0b1111
SKILLS = {n: DOMAIN.skill(n) for n, _ in SIG.ground_skills()}


def bits(front=0, left=0, right=0, present=0):
    return front << FRONT | left << LEFT | right << RIGHT | present << PRESENT


def state(**kw):
    return Conjunction(ALL, bits(**kw))


def conj(**kw):
    care = value = 0
    for name, v in kw.items():
        i = {"front": FRONT, "left": LEFT, "right": RIGHT, "present": PRESENT}[name]
        care |= 1 << i
        value |= int(v) << i
    return Conjunction(care, value)


CORRIDOR = """
#######
#>....#
#######
"""


def run(src_or_prog, world_text=CORRIDOR, horizon=100, fuel=100):
    prog = src_or_prog if isinstance(src_or_prog, Program) else from_ast(parse(src_or_prog), SIG)
    world = load(world_text)
    return R.reduce(prog, world, SKILLS, type(world).abstract_state, ALL, horizon, fuel), world


# ----- Fig. 9 ---------------------------------------------------------------------------


def test_action_hoare_annotates_a_new_action():
    a = R.action_hoare(Act("move"), state(front=1), state(front=0, present=1))
    assert a == Act("move", (), state(front=1), state(present=1))


def test_action_monitor_and_widen():
    a = Act("move", (), state(front=1), state(front=1))
    assert R.action_monitor(a, bits(front=1))
    assert not R.action_monitor(a, bits(front=0))
    w = R.action_widen(a, state(front=0))
    assert w.pre == a.pre and w.post == Conjunction(ALL & ~(1 << FRONT), 0)


def test_action_lazybranch_offers_the_disagreeing_literals():
    a = Act("move", (), state(front=1, left=1), state(left=1))
    assert R.action_lazybranch(a, bits(front=1, left=1), 7) is None  # phi(sigma) holds
    branch = R.action_lazybranch(a, bits(front=0, left=0), 7)
    assert branch.pending and branch.then == (Hole(7),)
    assert set(branch.options) == {(FRONT, False), (LEFT, False)}
    assert branch.cond in branch.options


def test_reduce_applies_hoare_then_widen_then_lazybranch():
    # Figs. 10-12: move along a corridor; the post widens when the front closes,
    # and at the wall the precondition fails, so a conditional is added before move.
    red, world = run("while (not present(marker)) { move(); skip }")
    assert red.status is Status.HOLE
    (loop,) = red.program.body
    branch, move = loop.body
    assert branch == If((FRONT, False), (Hole(red.hole),), (), True, ((FRONT, False),))
    assert move.pre == state(front=1, left=0, right=0, present=0)
    assert move.post == conj(left=0, right=0, present=0)  # widened: front dropped
    assert world.col == 5 and red.steps == 4


# ----- Fig. 13 ----------------------------------------------------------------------------


def test_join_finds_the_merge_point_of_fig14():
    cond = (FRONT, False)
    s1 = (
        Act("put", ("marker",), state(), state(present=1)),
        Act("turnLeft", (), state(present=1), state(front=1, left=1, present=1)),
        Act("move", (), state(front=1, left=1, present=1), state(front=1, left=1)),
        Skip(),
    )
    s2 = (Act("move", (), state(front=1, left=1), conj(left=1)), Act("turnRight"))
    branch, merged, rest = R.join(cond, s1, s2)
    assert branch.then == s1[:2] and branch.orelse == () and not branch.pending
    assert merged == Act("move", (), state(front=1, left=1, present=1).join(state(front=1, left=1)), conj(left=1))
    assert rest == (Act("turnRight"),)
    assert R.if_merge(cond, s1, s2) == (branch, merged, Act("turnRight"))


def test_if_merge_fail_without_a_merge_point():
    cond = (FRONT, False)
    s1 = (Act("put", ("marker",), state(), state(present=1)), Skip())
    assert R.if_merge(cond, s1, (Act("move", (), state(), state()),)) is None
    # same action, but its postcondition was never seen there: no merge either
    s1 = (Act("move", (), state(), state(present=1)), Skip())
    assert R.if_merge(cond, s1, (Act("move", (), state(), state(present=0)),)) is None
    assert R.if_merge(cond, (Skip(),), (Act("move", (), state(), state()),)) is None


def test_return_join_rejoins_a_finished_branch_at_the_return_after_it():
    """The extension for a solved hole: S1 ends where the step is done, and S2 goes on to
    a ``return``, so the branch rejoins there (IF-MERGE itself fails: return has no post)."""
    cond = (FRONT, False)
    s1 = (Act("turnLeft", (), state(), state(left=1)), Act("put", ("marker",), state(left=1), state(present=1)), Skip())
    ret = Act("return", (), conj(front=1, present=0), None)
    s2 = (Act("move", (), state(front=1), state()), ret, Act("turnRight"))
    assert R.if_merge(cond, s1, s2) is None
    out = R.return_join(cond, s1, s2, state(present=1))
    branch, merged = out[:2]
    assert branch == If(cond, s1[:2], s2[:1], False, (), None, merged.pre)  # if (b) {S1'} else {move}
    assert merged.name == "return" and merged.pre == conj(front=1).join(state(present=1)) and merged.post is None
    assert merged.pre.holds(state(present=1).value)  # the return then runs where S1 ended
    assert out[2:] == (Act("turnRight"),)  # S2'' goes on after the return (dead code, as in S2)
    assert R.return_join(cond, s1, s2[:1], state()) is None  # no return after the conditional
    assert R.return_join(cond, s1[:2], s2, state()) is None  # S1 not completed with skip


def test_if_erase_joins_the_common_action():
    pending = If((FRONT, False), (Act("move"), Hole(3)), (), True)
    s2 = (Act("move", (), state(front=1), state(front=1)),)
    assert R.if_erase_applies(pending, s2)
    assert not R.if_erase_applies(If((FRONT, False), (Act("turnLeft"), Hole(3)), (), True), s2)
    erased = R.if_erase(pending.then[0], s2[0], state(front=0), state(front=0))
    assert erased == Act("move", (), conj(left=0, right=0, present=0), conj(left=0, right=0, present=0))


def test_reduce_if_merge_and_if_t_if_f():
    # if (not frontIsClear()) { turnLeft(); turnLeft(); move(); skip } before move: merges at move
    prog = Program(
        (
            While(
                (PRESENT, False),
                (If((FRONT, False), (Act("turnLeft"), Act("turnLeft"), Act("move"), Skip()), (), True),
                 Act("move", (), state(front=1), conj(left=0, right=0, present=0))),
            ),
        ),
        5,
    )
    red, world = run(prog, fuel=12)
    loop = red.program.body[0]
    branch, move = loop.body
    assert not branch.pending and branch.then == (Act("turnLeft", (), branch.then[0].pre, branch.then[0].post),
                                                  Act("turnLeft", (), branch.then[1].pre, branch.then[1].post))
    assert red.status is Status.FUEL  # the merged loop walks back and forth (IF-T and IF-F)
    assert move.pre == state(front=1)  # phi_k |_| phi_j: both branches reach move with the front clear


def test_reduce_if_merge_fail_prunes():
    red, _ = run(Program((While((PRESENT, False), (If((FRONT, False), (Act("turnLeft"), Skip()), (), True),
                                                     Act("move", (), state(front=1), conj()))),), 5))
    assert red.program is None


def test_reduce_if_erase_removes_the_conditional():
    prog = Program((While((PRESENT, False), (If((FRONT, False), (Act("move"), Hole(4)), (), True, ((FRONT, False),)),
                                             Act("move", (), state(front=1), conj(left=0, right=0, present=0)))),), 5)
    red, _ = run(prog, fuel=8)
    (loop,) = red.program.body
    assert [type(s) for s in loop.body] == [Act] and loop.body[0].pre == conj(left=0, right=0, present=0)
    assert red.status is Status.FUEL


# ----- Fig. 16 / 17 -------------------------------------------------------------------------


def test_while_synth_prunes_a_body_that_runs_once():
    assert R.while_synth_prunes(False) and not R.while_synth_prunes(True)
    red, _ = run("while (not present(marker)) { put(marker); skip }")
    assert red.program is None


def test_while_skip_sketch1_and_comp1():
    red, world = run("while (present(marker)) { move(); } ??C3 move();")  # WHILE-SKIP, then COMP1 stops
    assert red.status is Status.HOLE and red.hole == 3 and red.steps == 0
    red, _ = run("while (not present(marker)) { move(); ??C1 } move();")  # WHILE-SKETCH1
    assert red.hole == 1 and red.steps == 1


def test_while_sketch2_and_comp2():
    red, world = run("while (frontIsClear()) { move(); } turnLeft(); ??C9")
    assert red.hole == 9 and red.steps == 5 and world.col == 5  # loop ran 4 times, then COMP2
    loop = red.program.body[0]
    assert loop.pre == state(front=1) and loop.post == state(front=0)  # COMPOUND-HOARE


# ----- Theorem 4.1 ---------------------------------------------------------------------------

SKETCHES = [
    "while (not present(marker)) { ??C1 } ??C2",
    "while (frontIsClear()) { ??C1 } ??C2",
    "??C0 while (not frontIsClear()) { ??C1 } ??C2",
    "while (leftIsClear()) { while (present(marker)) { ??C1 } ??C2 } ??C3",
]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(SKETCHES), st.sampled_from(["karel-fourcorners", "karel-harvester", "karel-maze", "karel-topoff"]),
       st.lists(st.integers(0, 10), min_size=1, max_size=14), st.integers(0, 3))
def test_soundness_theorem_4_1(sketch, env_id, choices, seed_index):
    """If sigma, S |> S', sigma', r then <sigma, S'> => sigma', r."""
    domain = make(env_id)
    sig = domain.signature
    cfg = SearchConfig(actions=sig.ground_skills() + (("return", ()),), predicate_mask=ALL, train_seeds=(0, 1, 2, 3))
    search = PBRProg(domain, from_ast(parse(sketch), sig), cfg)
    prog = search.best
    for choice in choices:
        red = search.reduce(prog, seed_index)
        if red.program is None:
            return
        plain = search.plain(red.program, seed_index)
        from pbrlang.synth.rules import run_plain

        plain = run_plain(red.program, domain.reset(cfg.train_seeds[seed_index]), search.skills, search.alpha, ALL,
                          search.budget.horizon, search.budget.fuel)
        assert plain.world.snapshot() == red.world.snapshot()
        assert plain.reward == pytest.approx(red.reward, abs=1e-12)
        assert (plain.status, plain.hole, plain.steps) == (red.status, red.hole, red.steps)
        if red.hole is None:
            return
        options = list(search.expansions(red.program, red.hole))
        prog = options[choice % len(options)]


# ----- budgets: REDUCE stops where the interpreter stops -------------------------------------


def with_procedures(src: str, domain, budget: Budget = Budget(), seed: int = 0, cycles: bool = False):
    """``src``'s main body run by REDUCE and by the plain run, its procedures offered as a
    library (§4.3), beside the interpreter and the compiled path on the whole program."""
    prog = parse(src)
    lib = Library(Path("."), {p.name: p for p in prog.procedures}, {p.name: p.name for p in prog.procedures})
    sig = lib.signature(domain.signature)
    skills = {s.name: domain.skill(s.name) for s in domain.signature.skills}
    skills.update(lib.skills(sig))
    body = from_ast(A.Program(body=prog.body), sig)
    alpha, mask = domain.abstraction(), (1 << len(domain.signature.ground_predicates())) - 1
    b = budget.resolve(domain.horizon)
    keys = domain.cycle_keys() if cycles else None
    red = R.reduce(body, domain.reset(seed), skills, alpha, mask, b.horizon, b.fuel, keys, budget=b)
    plain = R.run_plain(body, domain.reset(seed), skills, alpha, mask, b.horizon, b.fuel, cycles=keys, budget=b)
    ref = run_reference(prog, domain, seed, budget)
    fast = CompiledProgram(prog, domain, budget).run_seed(seed)
    return red, plain, ref, fast


def agree(red, plain, ref, fast):
    for out in (red, plain, fast):
        assert (out.status, out.steps, out.iterations) == (ref.status, ref.steps, ref.iterations)
        assert out.reward == pytest.approx(ref.reward, abs=1e-12)
    return ref.status


HARVESTER = make("karel-harvester")


def test_reduce_stops_library_recursion_at_the_depth_limit():
    """Recursion in a library procedure ends with ``depth`` (not Python's RecursionError)."""
    limit = sys.getrecursionlimit()
    for src in ["def spin(o: Marker) { spin(o); } spin(marker);",
                "def ping(o: Marker) { pong(o); } def pong(o: Marker) { ping(o); } ping(marker);",
                "def deep(o: Marker) { if (frontIsClear()) { while (frontIsClear()) { if (present(o)) { deep(o); }"
                " else { deep(o); } } } } deep(marker);"]:
        assert agree(*with_procedures(src, HARVESTER)) is Status.DEPTH
    assert sys.getrecursionlimit() == limit


def test_synthesis_offered_recursive_procedures_searches_on(tmp_path):
    """``synth --lib`` with ``spin`` and ``ping``/``pong``: their calls stop at the depth limit."""
    from pbrlang.synth import driver
    from pbrlang.synth.task import load_task

    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "spin.pbr").write_text("def spin(o: Marker) { spin(o); }\n")
    (tmp_path / "lib" / "ping.pbr").write_text("def ping(o: Marker) { pong(o); }\ndef pong(o: Marker) { ping(o); }\n")
    (tmp_path / "t.toml").write_text(
        'env = "karel-cleanhouse"\nlibrary = "lib"\nsketch = "??C"\n'
        'actions = ["move", "turnLeft", "spin(marker)", "ping(marker)"]\n'
        '[search]\nmax_candidates = 150\n[output]\neval_seeds = 3\ndir = "out"\n')
    task = load_task(tmp_path / "t.toml")
    s = driver.synthesize(task, make(task.env), task.sketch, 0, method="prog", workers=1)
    assert s.record["status"] == "budget" and s.record["candidates"] >= 150
    assert set(s.record["eval_budget_stops"]) <= {st.value for st in Status if st.is_budget}


def test_reduce_counts_library_calls_against_the_fuel():
    expo = "".join(f"def f{i}() {{ f{i + 1}(); f{i + 1}(); }}\n" for i in range(40)) + "def f40() { skip; }\nf0();"
    red, plain, ref, fast = with_procedures(expo, HARVESTER)
    assert agree(red, plain, ref, fast) is Status.FUEL and ref.iterations == Budget().resolve(HARVESTER.horizon).fuel
    loop = "def f() { skip; } while (frontIsClear()) { f(); }"
    assert agree(*with_procedures(loop, HARVESTER, Budget(fuel=100))) is Status.FUEL


@pytest.mark.parametrize("src, budget, status", [
    ("while (frontIsClear()) { turnLeft(); turnRight(); }", Budget(sim_steps=7), Status.SIM_STEPS),
    ("while (frontIsClear()) { turnLeft(); turnRight(); }", Budget(sim_steps=70, horizon=50), Status.HORIZON),
    ("def t() { turnLeft(); turnRight(); } while (frontIsClear()) { t(); }", Budget(sim_steps=9), Status.SIM_STEPS),
    ("def t() { turnLeft(); t(); } t();", Budget(max_depth=5), Status.DEPTH),
    ("def t() { turnLeft(); turnRight(); } while (frontIsClear()) { t(); }", Budget(), Status.HORIZON),
])
def test_reduce_stops_with_the_interpreters_status(src, budget, status):
    for cycles in (False, True):
        assert agree(*with_procedures(src, HARVESTER, budget, cycles=cycles)) is status


def test_reduce_reads_the_worlds_simulator_step_counter():
    from tests.runtime.test_interpreter import TickDomain

    red, plain, ref, fast = with_procedures("while (clear()) { go(); wait(); }", TickDomain(), Budget(sim_steps=10))
    assert agree(red, plain, ref, fast) is Status.SIM_STEPS
    assert red.world.sim_steps == plain.world.sim_steps == ref.sim_steps == 11


def test_reduce_stops_on_the_time_budget():
    budget = Budget(horizon=10**12, fuel=10**12, seconds=0.05)
    for src in ["while (frontIsClear()) { turnLeft(); turnRight(); }",  # cycle skipping would jump to the horizon
                "while (frontIsClear()) { if (not frontIsClear()) { move(); } }"]:
        red, plain, ref, fast = with_procedures(src, HARVESTER, budget, cycles=True)
        assert red.status is plain.status is ref.status is fast.status is Status.SECONDS
        assert 0.05 <= plain.seconds < 2


# ----- worlds that cannot copy: replay from reset ------------------------------------------------


def search_result(task_file: str, candidates: int):
    from pbrlang.synth import driver
    from pbrlang.synth.task import load_task

    task = load_task(Path(__file__).parents[2] / "tasks" / "karel" / task_file)
    domain = make(task.env)
    search = PBRProg(domain, driver.sketch_program(task.sketch, domain), driver.configure(task, domain, 0))
    res = search.run(max_candidates=candidates)
    stats = dataclasses.replace(res.stats, elapsed=0.0)
    return res.status, res.program, res.train_reward, res.seeds_solved, stats


@pytest.mark.parametrize("task_file, candidates", [("fourcorners.toml", 10**6), ("harvester.toml", 400)])
def test_replay_from_reset_gives_the_results_of_copying(monkeypatch, task_file, candidates):
    """EVAL resumes a child's run from its parent's state; where worlds cannot copy it
    replays the parent's skill calls from reset instead: the same search, number for number."""
    from pbrlang.domains.karel.world import KarelWorld
    from pbrlang.synth import complete

    copying = search_result(task_file, candidates)
    replays = []

    def counting(program, chain, stopped, *args, **kw):
        replays.append(stopped.log is not None)
        return R.resume_plain(program, chain, stopped, *args, **kw)

    monkeypatch.setattr(KarelWorld, "copyable", False, raising=False)
    monkeypatch.setattr(complete, "resume_plain", counting)
    replaying = search_result(task_file, candidates)
    assert replays and all(replays)
    assert replaying == copying


def test_resume_needs_restart_for_a_world_that_cannot_copy(monkeypatch):
    from pbrlang.domains.karel.world import KarelWorld

    monkeypatch.setattr(KarelWorld, "copyable", False, raising=False)
    prog = from_ast(parse("move(); ??C1"), SIG)
    stopped = R.run_plain(prog, DOMAIN.reset(0), SKILLS, DOMAIN.abstraction(), ALL, 100, 100)
    assert stopped.log == [(SKILLS["move"], ())]
    with pytest.raises(ValueError, match="restart"):
        R.resume_plain(prog, [(prog.body, 1)], stopped, SKILLS, DOMAIN.abstraction(), 100, 100)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(programs(annotations=False, holes=False, extended=False, recursive=True), st.integers(0, 20),
       st.builds(Budget, st.integers(0, 200), st.integers(0, 300), st.integers(0, 8), st.none() | st.integers(0, 60)))
def test_plain_runs_agree_with_the_interpreter_under_every_budget(prog, seed, budget):
    """EVAL's plain runs (library procedures included, recursive ones too) stop where the
    interpreter stops, with the same status and counts."""
    typed = A.Program(prog.body, tuple(dataclasses.replace(p, params=tuple(dataclasses.replace(x, type="Marker")
                                                                              for x in p.params))
                                       for p in prog.procedures))
    lib = Library(Path("."), {p.name: p for p in typed.procedures}, {p.name: p.name for p in typed.procedures})
    sig = lib.signature(HARVESTER.signature)
    skills = {s.name: HARVESTER.skill(s.name) for s in HARVESTER.signature.skills}
    skills.update(lib.skills(sig))
    b = budget.resolve(HARVESTER.horizon)
    plain = R.run_plain(from_ast(A.Program(body=typed.body), sig), HARVESTER.reset(seed), skills,
                        HARVESTER.abstraction(), 0b1111, b.horizon, b.fuel, budget=b)
    ref = run_reference(typed, HARVESTER, seed, budget)
    assert (plain.status, plain.steps, plain.iterations) == (ref.status, ref.steps, ref.iterations)
    assert plain.reward == pytest.approx(ref.reward, abs=1e-12)
    assert plain.world.snapshot() == ref.world.snapshot()
