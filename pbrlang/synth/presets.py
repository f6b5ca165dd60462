"""Task-file presets: named bundles of settings a task file takes with ``preset = "NAME"``.

A preset is written in the task-file layout (top-level keys and tables); the file's
own keys override it key by key.  A task file names its preset: none is implied by
the domain, so every setting a search uses can be traced from the file alone.
"""

from __future__ import annotations

from typing import Any


def merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``extra`` over ``base``, key by key in every table: how a file's keys override its preset."""
    out = dict(base)
    for key, value in extra.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


_KAREL = {
    "actions": ["move", "turnLeft", "turnRight", "pickUp(marker)", "put(marker)", "return"],
    "predicates": ["frontIsClear", "leftIsClear", "rightIsClear", "present(marker)"],
    "search": {"time_budget_s": 300},
    "validation": {"seeds": 100},
}
"""The LEAPS/HPRL Karel tasks as the paper's Table 6 runs them: the whole DSL; with 100
validation worlds, so a program that passes only its 5 training seeds meets a
counterexample in its own search rather than in a second one after the evaluation."""

_MINIGRID = {
    "search": {"time_budget_s": 300, "noop_keeps_merges": False},
    "restarts": {"candidates": 20000},
    "validation": {"seeds": 100},
    "output": {"eval_seeds": 5000},
}
"""The paper's MiniGrid tasks (Fig. 20): restarts, validation seeds, 5000 evaluation seeds."""

_MINIGRID_STEP = merge(_MINIGRID, {
    "search": {"train_seeds": 15, "lambda": 0.1},
    "validation": {"seeds": 200},
    "mcts": {"max_loops": 1},
})
"""A hand-written MiniGrid curriculum step: one behaviour (one loop), more training seeds."""

_MINIGRID_SWEEP = merge(_MINIGRID_STEP, {
    "mcts": {"nested_loops": False, "prune_start_loops": True, "stall": 0.8},
})
"""A LockedRoom room-sweep step: PBR_Sket's extensions for sequences of loops."""

PRESETS: dict[str, dict[str, Any]] = {
    "karel": _KAREL,
    "minigrid": _MINIGRID,
    "minigrid-step": _MINIGRID_STEP,
    "minigrid-sweep": _MINIGRID_SWEEP,
}
