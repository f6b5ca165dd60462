"""The search-loop protocol PBR_Prog, PBR_Sket, the enumerators and EnumS+PBR_Prog share.

Every search is run as ``search.run(time_budget, max_candidates, progress,
should_stop) -> ProgResult``: it stops at the first of its budgets, a stop
request or its own end, and says which with a :class:`Status`.  :class:`Limits`
holds the budgets of one ``run`` call, :class:`Progress` paces its reports.  Candidate budgets are checked only
between the search's steps (queue entries, rounds), so a seed gives the same
candidates on every machine; the clock and a stop request are also checked
inside a step (a leaf search of an MCTS round), so a large step cannot hold a
run past its time budget or a Ctrl-C.
"""

from __future__ import annotations

import math
import time
from enum import StrEnum
from typing import Callable, Protocol


class Status(StrEnum):
    """How a search ended; the values are the ``status`` strings of the JSON records."""

    SOLVED = "solved"
    """The threshold is reached on every training (and validation) seed."""
    BUDGET = "budget"
    """The time or candidate budget ran out."""
    EXHAUSTED = "exhausted"
    """Nothing is left to search (an empty queue, every leaf search ended)."""
    INTERRUPTED = "interrupted"
    """A stop was asked for (a signal, or the caller's ``should_stop``)."""
    OVERFIT = "overfit"
    """The training (and validation) seeds were passed, the evaluation seeds were not:
    set by the driver after evaluating, never by a search (see :mod:`~pbrlang.synth.heldout`)."""


class Limits:
    """The budgets of one ``run`` call: a deadline, a candidate limit, a stop request."""

    __slots__ = ("deadline", "cand_limit", "should_stop")

    def __init__(self, time_budget: float | None, max_candidates: int | None,
                 should_stop: Callable[[], bool] | None, candidates: int = 0):
        if time_budget is not None and math.isnan(time_budget):
            raise ValueError("a time budget cannot be NaN")
        self.deadline = None if time_budget is None else time.perf_counter() + time_budget
        self.cand_limit = None if max_candidates is None else candidates + max_candidates
        self.should_stop = should_stop

    def out_of_time(self) -> bool:
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def stop_asked(self) -> bool:
        return self.should_stop is not None and self.should_stop()

    def reached(self, candidates: int) -> Status | None:
        """Between two steps: BUDGET (time or candidates spent), INTERRUPTED, or None."""
        if self.out_of_time() or (self.cand_limit is not None and candidates >= self.cand_limit):
            return Status.BUDGET
        if self.stop_asked():
            return Status.INTERRUPTED
        return None

    def cut(self) -> bool:
        """Inside a step: whether to end it now (time spent, or a stop asked for)."""
        return self.out_of_time() or self.stop_asked()


class Progress:
    """A search's ``progress(search)`` callback, called at most every ``interval`` seconds
    while it runs (:meth:`tick`) and once when it ends (:meth:`done`)."""

    __slots__ = ("callback", "interval", "last")

    def __init__(self, callback: Callable | None, interval: float = 0.1):
        self.callback, self.interval, self.last = callback, interval, 0.0

    def tick(self, search) -> None:
        if self.callback is not None:
            now = time.perf_counter()
            if now - self.last > self.interval:
                self.last = now
                self.callback(search)

    def done(self, search) -> None:
        if self.callback is not None:
            self.callback(search)


class SearchLoop(Protocol):
    """What the driver and the progress display use of any search."""

    stats: object
    best_reward: float

    def run(self, time_budget: float | None = None, max_candidates: int | None = None,
            progress: Callable | None = None, should_stop: Callable[[], bool] | None = None): ...
