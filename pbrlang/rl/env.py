"""Any pbrlang task as a Gymnasium environment, so that a neural agent can be trained on
the very tasks, seeds and rewards that programs are synthesized for.

``TaskEnv("tasks/karel/maze.toml")`` (a task file) or ``TaskEnv("karel-maze", size=12)``
(a domain id and env args):

* actions: ``Discrete(n)`` over the task's ground skills, in order -- the skills of the
  task file's ``actions`` (``return`` and procedures are not skills and are left out), else
  every ground skill of the domain's signature; one ``step`` is one skill call;
* observations, by ``observation=``: ``"abs"`` (the default, every domain) -- α(σ), the
  truth values of the task's ground predicates, as ``MultiBinary(k)``; ``"raw"`` -- the
  domain's own state tensor (:meth:`Domain.observation`) as a uint8 ``Box``;
* reward: the skill call's; ``terminated``: the world is done; ``truncated``: the horizon
  (the task's, else the domain's) reached first;
* ``reset(seed=s)`` starts from ``domain.reset(s)``, the world of ``pbrlang run --seed s``;
  ``reset()`` without a seed draws the next episode's seed from the env's generator;
* ``info``: ``seed``, ``steps``, ``return`` (the episode's reward so far) and ``is_success``.

Every registered domain is a Gymnasium id ``pbrlang/<domain-id>-v0`` (:mod:`pbrlang.gym_ids`),
e.g. ``gymnasium.make("pbrlang/minigrid-doorkey-v0", observation="raw")``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from pbrlang.domains.base import Domain, make

OBSERVATIONS = ("abs", "raw")


class NoRawObservation(ValueError):
    """The domain has no state tensor (:meth:`Domain.observation`) for ``observation="raw"``."""


class TaskEnv(gym.Env):
    """A pbrlang task as a Gymnasium environment (see the module docstring)."""

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 8}

    def __init__(self, task: str = "karel-harvester", observation: str = "abs",
                 render_mode: str | None = None, **env_args: Any) -> None:
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.domain, actions, mask, horizon = _task(task, env_args)
        self.task = task
        self.observation_kind = observation
        self.render_mode = render_mode
        self.horizon = horizon
        sig = self.domain.signature
        self.actions = [(n, tuple(a)) for n, a in actions]
        """The ground skill ``(name, args)`` of each action index."""
        self.action_names = [f"{n}({', '.join(a)})" if a else n for n, a in actions]
        self._skills = [(self.domain.skill(n), a) for n, a in actions]
        self.action_space = spaces.Discrete(len(actions))
        self._alpha = self.domain.abstraction()
        ground = sig.ground_predicates()
        self._bits = [i for i in range(len(ground)) if mask >> i & 1]
        self.predicate_names = [f"{ground[i][0]}({', '.join(ground[i][1])})" if ground[i][1] else ground[i][0]
                                for i in self._bits]
        self.world = self.domain.reset(0)
        if observation == "raw":
            try:
                shape = self._raw().shape
            except NotImplementedError as e:
                raise NoRawObservation(f"{e}: use observation='abs'") from None
            self.observation_space = spaces.Box(0, self.domain.observation_high, shape=shape, dtype=np.uint8)
            self._obs = self._raw
        else:
            self.observation_space = spaces.MultiBinary(len(self._bits))
            self._obs = self._abs
        self.seed_used = 0
        self.steps = 0
        self.total = 0.0

    def _raw(self) -> np.ndarray:
        obs = np.asarray(self.domain.observation(self.world))
        return obs.view(np.uint8) if obs.dtype == np.bool_ else obs.astype(np.uint8, copy=False)

    def _abs(self) -> np.ndarray:
        bits = self._alpha(self.world)
        return np.array([bits >> i & 1 for i in self._bits], dtype=np.int8)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        episode = seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        self.world = self.domain.reset(episode)
        self.seed_used, self.steps, self.total = episode, 0, 0.0
        return self._obs(), self._info()

    def step(self, action: Any):
        f, args = self._skills[int(action)]
        world = self.world
        reward = float(f(world, *args))
        self.steps += 1
        self.total += reward
        terminated = bool(world.done)
        truncated = not terminated and self.steps >= self.horizon
        return self._obs(), reward, terminated, truncated, self._info()

    def _info(self) -> dict[str, Any]:
        return {"seed": self.seed_used, "steps": self.steps, "return": self.total,
                "is_success": self.domain.is_success(self.world, self.total)}

    def render(self):
        if self.render_mode == "ansi":
            return self.domain.render_text(self.world)
        if self.render_mode == "rgb_array":
            return self.domain.render_rgb(self.world)
        return None


def _task(task: str, env_args: dict[str, Any]) -> tuple[Domain, list, int, int]:
    """The domain, ground skills, predicate mask and horizon of a task file or domain id."""
    if task.endswith(".toml") or Path(task).is_file():
        from pbrlang.synth.task import load_task

        t = load_task(task)
        domain = make(t.env, **{**t.env_args, **env_args})
        sig = domain.signature
        skills = {s.name for s in sig.skills}
        actions = [g for g in t.ground_actions(sig) if g[0] in skills]
        if not actions:
            raise ValueError(f"{task}: its actions include no skill of {t.env}")
        return domain, actions, t.predicate_mask(sig), t.horizon or domain.horizon
    domain = make(task, **env_args)
    ground = domain.signature.ground_predicates()
    return domain, list(domain.signature.ground_skills()), (1 << len(ground)) - 1, domain.horizon
