"""Loop sketches (eq. 5): expansion, leaves, the simulation heuristic, enumeration by cost."""

from hypothesis import given, settings
from hypothesis import strategies as st

from pbrlang.synth import sketch as K
from pbrlang.synth.program import Hole, While

CONDS = ((0, True), (0, False), (3, False))
NAMES = ["frontIsClear()", "leftIsClear()", "rightIsClear()", "present(marker)"]


def test_expand_leftmost_and_leaf():
    one = K.expand(K.ROOT, (3, False))
    assert one == (While((3, False), (K.S,)), K.S)
    assert not K.is_leaf(one)
    nested = K.expand(one, (3, False))  # the leftmost ??S is the loop body
    assert K.to_text(nested, NAMES) == "while (not present(marker)) { while (not present(marker)) { ??S }; ??S }; ??S"
    assert K.to_text(K.nearest_leaf(nested), NAMES) == (
        "while (not present(marker)) { while (not present(marker)) { ??C }; ??C }; ??C"  # CleanHouse's sketch
    )
    assert K.is_leaf(K.nearest_leaf(nested)) and K.loops(nested) == 2
    assert K.expand(K.ROOT, None) == (K.C,)
    with_hole = K.expand(K.ROOT, (0, True), leading_hole=True)
    assert K.to_text(with_hole, NAMES) == "??C; while (frontIsClear()) { ??S }; ??S"


def test_productions_respect_max_loops():
    assert K.productions(CONDS, K.ROOT, 1) == (None,) + CONDS
    assert K.productions(CONDS, K.expand(K.ROOT, (0, True)), 1) == (None,)


def test_productions_without_nesting_keep_loop_bodies_straight():
    one = K.expand(K.ROOT, (0, True))  # the leftmost ??S is the loop body
    assert K.productions(CONDS, one, 2, nested=False) == (None,)
    assert K.productions(CONDS, one, 2) == (None,) + CONDS
    after = K.expand(one, None)  # while (frontIsClear()) { ??C }; ??S: a loop may follow
    assert K.productions(CONDS, after, 2, nested=False) == (None,) + CONDS


def test_productions_leave_out_opening_loops_that_never_run():
    """alpha = 0b0001 and 0b1001 at the training starts: frontIsClear holds in both,
    present(marker) in one, so only `while (not frontIsClear())` can never run."""
    starts = (0b0001, 0b1001)
    assert K.productions(CONDS, K.ROOT, 1, starts) == (None, (0, True), (3, False))
    assert K.productions(CONDS, K.ROOT, 1, (0b1001,)) == (None, (0, True))
    inner = K.expand(K.ROOT, (0, True))  # a loop body does not start the program
    assert K.productions(CONDS, inner, 2, starts) == (None,) + CONDS


def test_to_program_numbers_holes_in_order():
    leaf = K.nearest_leaf(K.expand(K.expand(K.ROOT, (3, False)), (3, False)))
    prog = K.to_program(leaf)
    w = prog.body[0]
    assert w.body[0].body == (Hole(0),) and w.body[1] == Hole(1) and prog.body[1] == Hole(2)
    assert prog.next_hole == 3


def test_enumeration_by_cost_counts_and_order():
    leaves = list(K.enumerate_by_cost(CONDS, 2))
    # cost 0: ??C; cost 1: one loop per condition; cost 2: nested or in sequence (2 * 3 * 3)
    assert [K.loops(x) for x in leaves] == [0] + [1] * 3 + [2] * 18
    assert len(set(leaves)) == len(leaves) and all(K.is_leaf(x) for x in leaves)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from((None,) + CONDS), min_size=1, max_size=12))
def test_expansion_sequences_end_in_enumerated_leaves(choices):
    """Any derivation that reaches a leaf gives a sketch the enumeration lists."""
    sk = K.ROOT
    for c in choices:
        if K.is_leaf(sk):
            break
        sk = K.expand(sk, c if K.loops(sk) < 2 else None)
    leaf = K.nearest_leaf(sk)
    assert leaf in set(K.enumerate_by_cost(CONDS, 2))
