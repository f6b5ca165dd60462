"""The Gymnasium wrappers of the Karel tasks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from pbrlang.domains.karel.gym_env import GYM_IDS, KarelGymEnv, gym_id, register_gym_envs
from pbrlang.domains.karel.world import KarelWorld

IDS = sorted(GYM_IDS.items())


def test_ids_are_registered_on_import():
    assert GYM_IDS["karel-harvester"] == "pbrlang/Karel-Harvester-v0"
    assert gym_id("karel-stairclimber") == "pbrlang/Karel-StairClimber-v0"
    assert len(set(GYM_IDS.values())) == 7
    for gid in GYM_IDS.values():
        assert gid in gym.envs.registration.registry
    assert register_gym_envs() == list(GYM_IDS.values())  # idempotent


@pytest.mark.parametrize("tid, gid", IDS)
def test_spaces_and_observation(tid, gid):
    env = gym.make(gid)
    obs, info = env.reset(seed=5)
    world = env.unwrapped.world
    h, w = world.height, world.width
    assert env.observation_space.shape == (h, w, 16) and env.observation_space.dtype == np.uint8
    assert env.action_space == gym.spaces.Discrete(5)
    assert obs.dtype == np.uint8 and obs.shape == (h, w, 16)
    assert np.array_equal(obs, world.observation().astype(np.uint8))
    assert obs[..., :4].sum() == 1 and obs[world.row, world.col, world.dir] == 1
    assert (obs[..., 5:].sum(axis=2) == 1).all()
    assert obs[..., 4].sum() == sum(world.walls)
    assert info == {"score": 0.0, "steps": 0}


def test_actions_follow_the_signature_order_and_rewards_match():
    env = KarelGymEnv("karel-harvester")
    env.reset(seed=0)
    shadow = env.domain.reset(0)  # the harvester start does not depend on the seed
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = int(rng.integers(5))
        _, reward, terminated, truncated, info = env.step(a)
        expected = getattr(KarelWorld, KarelWorld.SKILL_NAMES[a]).__name__
        assert expected == ("move", "turnLeft", "turnRight", "pickUp", "put")[a]
        assert reward == shadow.step(a)
        assert env.unwrapped.world.snapshot() == shadow.snapshot()
        assert info["score"] == shadow.score
        if terminated or truncated:
            break


def test_termination_when_solved():
    env = KarelGymEnv("karel-fourcorners")
    env.reset(seed=0)
    # Fig. 26 unrolled: along each wall, put, turn left; 4 corners.
    total = 0.0
    terminated = False
    while not terminated:
        w = env.world
        if w.frontIsClear():
            _, r, terminated, truncated, _ = env.step(0)
        else:
            _, r, terminated, truncated, _ = env.step(4)
            total += r
            if terminated:
                break
            _, r, terminated, truncated, _ = env.step(1)
        total += r
        assert not truncated
    assert total == 1.0 and env.world.done


def test_truncation_at_the_horizon():
    env = gym.make("pbrlang/Karel-Maze-v0", horizon=5)
    env.reset(seed=1)
    flags = [env.step(1)[3] for _ in range(5)]  # turning never ends a maze episode
    assert flags == [False] * 4 + [True]


def test_seeding_is_reproducible_and_env_args_pass_through():
    a = gym.make("pbrlang/Karel-Maze-v0", size=20, blocked_move="turn_around")
    b = gym.make("pbrlang/Karel-Maze-v0", size=20, blocked_move="turn_around")
    oa, _ = a.reset(seed=123)
    ob, _ = b.reset(seed=123)
    assert oa.shape == (20, 20, 16) and np.array_equal(oa, ob)
    assert a.unwrapped.world.blocked_move == "turn_around"
    for act in [0, 0, 2, 0, 1, 0, 3, 4, 0]:
        assert np.array_equal(a.step(act)[0], b.step(act)[0])
    seeds = {a.reset(seed=s)[0].tobytes() for s in range(6)}
    assert len(seeds) > 1


def test_render_modes():
    env = gym.make("pbrlang/Karel-CleanHouse-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (14 * 16, 22 * 16, 3) and img.dtype == np.uint8
    env = gym.make("pbrlang/Karel-CleanHouse-v0", render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert text.splitlines()[1].endswith("##########v#......#")
    with pytest.raises(ValueError):
        KarelGymEnv("karel-maze", render_mode="human")


def test_step_before_reset_and_bad_actions():
    env = KarelGymEnv("karel-maze")
    with pytest.raises(RuntimeError):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(7)
