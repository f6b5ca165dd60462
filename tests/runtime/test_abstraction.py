"""Abstract states as bit masks: the lattice laws of join and implication (§4.1)."""

from hypothesis import given
from hypothesis import strategies as st

from pbrlang.domains.base import make
from pbrlang.lang import ast as A
from pbrlang.runtime.abstraction import Conjunction

N = 6
bits = st.integers(0, (1 << N) - 1)
conj = st.builds(lambda c, v: Conjunction(c, v & c), bits, bits)


@given(conj, conj)
def test_join_is_an_upper_bound(a, b):
    j = a.join(b)
    assert a.implies(j) and b.implies(j)
    assert j == b.join(a)


@given(conj)
def test_join_idempotent_and_top(a):
    assert a.join(a) == a
    assert a.join(Conjunction.TOP) == Conjunction.TOP
    assert a.implies(Conjunction.TOP)


@given(bits, bits)
def test_states_and_holds(s, t):
    a = Conjunction.of_state(s, N)
    assert a.holds(s)
    assert a.holds(t) == (s == t)
    j = a.join(Conjunction.of_state(t, N))
    assert j.holds(s) and j.holds(t)


@given(conj, bits)
def test_implication_means_holds_implies_holds(a, s):
    b = Conjunction(a.care & 0b101010, a.value & 0b101010)
    assert a.implies(b)
    if a.holds(s):
        assert b.holds(s)


def test_conjunction_to_and_from_ast():
    sig = make("karel-harvester").signature
    c = Conjunction(care=0b1001, value=0b0001)  # frontIsClear() & !present(marker)
    ast = c.to_ast(sig)
    assert ast == A.Conj((A.Literal(A.Pred("frontIsClear")), A.Literal(A.Pred("present", ("marker",)), False)))
    assert Conjunction.from_ast(ast, sig) == c


def test_domain_abstraction_matches_predicates():
    d = make("karel-harvester")
    w = d.reset(0)
    expected = sum(1 << i for i, (n, args) in enumerate(d.signature.ground_predicates()) if d.predicate(n)(w, *args))
    assert d.abstraction()(w) == expected
