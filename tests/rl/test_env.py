"""The Gymnasium adapter (pbrlang.rl.env): every registered domain passes ``check_env``,
one step is one skill call with the domain's reward, and ``reset(seed=s)`` is the world
``pbrlang run --seed s`` starts from."""

from __future__ import annotations

import random
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pbrlang  # noqa: F401  (registers the Gymnasium ids)
from pbrlang.domains.base import make, registered
from pbrlang.gym_ids import task_gym_id
from pbrlang.rl.env import NoRawObservation, TaskEnv

ROOT = Path(__file__).parents[2]
DOMAINS = [s.id for s in registered()]


@pytest.mark.parametrize("domain_id", DOMAINS)
def test_every_domain_passes_check_env_raw_and_abs(domain_id):
    for observation in ("raw", "abs"):
        env = gym.make(task_gym_id(domain_id), observation=observation)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # check_env's warnings are failures here
            check_env(env.unwrapped, skip_render_check=True)


def test_karel_stock_ids_still_make_their_own_env():
    env = gym.make("pbrlang/Karel-Maze-v0")
    assert env.reset(seed=0)[0].shape == (8, 8, 16)


@pytest.mark.parametrize("domain_id", ["karel-harvester", "minigrid-doorkey"])
def test_a_step_is_one_skill_call_from_the_seeds_world(domain_id):
    env = TaskEnv(domain_id, observation="raw")
    domain = make(domain_id)
    for seed in (3, 4):
        obs, info = env.reset(seed=seed)
        world = domain.reset(seed)
        assert np.array_equal(obs, np.asarray(domain.observation(world), dtype=np.uint8))
        rng = random.Random(seed)
        skills = domain.signature.ground_skills()
        for _ in range(40):
            a = rng.randrange(len(skills))
            name, args = skills[a]
            expected = domain.skill(name)(world, *args)
            obs, reward, terminated, truncated, info = env.step(a)
            assert reward == expected and terminated == world.done
            assert np.array_equal(obs, np.asarray(domain.observation(world), dtype=np.uint8))
            if terminated:
                break


def test_abs_observation_is_alpha_over_the_tasks_predicates():
    env = TaskEnv(str(ROOT / "tasks/minigrid/doorkey.toml"))
    assert env.action_names == ["move", "turnLeft", "turnRight", "toggle", "pickUp(key)"]
    assert sorted(env.predicate_names) == sorted(
        ["frontIsClear", "leftIsClear", "rightIsClear", "present(goal)", "leftIs(goal)", "rightIs(goal)",
         "present(closedDoor)", "present(lockedDoor)", "present(key)", "leftIs(key)", "rightIs(key)"])
    obs, _ = env.reset(seed=0)
    alpha = env.domain.abstraction()(env.domain.reset(0))
    ground = env.domain.signature.ground_predicates()
    names = [f"{n}({', '.join(a)})" if a else n for n, a in ground]
    assert list(obs) == [alpha >> names.index(p) & 1 for p in env.predicate_names]


def test_horizon_truncates():
    env = TaskEnv("karel-maze", observation="abs")
    env.reset(seed=0)
    turn = env.action_names.index("turnLeft")
    for _ in range(env.horizon - 1):
        assert env.step(turn)[3] is False
    assert env.step(turn)[3] is True


def test_a_domain_without_a_state_tensor_says_so(frozenlake):
    env = TaskEnv("frozenlake", observation="abs")
    assert env.observation_space.n == len(env.domain.signature.ground_predicates())
    with pytest.raises(NoRawObservation, match="frozenlake has no raw observation"):
        TaskEnv("frozenlake", observation="raw")


@pytest.mark.parametrize("domain_id", [d for d in DOMAINS if d.startswith("karel-")])
def test_karel_raw_observation_kept_up_to_date_is_the_worlds(domain_id):
    """The in-place Karel tensor (pbrlang.rl.observe) against one built from the world on
    every step of random play; an observation the caller keeps never changes."""
    env = TaskEnv(domain_id, observation="raw")
    domain, rng = env.domain, random.Random(domain_id)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        kept, frozen = obs, obs.copy()
        for _ in range(env.horizon):
            obs, _, terminated, truncated, _ = env.step(rng.randrange(env.action_space.n))
            assert np.array_equal(obs, np.asarray(domain.observation(env.world), dtype=np.uint8))
            if terminated or truncated:
                break
        assert np.array_equal(kept, frozen)


def test_karel_raw_observation_through_an_opening_door():
    """DoorKey's door opens (walls change) when its program picks up the key."""
    from pbrlang.rl.policy import ProgramPolicy

    env = TaskEnv("karel-doorkey", observation="raw")
    policy = ProgramPolicy.load(str(ROOT / "programs/karel/doorkey.pbr"), env)
    env.reset(seed=0)
    walls = bytes(env.world.walls)
    policy.reset()
    while (action := policy.act()) is not None:
        obs, _, terminated, truncated, info = env.step(action)
        assert np.array_equal(obs, np.asarray(env.domain.observation(env.world), dtype=np.uint8))
        if terminated or truncated:
            break
    assert bytes(env.world.walls) != walls and info["return"] == 1.0
