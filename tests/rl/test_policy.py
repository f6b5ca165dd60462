"""A program as a policy (pbrlang.rl.policy): driven one skill per ``env.step`` from a
plain Gymnasium loop, it collects exactly the rewards ``pbrlang run`` reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pbrlang.cli import main
from pbrlang.rl.env import TaskEnv
from pbrlang.rl.policy import ProgramPolicy
from pbrlang.runtime.outcome import Status

ROOT = Path(__file__).parents[2]
PROGRAMS = sorted((ROOT / "programs").rglob("*.pbr"))
SEEDS = 20


ENVS = {"highway/highway.pbr": "highway-fast"}
"""Programs synthesized on an id their path does not name (tasks/highway/highway.toml's env)."""


def _domain_of(path: Path) -> str:
    """programs/<family>/[...]/[figNN_]<task>.pbr -> <family>-<task>, unless ENVS names it."""
    rel = path.relative_to(ROOT / "programs")
    if rel.as_posix() in ENVS:
        return ENVS[rel.as_posix()]
    return f"{rel.parts[0]}-{path.stem.rpartition('_')[2]}"


def _run_rewards(path: Path, domain_id: str, capsys) -> list[float]:
    assert main(["run", str(path), "--env", domain_id, "--seeds", str(SEEDS), "--json"]) == 0
    return [e["reward"] for e in json.loads(capsys.readouterr().out)["per_episode"]]


def _policy_rewards(path: Path, domain_id: str, observation: str) -> list[float]:
    env = TaskEnv(domain_id, observation=observation)
    policy = ProgramPolicy.load(str(path), env)
    rewards = []
    for seed in range(SEEDS):
        env.reset(seed=seed)
        policy.reset()
        total = 0.0
        while (action := policy.act()) is not None:
            _, reward, terminated, truncated, _ = env.step(action)
            total += reward
            if terminated or truncated:
                break
        rewards.append(total)
    return rewards


def test_every_shipped_program_is_found():
    assert len(PROGRAMS) >= 14


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: str(p.relative_to(ROOT / "programs")))
def test_the_policy_collects_the_rewards_of_pbrlang_run(path, capsys):
    domain_id = _domain_of(path)
    assert _policy_rewards(path, domain_id, "abs") == _run_rewards(path, domain_id, capsys)


def test_status_and_end_of_program():
    env = TaskEnv("karel-maze")
    policy = ProgramPolicy.load(str(ROOT / "programs/karel/maze.pbr"), env)
    env.reset(seed=1)
    policy.reset()
    while (action := policy.act()) is not None:
        if env.step(action)[2]:
            break
    assert policy.status is Status.TERMINATED  # before the program is asked again
    assert policy.act() is None and policy.status is Status.TERMINATED


def test_a_call_outside_the_envs_actions_is_named(tmp_path):
    env = TaskEnv(str(ROOT / "tasks/minigrid/doorkey.toml"))
    prog = tmp_path / "p.pbr"
    prog.write_text("put(key);\n")
    policy = ProgramPolicy.load(str(prog), env)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"calls put\(key\), not an action of this env"):
        policy.act()
