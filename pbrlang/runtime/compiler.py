"""The fast path: a program compiled to one Python function per procedure.

Same semantics as :mod:`pbrlang.runtime.interpreter` (tests check they agree on
random programs), several times faster: every predicate and skill is a direct
call of the domain's function, the step, iteration and reward counters are
local variables, and budgets are plain comparisons; a budget the run does not
set (simulator steps, seconds) costs nothing, as its check is not generated.
Stops (hole, budget, episode end, ``return`` in the main body) raise one
exception carrying the counters.

CPython limits how deeply blocks and indentation may nest, so statements nested
more than ``_OUTLINE_DEPTH`` levels are moved into helper functions of their own;
the only locals a body ever needs are the counters and the procedure's parameters.
"""

from __future__ import annotations

import time
from typing import Callable

from pbrlang.domains.base import Domain, World
from pbrlang.lang import ast as A
from pbrlang.runtime.outcome import Budget, Outcome, Status

_OUTLINE_DEPTH = 12
_clock = time.perf_counter
_FINISHED = Status.FINISHED


class _Stop(Exception):
    __slots__ = ("status", "node", "n", "it", "r")

    def __init__(self, status, node, n, it, r):
        self.status, self.node, self.n, self.it, self.r = status, node, n, it, r


class _Codegen:
    def __init__(self, program: A.Program, domain: Domain, budget: Budget, counter: bool):
        self.program = program
        self.domain = domain
        self.sim_check = None if budget.sim_steps is None else ("w.sim_steps" if counter else "n")
        """What the simulator-step budget compares (``_S``): the world's counter, or the skill calls."""
        self.timed = budget.seconds is not None
        self.procs = {p.name: p for p in program.procedures}
        self.consts: dict[str, object] = {}
        self.nodes: list[A.Stmt] = []
        self.funcs: list[list[str]] = []
        self.counter = 0

    def const(self, prefix: str, name: str, value: object) -> str:
        key = f"{prefix}_{name}"
        self.consts[key] = value
        return key

    def node(self, s: A.Stmt) -> int:
        self.nodes.append(s)
        return len(self.nodes) - 1

    def arg(self, a: str, params: tuple[str, ...]) -> str:
        return f"v_{a}" if a in params else repr(a)

    def cond(self, c: A.Cond, params: tuple[str, ...]) -> str:
        if isinstance(c, A.Pred):
            f = self.const("p", c.name, self.domain.predicate(c.name))
            return f"{f}({', '.join(['w'] + [self.arg(a, params) for a in c.args])})"
        if isinstance(c, A.Not):
            return f"not ({self.cond(c.arg, params)})"
        op = " and " if isinstance(c, A.And) else " or "
        return "(" + op.join(f"({self.cond(a, params)})" for a in c.args) + ")"

    def stop(self, status: Status, s: A.Stmt) -> str:
        return f"raise _Stop(_{status.name}, _nodes[{self.node(s)}], n, it, R)"

    def fuel(self, s: A.Stmt, pad: str, out: list[str]) -> None:
        out.append(f"{pad}if it >= _F: {self.stop(Status.FUEL, s)}")
        out.append(f"{pad}it += 1")
        self.clock(s, pad, out)

    def clock(self, s: A.Stmt, pad: str, out: list[str]) -> None:
        if self.timed:
            out.append(f"{pad}if _clock() >= _T: {self.stop(Status.SECONDS, s)}")

    def seq(self, stmts, params, out: list[str], ind: int, level: int, main: bool) -> None:
        if not stmts:
            out.append("    " * ind + "pass")
        for s in stmts:
            self.stmt(s, params, out, ind, level, main)

    def stmt(self, s: A.Stmt, params, out: list[str], ind: int, level: int, main: bool) -> None:
        pad = "    " * ind
        if isinstance(s, (A.While, A.If)) and level >= _OUTLINE_DEPTH:
            name = self.function(f"_o{self.counter}", params, (s,), main)
            out.append(f"{pad}n, it, R = {name}(w, n, it, R, d{''.join(', v_' + p for p in params)})")
            return
        if isinstance(s, A.Call):
            proc = self.procs.get(s.name)
            args = [self.arg(a, params) for a in s.args]
            if proc is not None:
                out.append(f"{pad}if d >= _D: {self.stop(Status.DEPTH, s)}")
                self.fuel(s, pad, out)
                call_args = ", ".join(["w", "n", "it", "R", "d + 1"] + args)
                out.append(f"{pad}n, it, R = proc_{s.name}({call_args})")
            else:
                f = self.const("s", s.name, self.domain.skill(s.name))
                out.append(f"{pad}if n >= _H: {self.stop(Status.HORIZON, s)}")
                if self.sim_check is not None:
                    out.append(f"{pad}if {self.sim_check} >= _S: {self.stop(Status.SIM_STEPS, s)}")
                self.clock(s, pad, out)
                out.append(f"{pad}n += 1")
                out.append(f"{pad}R += {f}({', '.join(['w'] + args)})")
                out.append(f"{pad}if w.done: {self.stop(Status.TERMINATED, s)}")
        elif isinstance(s, A.While):
            out.append(f"{pad}while {self.cond(s.cond, params)}:")
            self.fuel(s, pad + "    ", out)
            self.seq(s.body, params, out, ind + 1, level + 1, main)
        elif isinstance(s, A.If):
            keyword = "if"
            while len(s.orelse) == 1 and isinstance(s.orelse[0], A.If):  # an else-if chain: elif, not nesting
                out.append(f"{pad}{keyword} {self.cond(s.cond, params)}:")
                self.seq(s.then, params, out, ind + 1, level + 1, main)
                s, keyword = s.orelse[0], "elif"
            out.append(f"{pad}{keyword} {self.cond(s.cond, params)}:")
            self.seq(s.then, params, out, ind + 1, level + 1, main)
            if s.orelse:
                out.append(f"{pad}else:")
                self.seq(s.orelse, params, out, ind + 1, level + 1, main)
        elif isinstance(s, A.Return):
            if main:
                out.append(f"{pad}{self.stop(Status.RETURNED, s)}")
            else:
                out.append(f"{pad}raise _Ret(n, it, R)")
        elif isinstance(s, A.Hole):
            out.append(f"{pad}{self.stop(Status.HOLE, s)}")
        elif isinstance(s, A.Skip):
            out.append(f"{pad}pass")
        else:  # pragma: no cover
            raise TypeError(s)

    def function(self, name: str, params: tuple[str, ...], body, main: bool) -> str:
        self.counter += 1
        lines = [f"def {name}(w, n, it, R, d{''.join(', v_' + p for p in params)}):"]
        self.seq(body, params, lines, 1, 0, main)
        lines.append("    return n, it, R")
        self.funcs.append(lines)
        return name

    def procedure(self, proc: A.ProcDef) -> None:
        # `return` inside a procedure ends the procedure: caught at its boundary.
        params = tuple(p.name for p in proc.params)
        inner = self.function(f"_body_{proc.name}", params, proc.body, main=False)
        sig = "".join(", v_" + p for p in params)
        self.funcs.append(
            [
                f"def proc_{proc.name}(w, n, it, R, d{sig}):",
                "    try:",
                f"        return {inner}(w, n, it, R, d{sig})",
                "    except _Ret as ret:",
                "        return ret.n, ret.it, ret.r",
            ]
        )

    def build(self) -> str:
        for proc in self.program.procedures:
            self.procedure(proc)
        self.function("_main", (), self.program.body, main=True)
        return "\n\n".join("\n".join(f) for f in self.funcs) + "\n"


class _Ret(Exception):
    __slots__ = ("n", "it", "r")

    def __init__(self, n, it, r):
        self.n, self.it, self.r = n, it, r


class CompiledProgram:
    """A program compiled for one domain and budget; ``run(world)`` plays one episode.

    With a simulator-step budget, worlds with and without a ``sim_steps`` counter
    get code of their own (compiled when first met).
    """

    def __init__(self, program: A.Program, domain: Domain, budget: Budget = Budget()):
        self.program = program
        self.domain = domain
        self.budget = budget.resolve(domain.horizon)
        self._counted = self.budget.sim_steps is not None
        self._seconds = self.budget.seconds
        self._variants: dict[bool, tuple[Callable, dict]] = {}
        self._main, self._namespace = self._variant(False)

    def _variant(self, counter: bool) -> tuple[Callable, dict]:
        found = self._variants.get(counter)
        if found is not None:
            return found
        gen = _Codegen(self.program, self.domain, self.budget, counter)
        source = gen.build()
        namespace: dict[str, object] = dict(gen.consts)
        b = self.budget
        namespace.update(
            _Stop=_Stop,
            _Ret=_Ret,
            _nodes=gen.nodes,
            _H=b.horizon,
            _F=b.fuel,
            _D=b.max_depth,
            _S=b.sim_steps,
            _T=None,
            _clock=_clock,
            **{f"_{s.name}": s for s in Status},
        )
        exec(compile(source, f"<pbr:{id(self.program):x}>", "exec"), namespace)
        found = self._variants[counter] = (namespace["_main"], namespace)  # type: ignore[assignment]
        return found

    def run(self, world: World) -> Outcome:
        main, namespace = self._main, self._namespace
        if self._counted and hasattr(world, "sim_steps"):
            main, namespace = self._variant(True)
        if self._seconds is not None:
            return self._timed(main, namespace, world)
        try:
            n, it, r = main(world, 0, 0, 0.0, 0)
        except _Stop as stop:
            return Outcome(stop.status, stop.r, stop.n, stop.it, world, stop.node)
        return Outcome(_FINISHED, r, n, it, world)

    def _timed(self, main: Callable, namespace: dict, world: World) -> Outcome:
        """A run under a seconds budget, which alone reads the clock (a read costs as
        much as several skill calls on a grid world)."""
        start = _clock()
        namespace["_T"] = start + self._seconds
        try:
            n, it, r = main(world, 0, 0, 0.0, 0)
        except _Stop as stop:
            return Outcome(stop.status, stop.r, stop.n, stop.it, world, stop.node, None, _clock() - start)
        return Outcome(_FINISHED, r, n, it, world, None, None, _clock() - start)

    def run_seed(self, seed: int) -> Outcome:
        return self.run(self.domain.reset(seed))
