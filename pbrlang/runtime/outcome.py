"""Budgets that make every run terminate, and what a run reports.

A run ends in exactly one way (:class:`Status`): the program finished, it
executed ``return``, the episode ended (the world is ``done``), execution
reached a hole (the paper's (bottom, ??)), or a budget ran out.  A budget is
kept in three units of cost — skill calls (the horizon), simulator steps and
wall-clock seconds — and two guards against programs that cost nothing but
never end: fuel (loop iterations and procedure calls) and the procedure-depth
limit.  Each stop is reported with the status named after its budget.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

from pbrlang.domains.base import sim_steps
from pbrlang.lang import ast as A


class Status(str, enum.Enum):
    FINISHED = "finished"
    RETURNED = "returned"
    TERMINATED = "terminated"
    HOLE = "hole"
    HORIZON = "horizon"
    SIM_STEPS = "sim_steps"
    SECONDS = "seconds"
    FUEL = "fuel"
    DEPTH = "depth"

    @property
    def is_budget(self) -> bool:
        return self in BUDGET_STOPS


BUDGET_STOPS = (Status.HORIZON, Status.SIM_STEPS, Status.SECONDS, Status.FUEL, Status.DEPTH)
"""The statuses of a run that a budget stopped, in the order the budgets are listed."""


@dataclass(frozen=True)
class Budget:
    """Limits on one episode.  ``None`` takes the default below.

    Every limit is checked before the work it bounds: the horizon, simulator steps
    and seconds before each skill call (so a skill that runs many simulator steps
    may overshoot ``sim_steps`` by its own steps), fuel and seconds before each
    loop iteration and procedure call, depth before each procedure call.
    """

    horizon: int | None = None
    """Most skill calls per episode; default: the domain's horizon."""
    fuel: int | None = None
    """Most loop iterations plus procedure calls per episode (ends loops and recursion
    that make no progress); default max(1000, 10 x horizon)."""
    max_depth: int = 64
    """Deepest procedure-call nesting (ends infinite recursion)."""
    sim_steps: int | None = None
    """Most simulator steps per episode, as the world counts them (``World.sim_steps``;
    one per skill call for a world without the counter); default: no limit."""
    seconds: float | None = None
    """Most wall-clock seconds per episode; default: no limit."""

    def checked(self) -> "Budget":
        """This budget, if every limit is possible; else ValueError saying which is not.
        (Any limit stops a run; a negative one at once, a ``nan`` of seconds never.)"""
        for name in ("horizon", "fuel", "max_depth", "sim_steps"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, int) or v < 0):
                raise ValueError(f"budget {name} must be a whole number >= 0, not {v!r}")
        if self.seconds is not None and not 0 <= self.seconds < math.inf:  # nan fails too
            raise ValueError(f"budget seconds must be a finite number >= 0, not {self.seconds!r}")
        return self

    def resolve(self, domain_horizon: int) -> "Budget":
        h = self.horizon if self.horizon is not None else domain_horizon
        f = self.fuel if self.fuel is not None else max(1000, 10 * h)
        return Budget(h, f, self.max_depth, self.sim_steps, self.seconds)


@dataclass(frozen=True)
class TraceStep:
    """One skill call: the action, its reward, and alpha(sigma) before and after."""

    index: int
    action: str
    reward: float
    alpha_before: int
    alpha_after: int
    span: A.Span | None


@dataclass
class Outcome:
    """The result of running a program for one episode."""

    status: Status
    reward: float
    steps: int
    """Skill calls."""
    iterations: int
    """Fuel used: loop iterations plus procedure calls."""
    world: Any
    node: A.Stmt | None = None
    """Where the run stopped: the hole, or the statement whose budget ran out."""
    trace: list[TraceStep] | None = field(default=None, repr=False)
    seconds: float | None = None
    """Wall-clock seconds the run took, measured only under a ``seconds`` budget."""

    @property
    def sim_steps(self) -> int:
        """Simulator steps since the world's reset: its ``sim_steps`` counter, else the skill calls."""
        return sim_steps(self.world, self.steps)

    @property
    def complete(self) -> bool:
        """True unless execution stopped at a hole."""
        return self.status is not Status.HOLE

    def where(self) -> str:
        if self.node is None or self.node.span is None:
            return ""
        return f"{self.node.span.line}:{self.node.span.column}"

    def describe(self) -> str:
        """One line for humans, e.g. ``horizon reached after 1000 skill calls at 3:9``."""
        at = f" at {self.where()}" if self.where() else ""
        if self.status is Status.HOLE:
            return f"reached hole {self.node}{at}"
        if self.status is Status.HORIZON:
            return f"horizon reached after {self.steps} skill calls{at}"
        if self.status is Status.SIM_STEPS:
            return f"simulator-step budget reached after {self.sim_steps} steps{at}"
        if self.status is Status.SECONDS:
            return f"time budget reached after {self.seconds:.3g} s{at}"
        if self.status is Status.FUEL:
            return f"fuel exhausted after {self.iterations} loop iterations and procedure calls{at}"
        if self.status is Status.DEPTH:
            return f"procedure depth limit reached{at}"
        return self.status.value
