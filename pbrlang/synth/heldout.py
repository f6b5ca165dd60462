"""Held-out evaluation: a program is ``solved`` when it passes the evaluation seeds, not
only the training seeds it was searched on.

The evaluation seeds 0..E-1 stay held out: the search never runs a program on them.
What it may learn from are validation worlds, drawn from their own seed range
(:func:`~pbrlang.synth.driver.validation_seeds`): once the training seeds pass, the
first validation world that fails joins them as a counterexample.  When the program
still misses the task's target on the evaluation seeds, its status is ``overfit``,
and, while budget and rounds are left, the search starts again from the same training
seeds with more validation worlds (:func:`next_validation`).  The evaluation only
tells it *that* the validation set was too small, never which world failed.
"""

from __future__ import annotations

from pbrlang.synth.loop import Status
from pbrlang.synth.task import Task

VALIDATION_MIN = 100
"""The validation worlds of the first round after an overfit program (at least)."""

VALIDATION_MAX = 100_000
"""The most validation worlds a round gets (the task file's own limit)."""


def eval_target(task: Task) -> float:
    """The mean evaluation reward that solves the task: ``eval_target``, else the threshold."""
    return task.threshold if task.eval_target is None else task.eval_target


def held_out_status(task: Task, status: Status, eval_reward: float | None) -> Status:
    """The run's status once evaluated: a search ``solved`` on its training and validation
    seeds is ``overfit`` when the evaluation misses the target; other statuses, and an
    evaluation that was skipped (``None``), leave it as it is."""
    if status == Status.SOLVED and eval_reward is not None and eval_reward < eval_target(task) - 1e-9:
        return Status.OVERFIT
    return status


def next_validation(seeds: int) -> int:
    """The validation worlds of the next round: twice as many, at least :data:`VALIDATION_MIN`."""
    return min(max(2 * seeds, VALIDATION_MIN), VALIDATION_MAX)
