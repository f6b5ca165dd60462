"""Budgets that make every run terminate, and what a run reports.

A run ends in exactly one way (:class:`Status`): the program finished, it
executed ``return``, the episode ended (the world is ``done``), execution
reached a hole (the paper's (bottom, ??)), or a budget ran out — the horizon
on skill calls, the fuel on loop iterations, or the procedure-depth limit.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

from pbrlang.lang import ast as A


class Status(str, enum.Enum):
    FINISHED = "finished"
    RETURNED = "returned"
    TERMINATED = "terminated"
    HOLE = "hole"
    HORIZON = "horizon"
    FUEL = "fuel"
    DEPTH = "depth"

    @property
    def is_budget(self) -> bool:
        return self in (Status.HORIZON, Status.FUEL, Status.DEPTH)


@dataclass(frozen=True)
class Budget:
    """Limits on one episode.  ``None`` fields take the defaults below."""

    horizon: int | None = None
    """Most skill calls per episode; default: the domain's horizon."""
    fuel: int | None = None
    """Most loop iterations per episode (ends loops that make no progress); default 10 x horizon."""
    max_depth: int = 64
    """Deepest procedure-call nesting (ends infinite recursion)."""

    def resolve(self, domain_horizon: int) -> "Budget":
        h = self.horizon if self.horizon is not None else domain_horizon
        f = self.fuel if self.fuel is not None else max(1000, 10 * h)
        return Budget(h, f, self.max_depth)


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
    iterations: int
    world: Any
    node: A.Stmt | None = None
    """Where the run stopped: the hole, or the statement whose budget ran out."""
    trace: list[TraceStep] | None = field(default=None, repr=False)

    @property
    def complete(self) -> bool:
        """True unless execution stopped at a hole."""
        return self.status is not Status.HOLE

    def where(self) -> str:
        if self.node is None or self.node.span is None:
            return ""
        return f"{self.node.span.line}:{self.node.span.column}"

    def describe(self) -> str:
        """One line for humans, e.g. ``horizon of 1000 skill calls reached at 3:9``."""
        at = f" at {self.where()}" if self.where() else ""
        if self.status is Status.HOLE:
            return f"reached hole {self.node}{at}"
        if self.status is Status.HORIZON:
            return f"horizon reached after {self.steps} skill calls{at}"
        if self.status is Status.FUEL:
            return f"loop fuel exhausted after {self.iterations} iterations{at}"
        if self.status is Status.DEPTH:
            return f"procedure depth limit reached{at}"
        return self.status.value
