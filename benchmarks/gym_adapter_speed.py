"""Benchmark: env steps/s through the Gymnasium adapters beside the domain's own skill calls/s.

    .venv/bin/python benchmarks/gym_adapter_speed.py [--steps 20000] [--batch 16] [--repeats 5]
        [--envs karel-maze,...] [--json FILE]

Per domain, one fixed random sequence of actions (the ground skills, uniformly) is
played side by side in one process, for each observation kind:

* ``bare``: skill calls ``f(world, *args)`` (a new episode from ``domain.reset(seed)`` when
  the world is done or the horizon is reached);
* ``step``: ``env.step`` of one :class:`pbrlang.rl.env.TaskEnv` (``env.reset(seed=...)`` at
  the same points);
* ``dummy``: ``--batch`` TaskEnvs in Stable-Baselines3's DummyVecEnv (each in Monitor,
  as ``make_vec_env`` makes them: what ``pbrlang baseline`` trained on before TaskVecEnv);
* ``batched``: one :class:`pbrlang.rl.vecenv.TaskVecEnv` of ``--batch`` worlds.

The vectorised two play the sequence ``--batch`` actions a step and reset episodes
themselves.  CPU time (``time.process_time``); each repeat times every path once, in turn,
and the ratio is the repeat's bare time over the path's; median and range over
``--repeats``.  The adapter must not be what limits training: the target is a ratio of at
least 0.5.  ``--json FILE`` also writes the rows, the machine, the command and the code's
commit (results/baselines/adapter-speed*.json).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import random
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.env_util import make_vec_env

import pbrlang
from pbrlang.domains.base import registered
from pbrlang.rl.env import NoRawObservation, TaskEnv
from pbrlang.rl.vecenv import TaskVecEnv

PATHS = ("step", "dummy", "batched")


def bare(env: TaskEnv, actions: list[int]) -> float:
    """CPU seconds for the skill calls alone, episodes reset as the env would."""
    domain, skills, horizon = env.domain, env._skills, env.horizon
    seed, world, steps = 0, domain.reset(0), 0
    start = time.process_time()
    for a in actions:
        f, args = skills[a]
        f(world, *args)
        steps += 1
        if world.done or steps >= horizon:
            seed += 1
            world, steps = domain.reset(seed), 0
    return time.process_time() - start


def adapted(env: TaskEnv, actions: list[int]) -> float:
    """CPU seconds for the same actions as ``env.step`` calls."""
    seed = 0
    env.reset(seed=0)
    step, reset = env.step, env.reset
    start = time.process_time()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            seed += 1
            reset(seed=seed)
    return time.process_time() - start


def vectorised(env, actions: np.ndarray) -> float:
    """CPU seconds for the same actions, a row of ``actions`` per ``env.step``."""
    env.seed(0)
    env.reset()
    step = env.step
    start = time.process_time()
    for row in actions:
        step(row)
    return time.process_time() - start


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--batch", type=int, default=16, help="envs of the vectorised paths")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--envs", help="comma-separated domain ids (default: every task-group domain)")
    p.add_argument("--json", metavar="FILE", help="also write the rows here")
    a = p.parse_args()
    steps = a.steps // a.batch * a.batch
    rows = []
    ids = a.envs.split(",") if a.envs else [s.id for s in registered() if s.group == "task"]
    print(f"{'domain':22} {'skill calls/s':>13}  ratios, median (range) of {a.repeats}: "
          + "  ".join(f"{kind} {path}" for kind in ("abs", "raw") for path in PATHS))
    for domain_id in ids:
        kinds = {}
        for kind in ("abs", "raw"):
            try:
                env = TaskEnv(domain_id, observation=kind)
            except NoRawObservation:
                continue
            kinds[kind] = {"step": env, "batched": TaskVecEnv(domain_id, a.batch, kind),
                           "dummy": make_vec_env(TaskEnv, n_envs=a.batch, env_kwargs={"task": domain_id,
                                                                                      "observation": kind})}
        rng = random.Random(0)
        actions = [rng.randrange(kinds["abs"]["step"].action_space.n) for _ in range(steps)]
        batches = np.array(actions).reshape(-1, a.batch)

        def once(kind: str, path: str) -> float:
            env = kinds[kind][path]
            return adapted(env, actions) if path == "step" else vectorised(env, batches)

        # Warm every path first: MiniGrid's per-start memos and caches fill on first use.
        bare(kinds["abs"]["step"], actions)
        for kind in kinds:
            for path in PATHS:
                once(kind, path)
        times: dict[str, list[float]] = {"bare": []}
        for _ in range(a.repeats):
            times["bare"].append(bare(kinds["abs"]["step"], actions))
            for kind in kinds:
                for path in PATHS:
                    times.setdefault(f"{kind}_{path}", []).append(once(kind, path))
        row = {"domain": domain_id, "skill_calls_per_s": round(steps / statistics.median(times["bare"]))}
        cells = [f"{domain_id:22} {row['skill_calls_per_s']:13,}"]
        for key, ts in times.items():
            if key == "bare":
                continue
            ratios = [b / t for b, t in zip(times["bare"], ts)]
            row |= {f"{key}_steps_per_s": round(steps / statistics.median(ts)),
                    f"{key}_ratio": round(statistics.median(ratios), 3),
                    f"{key}_ratio_range": [round(min(ratios), 3), round(max(ratios), 3)]}
            cells.append(f"{key} {statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})")
        rows.append(row)
        print("  ".join(cells), flush=True)
    if a.json:
        code = Path(pbrlang.__file__).parents[1]
        commit = subprocess.run(["git", "-C", str(code), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(code), "status", "--porcelain", "pbrlang"], capture_output=True,
                               text=True).stdout.strip()
        record = {"rows": rows, "settings": {"steps": steps, "batch": a.batch, "repeats": a.repeats},
                  "command": shlex.join([Path(sys.executable).name, *sys.argv]),
                  "code": f"{commit}{' (uncommitted changes)' if dirty else ''}",
                  "machine": f"{platform.node()} ({platform.machine()}, {cpu_model()}, {os.cpu_count()} cores, "
                             f"CPython {platform.python_version()})",
                  "date": datetime.date.today().isoformat()}
        Path(a.json).write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
