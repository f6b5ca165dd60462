"""The .pbr abstract syntax tree: immutable, hashable nodes.

Every node carries a source ``span`` and the comments written around it; neither
takes part in equality or hashing, so two programs are equal exactly when they
mean the same thing (pre/postcondition annotations *do* take part: they are the
inferred axiomatic semantics the synthesizer works on, §4.1).

Statement sequences are tuples of statements; a ``{ }`` block written inside a
sequence is flattened away by the parser, and an empty ``else`` is no ``else``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union


@dataclass(frozen=True)
class Span:
    """A source region: 1-based line and column of its first and last character."""

    line: int
    column: int
    end_line: int
    end_column: int


def _meta():
    return field(default=None, kw_only=True, compare=False, repr=False)


def _comments():
    return field(default=(), kw_only=True, compare=False, repr=False)


@dataclass(frozen=True)
class Node:
    span: Span | None = _meta()


# ----- conditions -------------------------------------------------------------


@dataclass(frozen=True)
class Pred(Node):
    """A predicate applied to objects, ``present(marker)``."""

    name: str
    args: tuple[str, ...] = ()


@dataclass(frozen=True)
class Not(Node):
    arg: Cond


@dataclass(frozen=True)
class And(Node):
    """Conjunction (an extension for hand-written programs; not emitted by synthesis)."""

    args: tuple[Cond, ...]


@dataclass(frozen=True)
class Or(Node):
    """Disjunction (an extension for hand-written programs; not emitted by synthesis)."""

    args: tuple[Cond, ...]


Cond = Union[Pred, Not, And, Or]


# ----- annotations (abstract states, §4.1) -------------------------------------


@dataclass(frozen=True)
class Literal(Node):
    """``h`` or ``!h`` for a ground predicate ``h``."""

    pred: Pred
    positive: bool = True


@dataclass(frozen=True)
class Conj(Node):
    """A conjunction of literals; the empty conjunction is ``true`` (top)."""

    literals: tuple[Literal, ...] = ()


# ----- statements -------------------------------------------------------------


@dataclass(frozen=True)
class Stmt(Node):
    pre: Conj | None = field(default=None, kw_only=True)
    post: Conj | None = field(default=None, kw_only=True)
    comments: tuple[str, ...] = _comments()
    """Comments on the lines before the statement."""
    inline: tuple[str, ...] = _comments()
    """Comments on the same line, after it."""
    trailing: tuple[str, ...] = _comments()
    """Comments on the lines after it, up to the next statement or the end of its block."""


@dataclass(frozen=True)
class Call(Stmt):
    """A skill or procedure call ``f(o1, ..., on)`` (the paper's action c)."""

    name: str
    args: tuple[str, ...] = ()


@dataclass(frozen=True)
class While(Stmt):
    cond: Cond
    body: tuple[Stmt, ...]


@dataclass(frozen=True)
class If(Stmt):
    """``if``; an ``else if`` is an ``If`` alone in ``orelse``.

    Equality and hashing follow ``else if`` chains with a loop, not recursion, so
    a chain of any length (the parser allows ``MAX_ELSE_IF``) compares and hashes.
    """

    cond: Cond
    then: tuple[Stmt, ...]
    orelse: tuple[Stmt, ...] = ()

    def _link(self) -> tuple:
        return (self.pre, self.post, self.cond, self.then, len(self.orelse))

    def _chain(self):
        """The ``If`` nodes of the chain starting here, and the last one's ``orelse``."""
        node = self
        while len(node.orelse) == 1 and type(node.orelse[0]) is If:
            yield node
            node = node.orelse[0]
        yield node

    def __eq__(self, other):
        if type(other) is not If:
            return NotImplemented
        a, b = list(self._chain()), list(other._chain())
        if len(a) != len(b) or any(x._link() != y._link() for x, y in zip(a, b)):
            return False
        return a[-1].orelse == b[-1].orelse

    def __hash__(self):
        links = list(self._chain())
        return hash((tuple(x._link() for x in links), links[-1].orelse))


@dataclass(frozen=True)
class Return(Stmt):
    """``return;`` ends the enclosing procedure; in the main body, the program."""


@dataclass(frozen=True)
class Skip(Stmt):
    """``skip``: the paper's command that completes a block (eq. 6)."""


@dataclass(frozen=True)
class Hole(Stmt):
    """A nonterminal: ``??S`` loop sketch, ``??C`` code block, ``??c`` action (eqs. 5, 6)."""

    kind: str
    index: int | None = None

    def __str__(self) -> str:
        return f"??{self.kind}{'' if self.index is None else self.index}"


# ----- top level --------------------------------------------------------------


@dataclass(frozen=True)
class Import(Node):
    """``import "name";`` brings in the procedures of ``<library>/name.pbr``."""

    path: str
    comments: tuple[str, ...] = _comments()


@dataclass(frozen=True)
class TypeDecl(Node):
    """``type Obj { goal, door, key }``: an object type and its objects."""

    name: str
    objects: tuple[str, ...]
    comments: tuple[str, ...] = _comments()


@dataclass(frozen=True)
class PredDecl(Node):
    """``predicate present(Obj);``"""

    name: str
    params: tuple[str, ...] = ()
    comments: tuple[str, ...] = _comments()


@dataclass(frozen=True)
class SkillDecl(Node):
    """``skill pickUp(Obj);``"""

    name: str
    params: tuple[str, ...] = ()
    comments: tuple[str, ...] = _comments()


@dataclass(frozen=True)
class Param(Node):
    """A procedure parameter ``o`` or ``o: Obj``."""

    name: str
    type: str | None = None


@dataclass(frozen=True)
class ProcDef(Node):
    """``def name(params) { body }``: a procedure (paper §4.3, Fig. 18)."""

    name: str
    params: tuple[Param, ...]
    body: tuple[Stmt, ...]
    comments: tuple[str, ...] = _comments()
    inline: tuple[str, ...] = _comments()
    trailing: tuple[str, ...] = _comments()
    """Comments inside an empty body."""


@dataclass(frozen=True)
class Program(Node):
    """A whole ``.pbr`` file: imports, declarations, procedures and the main body."""

    body: tuple[Stmt, ...] = ()
    procedures: tuple[ProcDef, ...] = ()
    imports: tuple[Import, ...] = ()
    types: tuple[TypeDecl, ...] = ()
    predicates: tuple[PredDecl, ...] = ()
    skills: tuple[SkillDecl, ...] = ()
    trailing: tuple[str, ...] = _comments()

    def procedure(self, name: str) -> ProcDef | None:
        return next((p for p in self.procedures if p.name == name), None)


# ----- traversal helpers ------------------------------------------------------


def children(stmt: Stmt) -> tuple[tuple[Stmt, ...], ...]:
    """The statement sequences directly inside ``stmt``."""
    if isinstance(stmt, While):
        return (stmt.body,)
    if isinstance(stmt, If):
        return (stmt.then, stmt.orelse)
    return ()


def walk(stmts: tuple[Stmt, ...]):
    """Every statement in ``stmts``, pre-order, without recursion."""
    stack = list(reversed(stmts))
    while stack:
        s = stack.pop()
        yield s
        for seq in reversed(children(s)):
            stack.extend(reversed(seq))


def walk_cond(cond: Cond):
    """Every predicate atom in a condition."""
    stack = [cond]
    while stack:
        c = stack.pop()
        if isinstance(c, Pred):
            yield c
        elif isinstance(c, Not):
            stack.append(c.arg)
        else:
            stack.extend(reversed(c.args))


def holes(stmts: tuple[Stmt, ...]) -> list[Hole]:
    return [s for s in walk(stmts) if isinstance(s, Hole)]
