"""A ``.pbr`` program as a policy that a user's own Gymnasium loop drives one skill at a time.

The interpreter (:mod:`pbrlang.runtime.interpreter`) runs an episode to its end in one
call; a policy must instead hand back one action and wait for the env to take it.
:class:`ProgramPolicy` runs the same semantics as a generator: it evaluates conditions
on the env's current world, stops at the next skill call and yields it; ``act`` resumes
it after the env has stepped.  No thread, and the same budgets (horizon, fuel, depth)
in the same order, so a loop over ``act``/``step`` collects exactly the rewards of
``pbrlang run``::

    env = TaskEnv("karel-maze")
    policy = ProgramPolicy.load("programs/karel/maze.pbr", env)
    obs, info = env.reset(seed=0)
    policy.reset()
    while (action := policy.act()) is not None:
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
"""

from __future__ import annotations

from typing import Iterator

from pbrlang.lang import ast as A
from pbrlang.rl.env import TaskEnv
from pbrlang.runtime.outcome import Budget, Status


class _Stop(Exception):
    def __init__(self, status: Status):
        self.status = status


class _Return(Exception):
    pass


class ProgramPolicy:
    """Drives a :class:`TaskEnv` with a linked program (see the module docstring).

    ``act()`` returns the env's action index of the program's next skill call, or None
    once the program has stopped; ``status`` says how (finished, returned, a budget,
    terminated), also when the loop stopped at the env's end before asking again."""

    def __init__(self, program: A.Program, env: TaskEnv, budget: Budget = Budget()):
        self.program = program
        self.env = env.unwrapped if hasattr(env, "unwrapped") else env
        self.budget = budget.resolve(self.env.domain.horizon)
        self.procs = {p.name: p for p in program.procedures}
        self._index = {ground: i for i, ground in enumerate(self.env.actions)}
        self._preds: dict[str, object] = {}
        self._status: Status | None = None
        self.steps = self.iterations = 0
        self._run: Iterator[int] | None = None

    @classmethod
    def load(cls, path: str, env: TaskEnv, library: str | None = None, budget: Budget = Budget()) -> "ProgramPolicy":
        """The program in ``path`` (with its imports), checked against the env's domain."""
        from pbrlang.lang.check import check
        from pbrlang.lang.loader import load

        loaded = load(path, library)
        domain = (env.unwrapped if hasattr(env, "unwrapped") else env).domain
        check(loaded.program, domain.signature, imported=loaded.imported, origins=loaded.origins,
              file=loaded.file, source=loaded.source)
        return cls(loaded.linked(), env, budget)

    def reset(self) -> None:
        """Start the program from the top (call after ``env.reset``)."""
        self._status = None
        self.steps = self.iterations = 0
        self._run = self._main()

    def act(self, observation=None) -> int | None:
        """The next action, read off the env's current world; None once the program stopped.
        ``observation`` is accepted for the usual policy call shape and not needed."""
        if self._run is None:
            self.reset()
        if self._status is not None:
            return None
        try:
            return next(self._run)
        except StopIteration:
            return None

    # -- semantics (as pbrlang.runtime.interpreter) -----------------------------------
    def _main(self) -> Iterator[int]:
        try:
            yield from self._seq(self.program.body, {}, 0)
            self._status = Status.FINISHED
        except _Return:
            self._status = Status.RETURNED
        except _Stop as stop:
            self._status = stop.status

    @property
    def status(self) -> Status | None:
        """How the program stopped, or None while it runs."""
        if self._status is None and self.steps:
            if self.env.world.done:
                return Status.TERMINATED
            if self.steps >= self.budget.horizon:
                return Status.HORIZON
        return self._status

    def _cond(self, c: A.Cond, env: dict[str, str]) -> bool:
        if isinstance(c, A.Pred):
            f = self._preds.get(c.name)
            if f is None:
                f = self._preds[c.name] = self.env.domain.predicate(c.name)
            return bool(f(self.env.world, *[env.get(a, a) for a in c.args]))
        if isinstance(c, A.Not):
            return not self._cond(c.arg, env)
        if isinstance(c, A.And):
            return all(self._cond(a, env) for a in c.args)
        return any(self._cond(a, env) for a in c.args)

    def _seq(self, stmts, env: dict[str, str], depth: int) -> Iterator[int]:
        for s in stmts:
            if isinstance(s, A.Call):
                proc = self.procs.get(s.name)
                if proc is not None:
                    yield from self._call(s, proc, env, depth)
                else:
                    yield from self._action(s, env)
            elif isinstance(s, A.While):
                while self._cond(s.cond, env):
                    self._fuel()
                    yield from self._seq(s.body, env, depth)
            elif isinstance(s, A.If):
                yield from self._seq(s.then if self._cond(s.cond, env) else s.orelse, env, depth)
            elif isinstance(s, A.Return):
                raise _Return()
            elif isinstance(s, A.Hole):
                raise _Stop(Status.HOLE)

    def _action(self, s: A.Call, env: dict[str, str]) -> Iterator[int]:
        if self.steps >= self.budget.horizon:
            raise _Stop(Status.HORIZON)
        key = (s.name, tuple(env.get(a, a) for a in s.args))
        index = self._index.get(key)
        if index is None:
            raise ValueError(f"the program calls {s.name}({', '.join(key[1])}), not an action of this env "
                             f"({', '.join(self.env.action_names)})")
        yield index
        self.steps += 1
        if self.env.world.done:
            raise _Stop(Status.TERMINATED)

    def _fuel(self) -> None:
        if self.iterations >= self.budget.fuel:
            raise _Stop(Status.FUEL)
        self.iterations += 1

    def _call(self, s: A.Call, proc: A.ProcDef, env: dict[str, str], depth: int) -> Iterator[int]:
        if depth >= self.budget.max_depth:
            raise _Stop(Status.DEPTH)
        self._fuel()
        inner = {p.name: env.get(a, a) for p, a in zip(proc.params, s.args)}
        try:
            yield from self._seq(proc.body, inner, depth + 1)
        except _Return:
            pass
