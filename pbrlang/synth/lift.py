"""Lifting a solved task's program to a library procedure (§4.3, Fig. 18).

The objects the program manipulates become the procedure's parameters, typed
by the domain's signature, in the order they first appear; the call that
reproduces the original program passes them back.  Annotations and comments are
dropped (the file's header says where it came from).  The procedure is written as
a formatted ``.pbr`` file into a library directory, from which later programs
``import`` it (the loader resolves imports only inside the library).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Callable

from pbrlang.fileio import write_atomic
from pbrlang.lang import ast as A
from pbrlang.lang.printer import print_program
from pbrlang.lang.signature import Signature


@dataclasses.dataclass(frozen=True)
class Lifted:
    procedure: A.ProcDef
    objects: tuple[str, ...]
    """The objects the parameters stand for: ``name(*objects)`` does what the program did."""

    def call(self) -> A.Call:
        return A.Call(self.procedure.name, self.objects)


def lift(program: A.Program, name: str, sig: Signature) -> Lifted:
    """``program``'s main body as ``def name(o1: T1, ...)`` over its objects."""
    if program.procedures or program.imports:
        raise ValueError("only a self-contained main body can be lifted (no procedures or imports)")
    objects: dict[str, str] = {}  # object -> parameter name

    def param(obj: str) -> str:
        if obj not in objects:
            objects[obj] = f"o{len(objects) + 1}"
        return objects[obj]

    body = rename(program.body, param, strip=True)
    params = tuple(A.Param(p, sig.type_of(obj)) for obj, p in objects.items())
    return Lifted(A.ProcDef(name, params, body), tuple(objects))


def write_procedure(lifted: Lifted, library: str | Path, header: str = "", imports: tuple[A.Import, ...] = ()) -> Path:
    """Write the procedure as ``<library>/<name>.pbr`` (formatted, atomically), importing
    the library procedures it calls."""
    path = Path(library) / f"{lifted.procedure.name}.pbr"
    text = print_program(A.Program(procedures=(lifted.procedure,), imports=imports), annotations=False)
    write_atomic(path, "".join(f"// {line}\n" for line in header.splitlines()) + text)
    return path


def bind(procedure: A.ProcDef, objects: tuple[str, ...]) -> tuple[A.Stmt, ...]:
    """The procedure's body with its parameters replaced by ``objects`` (lifting undone)."""
    if len(objects) != len(procedure.params):
        raise ValueError(f"{procedure.name} takes {len(procedure.params)} objects, got {len(objects)}")
    env = {p.name: o for p, o in zip(procedure.params, objects)}
    return rename(procedure.body, lambda a: env.get(a, a))


def rename(body: tuple[A.Stmt, ...], arg: Callable[[str], str], strip: bool = False) -> tuple[A.Stmt, ...]:
    """``body`` with every object argument ``a`` (of calls and predicates) replaced by
    ``arg(a)``; ``strip`` also drops annotations and comments."""

    def cond(c: A.Cond) -> A.Cond:
        if isinstance(c, A.Pred):
            return dataclasses.replace(c, args=tuple(arg(a) for a in c.args))
        if isinstance(c, A.Not):
            return dataclasses.replace(c, arg=cond(c.arg))
        return dataclasses.replace(c, args=tuple(cond(a) for a in c.args))

    def stmts(block: tuple[A.Stmt, ...]) -> tuple[A.Stmt, ...]:
        out = []
        for s in block:
            if strip:
                s = dataclasses.replace(s, pre=None, post=None, comments=(), inline=(), trailing=())
            if isinstance(s, A.Call):
                s = dataclasses.replace(s, args=tuple(arg(a) for a in s.args))
            elif isinstance(s, A.While):
                s = dataclasses.replace(s, cond=cond(s.cond), body=stmts(s.body))
            elif isinstance(s, A.If):
                s = dataclasses.replace(s, cond=cond(s.cond), then=stmts(s.then), orelse=stmts(s.orelse))
            out.append(s)
        return tuple(out)

    return stmts(body)
