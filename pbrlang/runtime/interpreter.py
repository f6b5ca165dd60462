"""The reference interpreter: the operational semantics of paper Fig. 8, with rewards.

``<sigma, S> => sigma', r``: ACTION runs a skill and collects its reward;
SEQUENCE adds the rewards of its parts; CONDITIONAL-T/F and WHILE-T/F branch on
a condition evaluated in the current state.  Extended as the paper does for
partial programs: reaching a hole stops with (bottom, ??) (§4.1), and with
``return`` (§5), budgets and procedure calls (§4.3).  Budgets are checked in one
order everywhere (:class:`~pbrlang.runtime.outcome.Budget`): before a skill call
the horizon, simulator steps, seconds; before a loop iteration fuel, seconds;
before a procedure call depth, fuel, seconds.

This walker is the definition; :mod:`pbrlang.runtime.compiler` is the fast path
and is tested to agree with it step for step.  Use this one for traces.
"""

from __future__ import annotations

import sys
import time
from typing import Callable

from pbrlang.domains.base import Domain, World, sim_steps
from pbrlang.lang import ast as A
from pbrlang.runtime.outcome import Budget, Outcome, Status, TraceStep


class _Stop(Exception):
    def __init__(self, status: Status, node: A.Stmt | None):
        self.status, self.node = status, node


class _Return(Exception):
    def __init__(self, node: A.Return):
        self.node = node


class Interpreter:
    """Runs programs of one domain; ``run`` executes one episode from a state."""

    def __init__(self, program: A.Program, domain: Domain, budget: Budget = Budget()):
        self.program = program
        self.domain = domain
        self.budget = budget.resolve(domain.horizon)
        self.procs = {p.name: p for p in program.procedures}
        self._preds: dict[str, Callable] = {}
        self._skills: dict[str, Callable] = {}
        self._alpha = None

    # -- lookups -------------------------------------------------------------
    def _pred(self, name: str) -> Callable:
        f = self._preds.get(name)
        if f is None:
            f = self._preds[name] = self.domain.predicate(name)
        return f

    def _skill(self, name: str) -> Callable:
        f = self._skills.get(name)
        if f is None:
            f = self._skills[name] = self.domain.skill(name)
        return f

    # -- entry point -----------------------------------------------------------
    def run(
        self,
        world: World,
        trace: bool = False,
        observer: Callable[[World, TraceStep], None] | None = None,
        on_stmt: Callable[[A.Stmt, int, int], None] | None = None,
    ) -> Outcome:
        """Execute the main body from ``world`` (mutated in place) for one episode.

        ``trace`` records every skill call; ``observer(world, step)`` is called after
        each one (e.g. to render frames); ``on_stmt(stmt, alpha_before, alpha_after)``
        after each statement that completes (used to infer annotations, §4.1).
        """
        trace = trace or observer is not None
        self.world = world
        self.observer = observer
        self.on_stmt = on_stmt
        self.steps = 0
        self.iterations = 0
        self.reward = 0.0
        start = time.perf_counter() if self.budget.seconds is not None else None
        self.deadline = None if start is None else start + self.budget.seconds
        self.trace: list[TraceStep] | None = [] if trace else None
        if (trace or on_stmt is not None) and self._alpha is None:
            self._alpha = self.domain.abstraction()
        old_limit = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old_limit, 20000))
        try:
            self.seq(self.program.body, {}, 0)
            status, node = Status.FINISHED, None
        except _Return as ret:
            status, node = Status.RETURNED, ret.node
        except _Stop as stop:
            status, node = stop.status, stop.node
        finally:
            sys.setrecursionlimit(old_limit)
        seconds = None if start is None else time.perf_counter() - start
        return Outcome(status, self.reward, self.steps, self.iterations, world, node, self.trace, seconds)

    # -- semantics ---------------------------------------------------------------
    def cond(self, c: A.Cond, env: dict[str, str]) -> bool:
        if isinstance(c, A.Pred):
            return bool(self._pred(c.name)(self.world, *[env.get(a, a) for a in c.args]))
        if isinstance(c, A.Not):
            return not self.cond(c.arg, env)
        if isinstance(c, A.And):
            return all(self.cond(a, env) for a in c.args)
        return any(self.cond(a, env) for a in c.args)

    def seq(self, stmts: tuple[A.Stmt, ...], env: dict[str, str], depth: int) -> None:
        # SEQUENCE: rewards of S1; S2 add up (accumulated in self.reward).
        for s in stmts:
            self.stmt(s, env, depth)

    def stmt(self, s: A.Stmt, env: dict[str, str], depth: int) -> None:
        if self.on_stmt is None:
            self.exec_stmt(s, env, depth)
            return
        before = self._alpha(self.world)
        self.exec_stmt(s, env, depth)
        self.on_stmt(s, before, self._alpha(self.world))

    def exec_stmt(self, s: A.Stmt, env: dict[str, str], depth: int) -> None:
        if isinstance(s, A.Call):
            proc = self.procs.get(s.name)
            if proc is not None:
                self.call(s, proc, env, depth)
            else:
                self.action(s, env)
        elif isinstance(s, A.While):
            # WHILE-T unrolls one iteration; WHILE-F ends the loop with reward 0.
            while self.cond(s.cond, env):
                self.use_fuel(s)
                self.seq(s.body, env, depth)
        elif isinstance(s, A.If):
            # CONDITIONAL-T / CONDITIONAL-F
            self.seq(s.then if self.cond(s.cond, env) else s.orelse, env, depth)
        elif isinstance(s, A.Return):
            raise _Return(s)
        elif isinstance(s, A.Hole):
            raise _Stop(Status.HOLE, s)
        elif isinstance(s, A.Skip):
            pass
        else:  # pragma: no cover - the parser builds no other statements
            raise TypeError(s)

    def action(self, s: A.Call, env: dict[str, str]) -> None:
        # ACTION: sigma' ~ T(. | sigma, c), r = R(sigma, c)
        if self.steps >= self.budget.horizon:
            raise _Stop(Status.HORIZON, s)
        limit = self.budget.sim_steps
        if limit is not None and sim_steps(self.world, self.steps) >= limit:
            raise _Stop(Status.SIM_STEPS, s)
        self.check_time(s)
        args = [env.get(a, a) for a in s.args]
        world = self.world
        before = self._alpha(world) if self.trace is not None else 0
        r = self._skill(s.name)(world, *args)
        self.steps += 1
        self.reward += r
        if self.trace is not None:
            text = f"{s.name}({', '.join(args)})"
            step = TraceStep(self.steps, text, r, before, self._alpha(world), s.span)
            self.trace.append(step)
            if self.observer is not None:
                self.observer(world, step)
        if world.done:
            raise _Stop(Status.TERMINATED, s)

    def use_fuel(self, s: A.Stmt) -> None:
        """One unit of fuel for a loop iteration or a procedure call, if any is left."""
        if self.iterations >= self.budget.fuel:
            raise _Stop(Status.FUEL, s)
        self.iterations += 1
        self.check_time(s)

    def check_time(self, s: A.Stmt) -> None:
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise _Stop(Status.SECONDS, s)

    def call(self, s: A.Call, proc: A.ProcDef, env: dict[str, str], depth: int) -> None:
        if depth >= self.budget.max_depth:
            raise _Stop(Status.DEPTH, s)
        self.use_fuel(s)
        inner = {p.name: env.get(a, a) for p, a in zip(proc.params, s.args)}
        try:
            self.seq(proc.body, inner, depth + 1)
        except _Return:
            pass  # return ends the procedure


def run_reference(
    program: A.Program, domain: Domain, seed: int, budget: Budget = Budget(), trace: bool = False
) -> Outcome:
    """One episode with the reference interpreter from ``domain.reset(seed)``."""
    return Interpreter(program, domain, budget).run(domain.reset(seed), trace=trace)
