"""Partial programs as the synthesizer sees them (§4.1).

The same statements as the AST, but conditions are literals over the task's
ground predicates (``(index, positive)``), annotations are bit-mask
:class:`~pbrlang.runtime.abstraction.Conjunction` s, holes carry a unique id,
and an ``if`` added by ACTION-LAZYBRANCH stays *pending* until IF-MERGE gives it
an ``else`` or IF-ERASE removes it.  Nodes are immutable; synthesis rules build
new programs.  :func:`to_ast` / :func:`from_ast` convert for printing and parsing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from pbrlang.lang import ast as A
from pbrlang.lang.signature import Signature
from pbrlang.runtime.abstraction import Conjunction

Lit = tuple[int, bool]
"""A condition ``h`` or ``not h``: (index of the ground predicate, positive)."""


@dataclass(frozen=True, slots=True)
class Act:
    """An action ``{pre} c {post}``; ``name == "return"`` is the return action (§5)."""

    name: str
    args: tuple[str, ...] = ()
    pre: Conjunction | None = None
    post: Conjunction | None = None

    def same_action(self, other: object) -> bool:
        return type(other) is Act and other.name == self.name and other.args == self.args


@dataclass(frozen=True, slots=True)
class Skip:
    """The command that completes a block (eq. 6)."""


@dataclass(frozen=True, slots=True)
class Hole:
    """A code-block nonterminal ``??C`` (eq. 6), identified by ``id``."""

    id: int


@dataclass(frozen=True, slots=True)
class If:
    cond: Lit
    then: tuple
    orelse: tuple = ()
    pending: bool = False
    """Added by ACTION-LAZYBRANCH and not yet merged (no else, body still open)."""
    options: tuple[Lit, ...] = ()
    """While the body is still the first hole: the other conditions LAZYBRANCH allows."""
    pre: Conjunction | None = None
    post: Conjunction | None = None


@dataclass(frozen=True, slots=True)
class While:
    cond: Lit
    body: tuple
    pre: Conjunction | None = None
    post: Conjunction | None = None


Stmt = Union[Act, Skip, Hole, If, While]

RULE_COSTS = {Act: 1.0, If: 1.0, While: 1.0, Skip: 0.0, Hole: 0.0}
"""cost(l) per production rule (§4.1): one per action, conditional and loop."""


@dataclass(frozen=True, slots=True)
class Program:
    body: tuple
    next_hole: int
    """A fresh hole id (ids are unique within a program)."""


# ----- structure ---------------------------------------------------------------


def literals(mask: int) -> tuple[Lit, ...]:
    """Every condition over the ground predicates in ``mask``: each one, then its negation."""
    return tuple((i, b) for i in range(mask.bit_length()) if mask >> i & 1 for b in (True, False))


def cost(stmts: tuple) -> float:
    """COST(epsilon): the sum of the costs of the production rules used."""
    total = 0.0
    for s in stmts:
        if type(s) is If and s.options:
            continue  # a conditional ACTION-LAZYBRANCH just added: no production used yet
        total += RULE_COSTS[type(s)]
        if type(s) is While:
            total += cost(s.body)
        elif type(s) is If:
            total += cost(s.then) + cost(s.orelse)
    return total


def replace_hole(stmts: tuple, hole_id: int, new: tuple, cond: Lit | None = None) -> tuple:
    """``stmts`` with hole ``hole_id`` replaced by the statements ``new``.

    ``cond`` re-chooses the condition of the pending ``if`` whose first hole it is
    (the alternatives ACTION-LAZYBRANCH offered).  Blocks without the hole are
    returned as they are (shared, not copied).
    """
    out = None
    for i, s in enumerate(stmts):
        t = type(s)
        if t is Hole:
            if s.id != hole_id:
                continue
            rep: tuple = new
        elif t is While:
            body = replace_hole(s.body, hole_id, new, cond)
            if body is s.body:
                continue
            rep = (While(s.cond, body, s.pre, s.post),)
        elif t is If:
            if s.options and s.then == (Hole(hole_id),):
                rep = (If(cond if cond is not None else s.cond, new, s.orelse, s.pending, (), s.pre, s.post),)
            else:
                then = replace_hole(s.then, hole_id, new, cond)
                orelse = replace_hole(s.orelse, hole_id, new, cond)
                if then is s.then and orelse is s.orelse:
                    continue
                rep = (If(s.cond, then, orelse, s.pending, s.options, s.pre, s.post),)
        else:
            continue
        out = stmts[:i] + rep + stmts[i + 1 :]
        return out  # hole ids are unique: nothing else to replace
    return stmts


def find_pending_options(stmts: tuple, hole_id: int) -> tuple[Lit, ...]:
    """The conditions ACTION-LAZYBRANCH allowed for the fresh ``if`` around ``hole_id``."""
    for s in stmts:
        t = type(s)
        if t is If:
            if s.options and s.then == (Hole(hole_id),):
                return s.options
            found = find_pending_options(s.then, hole_id) or find_pending_options(s.orelse, hole_id)
            if found:
                return found
        elif t is While:
            found = find_pending_options(s.body, hole_id)
            if found:
                return found
    return ()


def finalize(stmts: tuple) -> tuple:
    """The program as output: unreached holes, completion markers and loops left with no
    body removed; ``if (b) {} else {S}`` (IF-MERGE leaves one when S1 was only the merge
    action) written ``if (not b) {S}``."""
    out = []
    for s in stmts:
        t = type(s)
        if t is Hole or t is Skip:
            continue
        if t is While:
            body = finalize(s.body)
            if body:  # a loop whose body was never reached: empty, it could only spin
                out.append(While(s.cond, body, s.pre, s.post))
        elif t is If:
            then, orelse = finalize(s.then), finalize(s.orelse)
            if not then and orelse:
                out.append(If((s.cond[0], not s.cond[1]), orelse, (), False, (), s.pre, s.post))
            elif then or orelse:
                out.append(If(s.cond, then, orelse, False, (), s.pre, s.post))
        else:
            out.append(s)
    return tuple(out)


# ----- conversion ---------------------------------------------------------------


class SketchError(ValueError):
    """A sketch the synthesizer cannot start from (the message says why)."""


def lit_to_cond(lit: Lit, sig: Signature) -> A.Cond:
    name, args = sig.ground_predicates()[lit[0]]
    pred = A.Pred(name, args)
    return pred if lit[1] else A.Not(pred)


def to_ast(program: Program | tuple, sig: Signature, annotations: bool = True) -> A.Program:
    body = program.body if isinstance(program, Program) else program
    return A.Program(body=_stmts_to_ast(body, sig, annotations))


def _conj(c: Conjunction | None, sig: Signature, on: bool) -> A.Conj | None:
    return c.to_ast(sig) if (on and c is not None) else None


def _stmts_to_ast(stmts: tuple, sig: Signature, ann: bool) -> tuple[A.Stmt, ...]:
    out: list[A.Stmt] = []
    for s in stmts:
        t = type(s)
        if t is Act:
            pre, post = _conj(s.pre, sig, ann), _conj(s.post, sig, ann)
            if s.name == "return":
                out.append(A.Return(pre=pre))
            else:
                out.append(A.Call(s.name, s.args, pre=pre, post=post))
        elif t is Skip:
            out.append(A.Skip())
        elif t is Hole:
            out.append(A.Hole("C", s.id))
        elif t is While:
            out.append(
                A.While(lit_to_cond(s.cond, sig), _stmts_to_ast(s.body, sig, ann),
                        pre=_conj(s.pre, sig, ann), post=_conj(s.post, sig, ann))
            )
        else:
            out.append(
                A.If(lit_to_cond(s.cond, sig), _stmts_to_ast(s.then, sig, ann), _stmts_to_ast(s.orelse, sig, ann),
                     pre=_conj(s.pre, sig, ann), post=_conj(s.post, sig, ann))
            )
    return tuple(out)


def cond_to_lit(cond: A.Cond, sig: Signature) -> Lit:
    positive = True
    while isinstance(cond, A.Not):
        cond, positive = cond.arg, not positive
    if not isinstance(cond, A.Pred):
        raise SketchError("sketch conditions must be `h` or `not h` (no and/or)")
    index = {g: i for i, g in enumerate(sig.ground_predicates())}
    key = (cond.name, cond.args)
    if key not in index:
        raise SketchError(f"unknown predicate {cond.name}({', '.join(cond.args)}) in the sketch")
    return (index[key], positive)


def from_ast(prog: A.Program, sig: Signature) -> Program:
    """A loop sketch (``??C`` holes, loops, actions) as a synthesizer program."""
    if prog.procedures or prog.imports:
        raise SketchError("a sketch is a single main body: no procedures or imports")
    counter = [0]
    used = {h.index for h in A.holes(prog.body) if h.index is not None}
    taken: set[int] = set()

    def fresh() -> int:
        while counter[0] in used:
            counter[0] += 1
        used.add(counter[0])
        return counter[0]

    def conv(stmts) -> tuple:
        out = []
        for s in stmts:
            if isinstance(s, A.Hole):
                if s.kind != "C":
                    raise SketchError(
                        f"PBR_Prog completes ??C holes; the sketch has ??{s.kind}"
                        + (" (a loop-sketch hole: run full PBR without --sketch)" if s.kind == "S" else "")
                    )
                hid = s.index if s.index is not None and s.index not in taken else fresh()
                taken.add(hid)
                out.append(Hole(hid))
            elif isinstance(s, A.Call):
                out.append(Act(s.name, s.args))
            elif isinstance(s, A.Return):
                out.append(Act("return"))
            elif isinstance(s, A.Skip):
                out.append(Skip())
            elif isinstance(s, A.While):
                out.append(While(cond_to_lit(s.cond, sig), conv(s.body)))
            elif isinstance(s, A.If):
                out.append(If(cond_to_lit(s.cond, sig), conv(s.then), conv(s.orelse)))
        return tuple(out)

    body = conv(prog.body)
    return Program(body, max(used, default=-1) + 1)


# ----- positions (for resuming a run where a parent program stopped) -----------------


def hole_path(stmts: tuple, hole_id: int) -> list[tuple[int, int]] | None:
    """Where hole ``hole_id`` is: ``(index, part)`` pairs from the outside in; part 0 is
    a loop body or a then-branch, 1 an else-branch, -1 the hole itself."""
    for i, s in enumerate(stmts):
        t = type(s)
        if t is Hole and s.id == hole_id:
            return [(i, -1)]
        if t is While:
            sub = hole_path(s.body, hole_id)
            if sub:
                return [(i, 0), *sub]
        elif t is If:
            for part, block in ((0, s.then), (1, s.orelse)):
                sub = hole_path(block, hole_id)
                if sub:
                    return [(i, part), *sub]
    return None


def chain_at(stmts: tuple, path: list[tuple[int, int]]) -> list[tuple[tuple, int]]:
    """The ``(stmts, index)`` of each block on ``path`` (what a resumed run continues)."""
    chain = []
    for i, part in path:
        chain.append((stmts, i))
        if part >= 0:
            s = stmts[i]
            stmts = s.body if type(s) is While else (s.then if part == 0 else s.orelse)
    return chain


def plain_equal(x, y) -> bool:
    """Same plain semantics (annotations and LAZYBRANCH options ignored)."""
    if x is y:
        return True
    t = type(x)
    if t is not type(y):
        return False
    if t is Act:
        return x.name == y.name and x.args == y.args
    if t is While:
        return x.cond == y.cond and plain_equal_seq(x.body, y.body)
    if t is If:
        return (x.cond == y.cond and x.pending == y.pending
                and plain_equal_seq(x.then, y.then) and plain_equal_seq(x.orelse, y.orelse))
    return x == y


def plain_equal_seq(a: tuple, b: tuple) -> bool:
    return a is b or (len(a) == len(b) and all(plain_equal(x, y) for x, y in zip(a, b)))


def plain_equal_outside(a: tuple, b: tuple, path: list[tuple[int, int]]) -> bool:
    """``b`` is ``a`` with only the hole at ``path`` replaced (by any statements):
    every other statement has the same plain semantics."""
    i, part = path[0]
    if part == -1:
        tail = len(a) - i - 1
        return (len(b) >= i + tail and plain_equal_seq(a[:i], b[:i])
                and plain_equal_seq(a[i + 1 :], b[len(b) - tail :]))
    if len(a) != len(b) or not plain_equal_seq(a[:i], b[:i]) or not plain_equal_seq(a[i + 1 :], b[i + 1 :]):
        return False
    x, y = a[i], b[i]
    if type(x) is not type(y) or x.cond != y.cond:
        return False
    if type(x) is While:
        return plain_equal_outside(x.body, y.body, path[1:])
    if x.pending != y.pending:
        return False
    if part == 0:
        return plain_equal_seq(x.orelse, y.orelse) and plain_equal_outside(x.then, y.then, path[1:])
    return plain_equal_seq(x.then, y.then) and plain_equal_outside(x.orelse, y.orelse, path[1:])
