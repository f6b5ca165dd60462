"""N worlds of one task as one Stable-Baselines3 ``VecEnv``, all stepped in one call.

Under ``DummyVecEnv`` a step of one env goes through ``Monitor``, the observation
wrapper and :class:`~pbrlang.rl.env.TaskEnv`, and ``DummyVecEnv`` deep-copies every
info: 12-17 µs per Karel step, beside a skill call of under half a microsecond.
:class:`TaskVecEnv` holds the worlds itself: one Python loop calls the skills, the
observations are written in place into one ``(N, ...)`` array (:mod:`pbrlang.rl.observe`)
and that array is copied once per step.

It gives what ``make_vec_env(TaskEnv, n_envs=N, seed=s)`` gives under ``DummyVecEnv``
(``baseline.make_env`` for ``channels_first``), step for step (tested): the same observations, float32 rewards, dones and infos --
TaskEnv's, ``TimeLimit.truncated``, and at an episode's end ``terminal_observation`` and
Monitor's ``episode`` record (``r``, ``l``, ``t``); env ``i`` takes seed ``s + i`` at the
first reset after :meth:`seed`, and each later episode's seed from its own generator, as
``TaskEnv.reset()`` draws it.  So PPO trained on it is the same model.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from pbrlang.rl.env import TaskEnv
from pbrlang.rl.observe import rows_observer


class TaskVecEnv(VecEnv):
    """``n_envs`` episodes of ``task`` (a task file or domain id, as for TaskEnv) side by side.

    ``channels_first``: a grid state (3-D) as ``C x H x W`` float32, the layout of
    :class:`~pbrlang.rl.networks.ChannelsFirst` that the DRL baseline's CNN reads.
    ``worlds``, ``seeds``, ``steps`` and ``totals`` are each env's world, episode seed,
    steps and return so far."""

    def __init__(self, task: str, n_envs: int = 1, observation: str = "abs", channels_first: bool = False,
                 **env_args: Any) -> None:
        self.env = env = TaskEnv(task, observation=observation, **env_args)
        """Its actions, spaces, horizon and domain (all worlds share the domain: it makes them)."""
        space = env.observation_space
        grid = channels_first and len(space.shape) == 3
        if grid:
            from pbrlang.rl.networks import ChannelsFirst

            space = ChannelsFirst(env).observation_space
        super().__init__(n_envs, space, env.action_space)
        self.obs = np.zeros((n_envs, *space.shape), dtype=space.dtype)
        rows = [row.transpose(1, 2, 0) if grid else row for row in self.obs]
        self._rows = rows_observer(env._observer, env.domain, self.obs, rows)
        self._skills, self._threshold = env._skills, env._threshold
        self._rngs: list[np.random.Generator | None] = [None] * n_envs
        self.worlds: list[Any] = [None] * n_envs
        self.seeds, self.steps, self.totals = [0] * n_envs, [0] * n_envs, [0.0] * n_envs
        self._blank: list[dict[str, Any]] = [{}] * n_envs
        """Each env's info of this episode before its first step, copied for every step's."""
        self.t_start = time.time()
        self._actions: list[int] = []

    def _start(self, i: int, seed: int | None) -> None:
        """A new episode in env ``i``, as ``TaskEnv.reset(seed=seed)`` starts it."""
        if seed is not None:
            self._rngs[i], _ = seeding.np_random(seed)
        elif self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random()
        episode = seed if seed is not None else int(self._rngs[i].integers(0, 2**31 - 1))
        self.worlds[i] = world = self.env.domain.reset(episode)
        self.seeds[i], self.steps[i], self.totals[i] = episode, 0, 0.0
        self._rows.write(i, world)
        self.reset_infos[i] = {"seed": episode, "steps": 0, "return": 0.0,
                               "is_success": self.env.domain.is_success(world, 0.0)}
        self._blank[i] = {"seed": episode, "steps": 0, "return": 0.0, "is_success": False,
                          "TimeLimit.truncated": False}

    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            self._start(i, self._seeds[i])
        self._reset_seeds()
        self._reset_options()
        return self.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs).tolist()

    def step_wait(self):
        worlds, steps, totals, skills, blank = self.worlds, self.steps, self.totals, self._skills, self._blank
        horizon, threshold, is_success = self.env.horizon, self._threshold, self.env.domain.is_success
        rewards, dones, infos = [], [], []
        for i, a in enumerate(self._actions):
            f, args = skills[a]
            world = worlds[i]
            reward = float(f(world, *args))
            steps[i] = n = steps[i] + 1
            totals[i] = total = totals[i] + reward
            info = blank[i].copy()  # cheaper than a dict display of five keys
            info["steps"] = n
            info["return"] = total
            success = total >= threshold if threshold is not None else is_success(world, total)
            if success:
                info["is_success"] = success
            done = world.done or n >= horizon
            if done:
                self._end(i, world, info)
            rewards.append(reward)
            dones.append(done)
            infos.append(info)
        self._rows.update(worlds)
        return self.obs.copy(), np.array(rewards, dtype=np.float32), np.array(dones, dtype=bool), infos

    def _end(self, i: int, world: Any, info: dict[str, Any]) -> None:
        """Truncation, Monitor's record and the last observation into ``info``, then the next episode."""
        del info["TimeLimit.truncated"]  # after "episode", in DummyVecEnv's order
        info["episode"] = {"r": round(info["return"], 6), "l": info["steps"],
                           "t": round(time.time() - self.t_start, 6)}
        info["TimeLimit.truncated"] = not world.done
        self._rows.update([world], i)
        info["terminal_observation"] = self.obs[i].copy()
        self._start(i, None)

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The TaskEnv's attribute (actions, spaces, horizon, ...), the same for every env."""
        return [getattr(self.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise NotImplementedError("TaskVecEnv's envs share one TaskEnv's settings: make a new TaskVecEnv")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs):
        raise NotImplementedError("TaskVecEnv holds worlds, not envs: use TaskEnv for env methods")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """True for Monitor: the infos carry its ``episode`` record (``evaluate_policy`` asks)."""
        return [issubclass(Monitor, wrapper_class) for _ in self._get_indices(indices)]
