"""Gymnasium wrappers of the Karel tasks.

``KarelGymEnv(task="karel-harvester", **env_args)`` wraps one registered Karel task:

* actions: ``Discrete(5)`` in signature skill order -- 0 move, 1 turnLeft,
  2 turnRight, 3 pickUp(marker), 4 put(marker);
* observations: ``Box(0, 1, (H, W, 16), uint8)``, the LEAPS state tensor (channels
  0-3 agent facing N/E/S/W, 4 wall, 5-15 one-hot marker count 0..10);
* reward: the skill's reward (the change of the task score);
* ``terminated``: the world's ``done``; ``truncated``: the horizon (the task's
  skill-call budget, or ``horizon=`` in ``env_args``) reached first;
* ``info``: ``{"score": ..., "steps": ...}``;
* ``render_mode``: ``"rgb_array"`` (:func:`~pbrlang.domains.karel.render.render_rgb`)
  or ``"ansi"`` (the text map).

Gymnasium ids (registered by ``import pbrlang`` once Gymnasium is imported, see
:mod:`pbrlang.gym_ids`; ``gymnasium.make("pbrlang:pbrlang/Karel-Maze-v0")`` needs no import)::

    pbrlang/Karel-StairClimber-v0   pbrlang/Karel-FourCorners-v0   pbrlang/Karel-TopOff-v0
    pbrlang/Karel-Maze-v0           pbrlang/Karel-CleanHouse-v0    pbrlang/Karel-Harvester-v0
    pbrlang/Karel-DoorKey-v0

``gymnasium.make("pbrlang/Karel-Maze-v0", size=100, blocked_move="turn_around")``
passes env args through to the task.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pbrlang.domains.base import make, registered
from pbrlang.domains.karel.render import render_rgb, render_text
from pbrlang.domains.karel.tasks import TASKS, KarelTask
from pbrlang.domains.karel.world import NUM_CHANNELS, KarelWorld

GYM_NAMESPACE = "pbrlang"
GYM_VERSION = 0


def gym_id(task_id: str) -> str:
    """The Gymnasium id of a Karel task id, e.g. ``karel-maze`` -> ``pbrlang/Karel-Maze-v0``."""
    return f"{GYM_NAMESPACE}/Karel-{TASKS[task_id].gym_name}-v{GYM_VERSION}"


GYM_IDS: dict[str, str] = {
    s.id: s.gym_id for s in registered() if s.gym_entry_point == f"{__name__}:KarelGymEnv"
}
"""Karel task id -> Gymnasium id (as the registry declares them)."""


class KarelGymEnv(gym.Env):
    """A Karel task as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 8}

    def __init__(
        self,
        task: str = "karel-harvester",
        render_mode: str | None = None,
        cell: int = 16,
        **env_args: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.task_id = task
        self.domain: KarelTask = make(task, **env_args)  # type: ignore[assignment]
        self.render_mode = render_mode
        self.cell = cell
        self.horizon = self.domain.horizon
        h, w = self.domain.height, self.domain.width
        self.observation_space = spaces.Box(0, 1, shape=(h, w, NUM_CHANNELS), dtype=np.uint8)
        self.action_space = spaces.Discrete(len(KarelWorld.SKILL_NAMES))
        self._skills = tuple(self.domain.skill(name) for name in KarelWorld.SKILL_NAMES)
        self.world: KarelWorld | None = None
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(0, 2**31 - 1))
        self.world = self.domain.reset(episode_seed)
        self.steps = 0
        return self._obs(), self._info()

    def step(self, action: Any):
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        a = int(action)
        if not 0 <= a < len(self._skills):
            raise ValueError(f"action must be in 0..{len(self._skills) - 1}, got {action!r}")
        world = self.world
        if a >= 3:
            reward = self._skills[a](world, "marker")
        else:
            reward = self._skills[a](world)
        self.steps += 1
        terminated = bool(world.done)
        truncated = not terminated and self.steps >= self.horizon
        return self._obs(), float(reward), terminated, truncated, self._info()

    def render(self):
        if self.world is None or self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            return render_text(self.world)
        return render_rgb(self.world, cell=self.cell)

    def _obs(self) -> np.ndarray:
        assert self.world is not None
        return self.world.observation(dtype=np.uint8)

    def _info(self) -> dict[str, Any]:
        assert self.world is not None
        return {"score": self.world.score, "steps": self.steps}


def register_gym_envs() -> list[str]:
    """Register every Karel task with Gymnasium (idempotent); returns the ids."""
    from pbrlang.gym_ids import register_gym_envs as register_all

    register_all()
    return list(GYM_IDS.values())
