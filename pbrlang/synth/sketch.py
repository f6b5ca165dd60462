"""Loop sketches by the grammar of eq. 5 (§4.2): the nodes of PBR_Sket's search tree.

    ??S ::= ??C; while b { ??S }; ??S  |  ??C

A sketch is a tuple of :class:`SHole` (``??S``), :class:`~pbrlang.synth.program.Hole`
(``??C``) and :class:`~pbrlang.synth.program.While` items whose bodies are sketches
again.  Hole ids are assigned only when a leaf becomes a PBR_Prog program
(:func:`to_program`), so equal sketches compare and hash equal.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from pbrlang.synth.program import Hole, Lit, Program, While

C = Hole(-1)
"""``??C`` inside a sketch (numbered by :func:`to_program`)."""


@dataclass(frozen=True, slots=True)
class SHole:
    """A loop-sketch nonterminal ``??S``."""


S = SHole()
ROOT: tuple = (S,)
"""The empty loop sketch ``??S``: the root of the search tree."""

Production = Lit | None
"""How the leftmost ``??S`` is expanded: ``None`` for ``??S ::= ??C``, a loop
condition ``b`` for ``??S ::= ??C; while b { ??S }; ??S``."""


def productions(conditions: tuple[Lit, ...], sketch: tuple, max_loops: int,
                start_states: tuple[int, ...] = (), nested: bool = True) -> tuple[Production, ...]:
    """The productions for the leftmost ``??S`` (loops only while under ``max_loops``,
    and, unless ``nested``, only outside loop bodies).

    With ``start_states`` (alpha of each training start), a loop that would open the
    program is left out when its condition holds in none of them: it would never run,
    so its sketches repeat those of ``??S ::= ??C`` and of the other loops."""
    if loops(sketch) >= max_loops or (not nested and _in_body(sketch)):
        return (None,)
    if start_states and type(sketch[0]) is SHole:
        conditions = tuple(c for c in conditions if any((a >> c[0] & 1) == c[1] for a in start_states))
    return (None,) + conditions


def expand(sketch: tuple, production: Production, leading_hole: bool = False) -> tuple:
    """Replace the leftmost ``??S`` of ``sketch`` by ``production``.

    ``leading_hole`` keeps eq. 5's ``??C`` before each loop.  By default it is left
    out, as in the paper's own sketches (eq. 10, Table 6: ``while b { ??C }; ??C``):
    code before a loop is still reachable as the ``??C`` after an earlier loop, and
    the extra hole multiplies PBR_Prog's search (docs/synthesis.md has numbers).
    """
    out, done = _expand(sketch, production, leading_hole)
    if not done:
        raise ValueError("sketch has no ??S to expand")
    return out


def _expand(items: tuple, production: Production, leading: bool) -> tuple[tuple, bool]:
    for i, s in enumerate(items):
        if type(s) is SHole:
            if production is None:
                new = (C,)
            else:
                new = ((C,) if leading else ()) + (While(production, (S,)), S)
            return items[:i] + new + items[i + 1 :], True
        if type(s) is While:
            body, done = _expand(s.body, production, leading)
            if done:
                return items[:i] + (While(s.cond, body),) + items[i + 1 :], True
    return items, False


def _in_body(items: tuple) -> bool | None:
    """Whether the leftmost ``??S`` lies in a loop body (None: there is none)."""
    for s in items:
        if type(s) is SHole:
            return False
        if type(s) is While and _in_body(s.body) is not None:
            return True
    return None


def is_leaf(sketch: tuple) -> bool:
    """No ``??S`` left: a sketch PBR_Prog can complete."""
    return all(type(s) is not SHole and (type(s) is not While or is_leaf(s.body)) for s in sketch)


def nearest_leaf(sketch: tuple) -> tuple:
    """Appendix D's simulation: every remaining ``??S`` becomes ``??C``."""
    out = []
    for s in sketch:
        if type(s) is SHole:
            out.append(C)
        elif type(s) is While:
            out.append(While(s.cond, nearest_leaf(s.body)))
        else:
            out.append(s)
    return tuple(out)


def loops(sketch: tuple) -> int:
    """The number of loops: a sketch's structural cost (holes cost nothing)."""
    return sum(1 + loops(s.body) for s in sketch if type(s) is While)


def to_program(leaf: tuple) -> Program:
    """A leaf sketch as a PBR_Prog program, holes numbered in textual order."""
    counter = iter(range(1 << 30))

    def conv(items: tuple) -> tuple:
        out = []
        for s in items:
            if type(s) is Hole:
                out.append(Hole(next(counter)))
            elif type(s) is While:
                out.append(While(s.cond, conv(s.body)))
            else:
                raise ValueError("only leaf sketches become programs")
        return tuple(out)

    body = conv(leaf)
    return Program(body, next(counter))


def to_text(sketch: tuple, predicate_names: list[str]) -> str:
    """One-line .pbr-like text, e.g. ``??C; while (not present(marker)) { ??C }; ??C``."""
    parts = []
    for s in sketch:
        if type(s) is SHole:
            parts.append("??S")
        elif type(s) is Hole:
            parts.append("??C")
        else:
            name = predicate_names[s.cond[0]]
            cond = name if s.cond[1] else f"not {name}"
            parts.append(f"while ({cond}) {{ {to_text(s.body, predicate_names)} }}")
    return "; ".join(parts)


def enumerate_by_cost(conditions: tuple[Lit, ...], max_loops: int, leading_hole: bool = False):
    """Every leaf sketch with at most ``max_loops`` loops, by increasing cost (EnumS
    over sketches); within a cost, in production order.  A generator."""
    level = [ROOT]
    for _ in range(max_loops + 1):
        nxt = []
        queue = deque(level)
        while queue:
            sk = queue.popleft()
            if is_leaf(sk):
                yield sk
                continue
            queue.append(expand(sk, None))
            if loops(sk) < max_loops:
                nxt.extend(expand(sk, b, leading_hole) for b in conditions)
        level = nxt
