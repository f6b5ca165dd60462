"""Abstract states (§4.1): alpha(sigma) as a bit vector, conjunctions as (care, value) masks.

Bit ``i`` of ``alpha(sigma)`` is the truth of the domain's ``i``-th ground
predicate.  A conjunction of literals is a pair of ints: ``care`` marks the
predicates it mentions, ``value`` their required truth.  Join (the lattice
least upper bound, used by ACTION-WIDEN and COMPOUND-WIDEN) keeps the literals
both sides agree on; implication is a mask test.  Plain ints in the hot path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from pbrlang.lang import ast as A
from pbrlang.lang.signature import Signature


@dataclass(frozen=True, slots=True)
class Conjunction:
    """A conjunction of predicate literals over ``n`` ground predicates."""

    care: int
    value: int

    @staticmethod
    def of_state(bits: int, n: int) -> "Conjunction":
        """alpha(sigma) as a conjunction: every predicate, positive or negated."""
        return Conjunction((1 << n) - 1, bits)

    TOP: ClassVar["Conjunction"]  # the empty conjunction, true in every state

    def join(self, other: "Conjunction") -> "Conjunction":
        """phi |_| psi: the strongest conjunction implied by both."""
        care = self.care & other.care & ~(self.value ^ other.value)
        return Conjunction(care, self.value & care)

    def holds(self, bits: int) -> bool:
        """phi(sigma) for the state whose alpha is ``bits``."""
        return (bits ^ self.value) & self.care == 0

    def implies(self, other: "Conjunction") -> bool:
        """phi => psi: every literal of ``other`` appears in ``self``."""
        return other.care & ~self.care == 0 and (self.value ^ other.value) & other.care == 0

    def to_ast(self, sig: Signature) -> A.Conj:
        lits = []
        for i, (name, args) in enumerate(sig.ground_predicates()):
            if self.care >> i & 1:
                lits.append(A.Literal(A.Pred(name, args), bool(self.value >> i & 1)))
        return A.Conj(tuple(lits))

    @staticmethod
    def from_ast(conj: A.Conj, sig: Signature) -> "Conjunction":
        index = {g: i for i, g in enumerate(sig.ground_predicates())}
        care = value = 0
        for lit in conj.literals:
            i = index[(lit.pred.name, lit.pred.args)]
            care |= 1 << i
            if lit.positive:
                value |= 1 << i
        return Conjunction(care, value)


Conjunction.TOP = Conjunction(0, 0)
