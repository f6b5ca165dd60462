"""What the highway domain leaves out of ``env.step`` (observation, reward terms, info)
and its faster neighbour search change no trajectory: positions, headings and speeds of
every vehicle equal the unmodified highway-env's, bit for bit, step by step."""

from __future__ import annotations

import random

import pytest

pytest.importorskip("highway_env")

import gymnasium  # noqa: E402
import numpy as np  # noqa: E402

from pbrlang.domains.base import make  # noqa: E402
from pbrlang.domains.highway.fastroad import FastRoad  # noqa: E402


@pytest.mark.parametrize("env_id, stock, vehicles, seeds, reward_kind", [
    ("highway-fast", "highway-fast-v0", 20, range(4), "rightmost"),
    ("highway", "highway-v0", 12, range(2), "rightmost"),
    ("highway-fast", "highway-fast-v0", 30, range(4, 7), "highway-env"),
])
def test_trajectories_equal_the_unmodified_env(env_id, stock, vehicles, seeds, reward_kind):
    d = make(env_id, vehicles=vehicles, reward=reward_kind)
    for seed in seeds:
        ref = gymnasium.make(stock, config=dict(d.config)).unwrapped
        ref.reset(seed=seed)
        w = d.reset(seed)
        assert type(w.env.road) is FastRoad and type(ref.road) is not FastRoad
        rng = random.Random(seed)
        for _ in range(8):
            action = rng.randrange(5)
            reward = w.step(action)
            _, ref_reward, *_ = ref.step(action)
            assert len(w.env.road.vehicles) == len(ref.road.vehicles)
            for mine, theirs in zip(w.env.road.vehicles, ref.road.vehicles):
                assert np.array_equal(mine.position, theirs.position)
                assert mine.heading == theirs.heading and mine.speed == theirs.speed
                assert mine.lane_index == theirs.lane_index and mine.crashed == theirs.crashed
            assert w.done == ref.vehicle.crashed
            rewarded = ref.vehicle.target_lane_index[2] == d.config.get("lanes_count", ref.config["lanes_count"]) - 1 \
                and ref.vehicle.speed_index == 2 and not ref.vehicle.crashed
            assert reward == (ref_reward if reward_kind == "highway-env" else 1.0 if rewarded else 0.0)
            if w.done:
                break


def test_the_fast_neighbour_search_answers_as_highway_envs():
    from highway_env.road.road import Road

    d = make("highway-fast", vehicles=20)
    for seed in range(3):
        w = d.reset(seed)
        road = w.env.road
        for _ in range(3):
            w.step(1)
            for v in road.vehicles:
                for index in road.network.all_side_lanes(v.lane_index):
                    assert road.neighbour_vehicles(v, index) == Road.neighbour_vehicles(road, v, index)
