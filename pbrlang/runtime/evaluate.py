"""Evaluate a program over many seeds: the one evaluator interface everything uses.

``pbrlang run``, the synthesizer's EVAL (Algorithm 1) and the benchmarks all go
through :class:`Evaluator`, so a process pool or a cluster backend can replace
:class:`SerialEvaluator` without touching them.  Results are per seed and
deterministic: the same program, domain and seeds give the same numbers.
"""

from __future__ import annotations

import statistics
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterable, Protocol

from pbrlang.domains.base import Domain
from pbrlang.lang import ast as A
from pbrlang.runtime.compiler import CompiledProgram
from pbrlang.runtime.outcome import BUDGET_STOPS, Budget, Outcome, Status


@dataclass(frozen=True)
class EpisodeResult:
    seed: int
    reward: float
    steps: int
    status: Status
    success: bool
    where: str = ""
    extras: dict = field(default_factory=dict)
    """Domain-specific numbers (:meth:`~pbrlang.domains.base.Domain.episode_extras`)."""
    sim_steps: int = 0
    """Simulator steps (the world's counter; the skill calls for a world without one)."""
    seconds: float | None = None
    """Wall-clock seconds of the run, measured only under a ``seconds`` budget."""


@dataclass
class Evaluation:
    """Per-seed results and their summary."""

    episodes: list[EpisodeResult] = field(default_factory=list)

    @property
    def rewards(self) -> list[float]:
        return [e.reward for e in self.episodes]

    @property
    def mean_reward(self) -> float:
        return statistics.fmean(self.rewards) if self.episodes else 0.0

    @property
    def std_reward(self) -> float:
        return statistics.pstdev(self.rewards) if len(self.episodes) > 1 else 0.0

    @property
    def min_reward(self) -> float:
        return min(self.rewards, default=0.0)

    @property
    def max_reward(self) -> float:
        return max(self.rewards, default=0.0)

    @property
    def success_rate(self) -> float:
        return sum(e.success for e in self.episodes) / len(self.episodes) if self.episodes else 0.0

    @property
    def total_steps(self) -> int:
        return sum(e.steps for e in self.episodes)

    @property
    def mean_steps(self) -> float:
        return self.total_steps / len(self.episodes) if self.episodes else 0.0

    @property
    def statuses(self) -> Counter:
        return Counter(e.status.value for e in self.episodes)

    @property
    def extras(self) -> dict[str, float]:
        """The mean of each domain-specific number over the episodes."""
        keys = dict.fromkeys(k for e in self.episodes for k in e.extras)
        return {k: statistics.fmean(e.extras.get(k, 0.0) for e in self.episodes) for k in keys}

    @property
    def total_sim_steps(self) -> int:
        return sum(e.sim_steps for e in self.episodes)

    @property
    def budget_stops(self) -> int:
        return sum(e.status.is_budget for e in self.episodes)

    @property
    def budget_stops_by(self) -> dict[str, int]:
        """Budget stops per budget that ran out (``horizon``, ``sim_steps``, ``seconds``,
        ``fuel``, ``depth``), only those that happened, in that order."""
        counts = self.statuses
        return {s.value: counts[s.value] for s in BUDGET_STOPS if counts[s.value]}

    def summary(self) -> dict:
        return {
            "episodes": len(self.episodes),
            "mean_reward": self.mean_reward,
            "std_reward": self.std_reward,
            "min_reward": self.min_reward,
            "max_reward": self.max_reward,
            "success_rate": self.success_rate,
            "mean_steps": self.mean_steps,
            "total_steps": self.total_steps,
            "total_sim_steps": self.total_sim_steps,
            "budget_stops": self.budget_stops,
            "budget_stops_by": self.budget_stops_by,
            "statuses": dict(sorted(self.statuses.items())),
            **{f"mean_{k}": v for k, v in self.extras.items()},
        }


def episode_result(domain: Domain, seed: int, out: Outcome) -> EpisodeResult:
    return EpisodeResult(
        seed, out.reward, out.steps, out.status, domain.is_success(out.world, out.reward), out.where(),
        domain.episode_extras(out.world), out.sim_steps, out.seconds,
    )


class Evaluator(Protocol):
    """Runs a program on a domain for each seed."""

    def evaluate(
        self,
        program: A.Program,
        domain: Domain,
        seeds: Iterable[int],
        budget: Budget = Budget(),
        progress: Callable[[int], None] | None = None,
    ) -> Evaluation: ...


class SerialEvaluator:
    """In-process evaluation, one episode after another, with the compiled fast path."""

    def evaluate(
        self,
        program: A.Program,
        domain: Domain,
        seeds: Iterable[int],
        budget: Budget = Budget(),
        progress: Callable[[int], None] | None = None,
    ) -> Evaluation:
        compiled = CompiledProgram(program, domain, budget)
        ev = Evaluation()
        for seed in seeds:
            ev.episodes.append(episode_result(domain, seed, compiled.run_seed(seed)))
            if progress is not None:
                progress(1)
        return ev
