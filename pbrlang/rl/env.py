"""Any pbrlang task as a Gymnasium environment, so that a neural agent can be trained on
the very tasks, seeds and rewards that programs are synthesized for.

``TaskEnv("tasks/karel/maze.toml")`` (a task file) or ``TaskEnv("karel-maze", size=12)``
(a domain id and env args):

* actions: ``Discrete(n)`` over the task's ground skills, in order -- the skills of the
  task file's ``actions`` (``return`` and procedures are not skills and are left out), else
  every ground skill of the domain's signature; one ``step`` is one skill call;
* observations, by ``observation=``: ``"abs"`` (the default, every domain) -- α(σ), the
  truth values of the task's ground predicates, as ``MultiBinary(k)``; ``"raw"`` -- the
  domain's own state tensor (:meth:`Domain.observation`) as a uint8 ``Box``; each a new
  array, copied from one kept ready (:mod:`pbrlang.rl.observe`);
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
from pbrlang.rl.observe import AbsObserver, raw_observer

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
        ground = sig.ground_predicates()
        bits = [i for i in range(len(ground)) if mask >> i & 1]
        self.predicate_names = [f"{ground[i][0]}({', '.join(ground[i][1])})" if ground[i][1] else ground[i][0]
                                for i in bits]
        self.world = self.domain.reset(0)
        if observation == "raw":
            self._observer = raw_observer(self.domain, self.world)
            try:
                shape = self._observer.reset(self.world).shape
            except NotImplementedError as e:
                raise NoRawObservation(f"{e}: use observation='abs'") from None
            self.observation_space = spaces.Box(0, self.domain.observation_high, shape=shape, dtype=np.uint8)
        else:
            self._observer = AbsObserver(self.domain.abstraction(), bits)
            self.observation_space = spaces.MultiBinary(len(bits))
        self._observe = self._observer.__call__
        # the domain's own is_success is a threshold on the return: inlined in step
        plain = type(self.domain).is_success is Domain.is_success
        self._threshold = self.domain.success_threshold - 1e-9 if plain else None
        self.seed_used = 0
        self.steps = 0
        self.total = 0.0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        episode = seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        self.world = self.domain.reset(episode)
        self.seed_used, self.steps, self.total = episode, 0, 0.0
        return self._observer.reset(self.world), self._info()

    def step(self, action: Any):
        f, args = self._skills[int(action)]
        world = self.world
        reward = float(f(world, *args))
        self.steps = steps = self.steps + 1
        self.total = total = self.total + reward
        terminated = bool(world.done)
        threshold = self._threshold
        success = total >= threshold if threshold is not None else self.domain.is_success(world, total)
        return (self._observe(world), reward, terminated, not terminated and steps >= self.horizon,
                {"seed": self.seed_used, "steps": steps, "return": total, "is_success": success})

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
