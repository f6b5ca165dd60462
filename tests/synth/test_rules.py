"""Each synthesis rule on a small hand-built case, REDUCE's control rules, and Theorem 4.1."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pbrlang.domains.base import make
from pbrlang.domains.karel.maps import load
from pbrlang.lang.parser import parse
from pbrlang.runtime.abstraction import Conjunction
from pbrlang.runtime.outcome import Status
from pbrlang.synth import rules as R
from pbrlang.synth.complete import PBRProg, SearchConfig
from pbrlang.synth.program import Act, Hole, If, Program, Skip, While, from_ast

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
