"""Benchmark: env steps/s through the Gymnasium adapter beside the domain's own skill calls/s.

    .venv/bin/python benchmarks/gym_adapter_speed.py [--steps 20000] [--envs karel-maze,...] [--json FILE]

Per domain, one fixed random sequence of actions (the ground skills, uniformly) is
played twice, side by side in one process: once as bare skill calls ``f(world, *args)``
(a new episode from ``domain.reset(seed)`` when the world is done or the horizon is
reached), once as ``env.step`` of :class:`pbrlang.rl.env.TaskEnv` for each observation
kind (``env.reset(seed=...)`` at the same points).  CPU time (``time.process_time``),
best of ``--repeats``.  The adapter must not be what limits training: the target is a
ratio of at least 0.5.  ``--json FILE`` also writes the rows, the machine and the code's
commit (results/baselines/adapter-speed*.json).
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import random
import subprocess
import time
from pathlib import Path

import pbrlang

from pbrlang.domains.base import registered
from pbrlang.rl.env import NoRawObservation, TaskEnv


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


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--envs", help="comma-separated domain ids (default: every task-group domain)")
    p.add_argument("--json", metavar="FILE", help="also write the rows here")
    a = p.parse_args()
    rows = []
    ids = a.envs.split(",") if a.envs else [s.id for s in registered() if s.group == "task"]
    print(f"{'domain':22} {'skill calls/s':>14} {'abs steps/s':>12} {'ratio':>6} {'raw steps/s':>12} {'ratio':>6}")
    for domain_id in ids:
        envs = {"abs": TaskEnv(domain_id, observation="abs")}
        try:
            envs["raw"] = TaskEnv(domain_id, observation="raw")
        except NoRawObservation:
            pass
        rng = random.Random(0)
        actions = [rng.randrange(envs["abs"].action_space.n) for _ in range(a.steps)]
        # Warm both paths first: MiniGrid's per-start memos and caches fill on first use.
        bare(envs["abs"], actions)
        base = min(bare(envs["abs"], actions) for _ in range(a.repeats))
        cells = [f"{domain_id:22} {a.steps / base:14,.0f}"]
        row = {"domain": domain_id, "skill_calls_per_s": round(a.steps / base)}
        for kind in ("abs", "raw"):
            if kind not in envs:
                cells.append(f"{'-':>12} {'-':>6}")
                continue
            adapted(envs[kind], actions)
            t = min(adapted(envs[kind], actions) for _ in range(a.repeats))
            cells.append(f"{a.steps / t:12,.0f} {base / t:6.2f}")
            row |= {f"{kind}_steps_per_s": round(a.steps / t), f"{kind}_ratio": round(base / t, 3)}
        rows.append(row)
        print(" ".join(cells), flush=True)
    if a.json:
        code = Path(pbrlang.__file__).parents[1]
        commit = subprocess.run(["git", "-C", str(code), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(code), "status", "--porcelain", "pbrlang"], capture_output=True,
                               text=True).stdout.strip()
        record = {"rows": rows, "settings": {"steps": a.steps, "repeats": a.repeats},
                  "code": f"{commit}{' (uncommitted changes)' if dirty else ''}",
                  "machine": f"{platform.node()} ({platform.machine()}, CPython {platform.python_version()})",
                  "date": datetime.date.today().isoformat()}
        Path(a.json).write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
