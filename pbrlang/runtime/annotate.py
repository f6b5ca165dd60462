"""Infer a program's pre/postconditions by running it (COMPOUND-HOARE / ACTION-HOARE).

Each statement's precondition is the join of alpha(sigma) over every state it
was entered in, its postcondition the join over every state it left in, across
all executions on the given seeds.  Statements never reached stay unannotated.
"""

from __future__ import annotations

import dataclasses
from typing import Iterable

from pbrlang.domains.base import Domain
from pbrlang.lang import ast as A
from pbrlang.runtime.abstraction import Conjunction
from pbrlang.runtime.interpreter import Interpreter
from pbrlang.runtime.outcome import Budget


def infer_annotations(program: A.Program, domain: Domain, seeds: Iterable[int], budget: Budget = Budget()) -> A.Program:
    n = len(domain.signature.ground_predicates())
    pre: dict[int, Conjunction] = {}
    post: dict[int, Conjunction] = {}

    def on_stmt(s: A.Stmt, before: int, after: int) -> None:
        k = id(s)
        a, b = Conjunction.of_state(before, n), Conjunction.of_state(after, n)
        pre[k] = pre[k].join(a) if k in pre else a
        post[k] = post[k].join(b) if k in post else b

    interp = Interpreter(program, domain, budget)
    for seed in seeds:
        interp.run(domain.reset(seed), on_stmt=on_stmt)
    sig = domain.signature

    def annotate(stmts: tuple[A.Stmt, ...]) -> tuple[A.Stmt, ...]:
        out = []
        for s in stmts:
            k = id(s)
            changes: dict = {}
            if isinstance(s, A.While):
                changes["body"] = annotate(s.body)
            elif isinstance(s, A.If):
                changes["then"] = annotate(s.then)
                changes["orelse"] = annotate(s.orelse)
            if k in pre:
                changes["pre"] = pre[k].to_ast(sig)
                changes["post"] = post[k].to_ast(sig)
            out.append(dataclasses.replace(s, **changes))
        return tuple(out)

    procs = tuple(dataclasses.replace(p, body=annotate(p.body)) for p in program.procedures)
    return dataclasses.replace(program, body=annotate(program.body), procedures=procs)
