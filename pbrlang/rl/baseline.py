"""The paper's deep-RL baselines (§5, Appendix E) on a pbrlang task file.

* ``ppo`` (DRL): Stable-Baselines3's PPO on the raw state -- the CNN of
  :mod:`pbrlang.rl.networks` for a grid state, an MLP for a vector state;
* ``ppo-abs`` (DRL-abs): sb3-contrib's RecurrentPPO with an LSTM policy on α(σ).

Both act with the task's skills through :class:`pbrlang.rl.env.TaskEnv` -- trained on
``--workers`` of them side by side in one :class:`pbrlang.rl.vecenv.TaskVecEnv` -- and are
evaluated as a synthesized program is: the deterministic policy on seeds
``0..eval_seeds-1``, one :class:`~pbrlang.runtime.evaluate.EpisodeResult` per seed.
Importing this module imports torch: check :func:`pbrlang.rl.extra.require` first.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time
import zipfile
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np
import torch
from sb3_contrib import RecurrentPPO
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from pbrlang.rl.env import TaskEnv
from pbrlang.rl.networks import HEADS, ChannelsFirst, GridCNN
from pbrlang.rl.vecenv import TaskVecEnv
from pbrlang.runtime.evaluate import EpisodeResult, Evaluation
from pbrlang.runtime.outcome import Status


@dataclass(frozen=True)
class Method:
    observation: str
    label: str
    algorithm: type


METHODS = {
    "ppo": Method("raw", "DRL (PPO on the raw state)", PPO),
    "ppo-abs": Method("abs", "DRL-abs (recurrent PPO on the abstract state)", RecurrentPPO),
}

N_STEPS = 2048
"""Rollout length per env (Stable-Baselines3's default), shortened for budgets below one rollout."""
BATCH = 64
RETURNS_KEPT = 100
"""The training curve's mean return is over the last this many training episodes."""


THREADS = 1
"""torch threads: small networks on a shared 2-core machine run several times faster on one
thread than fighting over two (vectorised envs get the other core)."""


def make_env(task: str, observation: str, **env_args: Any) -> gym.Env:
    """The env a baseline trains and is evaluated on: a grid state channels first."""
    env = TaskEnv(task, observation=observation, **env_args)
    if observation == "raw" and len(env.observation_space.shape) == 3:
        return ChannelsFirst(env)
    return env


def make_vec(task: str, observation: str, n_envs: int, seed: int, **env_args: Any) -> TaskVecEnv:
    """The ``n_envs`` envs a baseline trains on, in one process: what
    ``make_vec_env(make_env, n_envs, seed)`` gives, step for step, without its per-env
    wrappers (:mod:`pbrlang.rl.vecenv`)."""
    env = TaskVecEnv(task, n_envs, observation, channels_first=True, **env_args)
    env.seed(seed)
    return env


def rollout_steps(timesteps: int, workers: int) -> int:
    """Steps per env per rollout: the default, or the whole budget when it is smaller."""
    return max(BATCH, min(N_STEPS, math.ceil(timesteps / workers)))


def build(method: str, env, seed: int, n_steps: int):
    """A fresh model of ``method`` on the vectorised ``env``."""
    m = METHODS[method]
    common = dict(n_steps=n_steps, batch_size=BATCH, seed=seed, verbose=0, device="cpu")
    if m.observation == "abs":
        return RecurrentPPO("MlpLstmPolicy", env, **common)
    if len(env.observation_space.shape) == 3:
        kwargs = dict(features_extractor_class=GridCNN, net_arch=HEADS)
        return PPO("CnnPolicy", env, policy_kwargs=kwargs, **common)
    return PPO("MlpPolicy", env, policy_kwargs=dict(net_arch=HEADS), **common)


class _Watch(BaseCallback):
    """Collects training returns and the curve; stops on request or at the time budget."""

    def __init__(self, should_stop: Callable[[], bool], deadline: float | None,
                 progress: Callable[[int, float | None], None]):
        super().__init__()
        self.should_stop, self.deadline, self.progress = should_stop, deadline, progress
        self.returns: deque[float] = deque(maxlen=RETURNS_KEPT)
        self.curve: list[list[float]] = []
        self.stopped: str | None = None
        self.start = time.perf_counter()

    def mean_return(self) -> float | None:
        return statistics.fmean(self.returns) if self.returns else None

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            episode = info.get("episode")
            if episode is not None:
                self.returns.append(float(episode["r"]))
        if self.should_stop():
            self.stopped = "interrupted"
        elif self.deadline is not None and time.perf_counter() >= self.deadline:
            self.stopped = "time budget"
        self.progress(self.num_timesteps, self.mean_return())
        return self.stopped is None

    def _on_rollout_end(self) -> None:
        mean = self.mean_return()
        self.curve.append([self.num_timesteps, None if mean is None else round(mean, 6),
                           round(time.perf_counter() - self.start, 3)])


@dataclass
class Trained:
    model: Any
    timesteps: int
    """Timesteps actually trained."""
    seconds: float
    curve: list
    stopped: str | None
    """None (the budget was trained), ``"interrupted"`` or ``"time budget"``."""
    n_steps: int


def train(method: str, task: str, timesteps: int, seed: int, workers: int, time_budget: float | None,
          should_stop: Callable[[], bool], progress: Callable[[int, float | None], None],
          env_args: dict[str, Any] | None = None) -> Trained:
    """Train ``method`` on ``task`` for ``timesteps`` (fewer when stopped)."""
    torch.set_num_threads(THREADS)
    observation = METHODS[method].observation
    args = dict(env_args or {})
    env = make_vec(task, observation, workers, seed, **args)
    n_steps = rollout_steps(timesteps, workers)
    model = build(method, env, seed, n_steps)
    start = time.perf_counter()
    watch = _Watch(should_stop, None if time_budget is None else start + time_budget, progress)
    try:
        model.learn(total_timesteps=timesteps, callback=watch, progress_bar=False)
    finally:
        env.close()
    seconds = time.perf_counter() - start
    return Trained(model, model.num_timesteps, seconds, watch.curve, watch.stopped, n_steps)


EVAL_BATCH = 128
"""Episodes evaluated side by side, one batched policy forward per step for all of them."""


def evaluate(model, make: Callable[[], gym.Env], seeds, progress: Callable[[int], None] | None = None,
             batch: int = EVAL_BATCH) -> Evaluation:
    """The deterministic policy on each seed, from ``env.reset(seed=s)`` to the episode's end.

    ``batch`` envs from ``make()`` run episodes side by side: each step is one forward of
    the policy for all of them, and an env whose episode ends takes the next seed (a
    recurrent policy's state restarts there, as it would for a new episode alone)."""
    seeds = list(seeds)
    recurrent = isinstance(model, RecurrentPPO)
    envs = [make() for _ in range(min(batch, len(seeds)))]
    episodes: list[EpisodeResult | None] = [None] * len(seeds)
    todo = iter(range(len(seeds)))
    slot_seed: list[int | None] = [None] * len(envs)
    totals = [0.0] * len(envs)
    obs = [None] * len(envs)
    starts = np.ones((len(envs),), dtype=bool)

    def start(i: int) -> None:
        k = next(todo, None)
        slot_seed[i] = k
        if k is not None:
            obs[i], _ = envs[i].reset(seed=seeds[k])
            totals[i], starts[i] = 0.0, True

    for i in range(len(envs)):
        start(i)
    state = None
    while any(k is not None for k in slot_seed):
        batch_obs = np.stack(obs)
        if recurrent:
            actions, state = model.predict(batch_obs, state=state, episode_start=starts, deterministic=True)
            starts[:] = False
        else:
            actions, _ = model.predict(batch_obs, deterministic=True)
        for i, env in enumerate(envs):
            k = slot_seed[i]
            if k is None:
                continue  # no seeds left for this env: its row in the batch is ignored
            obs[i], reward, terminated, truncated, _ = env.step(int(actions[i]))
            totals[i] += reward
            if terminated or truncated:
                task_env: TaskEnv = env.unwrapped
                world, domain = task_env.world, task_env.domain
                episodes[k] = EpisodeResult(
                    seeds[k], totals[i], task_env.steps, Status.TERMINATED if terminated else Status.HORIZON,
                    domain.is_success(world, totals[i]), extras=domain.episode_extras(world),
                    sim_steps=task_env.steps)
                if progress is not None:
                    progress(1)
                start(i)
    return Evaluation(episodes)


META = "pbrlang"
"""The model attribute (saved in the .zip) that says how to rebuild its env."""


def save_atomic(model, path: Path, meta: dict[str, Any]) -> None:
    """Write the model to ``path`` so that a signal leaves the old file or the whole new one."""
    setattr(model, META, meta)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.zip")
    try:
        model.save(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def model_meta(path: Path) -> dict[str, Any]:
    """The pbrlang record saved in a model file; ValueError for a file that is not one."""
    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(z.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as e:
        raise ValueError(f"{path}: not a model saved by `pbrlang baseline` ({type(e).__name__}: {e})") from None
    meta = data.get(META)
    if not isinstance(meta, dict) or meta.get("method") not in METHODS:
        raise ValueError(f"{path}: a Stable-Baselines3 model, but not one saved by `pbrlang baseline`")
    return meta


def load(path: Path):
    """A saved model (PPO or RecurrentPPO, as its record says) and that record."""
    meta = model_meta(path)
    torch.set_num_threads(THREADS)
    return METHODS[meta["method"]].algorithm.load(path, device="cpu"), meta
