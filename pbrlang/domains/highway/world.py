"""One highway-env episode as a pbrlang world.

A skill is one policy step of highway-env: the meta-action goes to the ego car's
speed and steering controllers and the traffic is simulated for
``simulation_frequency / policy_frequency`` frames, exactly as ``env.step`` does it.
What ``env.step`` does besides (building the Kinematics observation with pandas,
the reward terms and the info dict, rendering) is skipped: none of it changes the
state, and the predicates read the state directly.  ``tests/domains/test_highway_speed.py``
compares positions and speeds frame by frame with the unmodified ``env.step``.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

# highway-env's DiscreteMetaAction indices (ACTIONS_ALL)
LANE_LEFT, IDLE, LANE_RIGHT, FASTER, SLOWER = range(5)


class HighwayWorld:
    """highway-env's environment object plus the episode's bookkeeping."""

    __slots__ = ("env", "ttc", "margin", "step_reward", "env_reward", "done", "crashed", "sim_steps", "policy_steps",
                 "rightmost_top")

    def __init__(self, env, ttc: float, margin: float = 5.0, step_reward: float = 1.0, env_reward: bool = False):
        self.env = env
        self.ttc = ttc
        """The time-to-collision threshold of the clearance predicates [s]."""
        self.margin = margin
        """The gap counted as touching in a time-to-collision [m]."""
        self.step_reward = step_reward
        self.env_reward = env_reward
        """Whether a step earns highway-env's own reward (its ``_reward``, the env's config
        unnormalized) rather than 1 in the right-most lane at the top speed set-point."""
        self.done = False
        self.crashed = False
        self.sim_steps = 0
        """Simulation frames since reset (``simulation_frequency`` per second)."""
        self.policy_steps = 0
        self.rightmost_top = 0
        """Steps ended in the right-most lane at the top speed set-point without a crash:
        the paper's text's reward, counted under either reward."""

    def copy(self) -> "HighwayWorld":
        """An exact, independent copy: highway-env's own ``__deepcopy__`` of the env
        (vehicles, their controllers and the RNG), sharing the road network, which no
        step writes."""
        env = self.env
        memo = {id(env.road.network): env.road.network, id(env.config): env.config}
        new = object.__new__(HighwayWorld)
        new.env = copy.deepcopy(env, memo)
        new.ttc, new.margin, new.step_reward, new.env_reward = self.ttc, self.margin, self.step_reward, self.env_reward
        new.done, new.crashed = self.done, self.crashed
        new.sim_steps, new.policy_steps, new.rightmost_top = self.sim_steps, self.policy_steps, self.rightmost_top
        return new

    @property
    def ego(self):
        return self.env.vehicle

    def step(self, action: int) -> float:
        """One policy step with a meta-action; the reward of the state it ends in."""
        env = self.env
        env.time += 1 / env.config["policy_frequency"]
        before = env.steps
        env._simulate(action)
        self.sim_steps += env.steps - before
        self.policy_steps += 1
        ego = env.vehicle
        rewarded = not ego.crashed and on_rightmost_lane(ego) and at_top_speed(ego)
        self.rightmost_top += rewarded
        self.crashed = self.done = bool(ego.crashed)
        if self.env_reward:
            return self.step_reward * float(env._reward(action))
        return self.step_reward if rewarded else 0.0

    def observation(self) -> np.ndarray:
        """highway-env's Kinematics observation (presence, x, y, vx, vy of the ego car and
        its 4 nearest neighbours, relative and scaled to [-1, 1]) as uint8 0..254."""
        obs = np.asarray(self.env.observation_type.observe(), dtype=np.float64)
        return np.rint((np.clip(obs, -1.0, 1.0) + 1.0) * 127.0).astype(np.uint8)

    def snapshot(self) -> tuple:
        """Every vehicle's position, heading, speed, lanes and controller set-points, the
        ego car's flags and the step counters: equal for equal states."""
        rows: list[Any] = []
        for v in self.env.road.vehicles:
            rows.append((float(v.position[0]), float(v.position[1]), float(v.heading), float(v.speed),
                         v.lane_index, getattr(v, "target_lane_index", None),
                         float(getattr(v, "target_speed", 0.0)), bool(v.crashed)))
        return (tuple(rows), self.done, self.sim_steps, self.policy_steps, self.rightmost_top)


def lanes(vehicle) -> int:
    """The number of lanes of the road segment the vehicle's target lane is on."""
    _from, _to, _ = vehicle.target_lane_index
    return len(vehicle.road.network.graph[_from][_to])


def on_rightmost_lane(vehicle) -> bool:
    """Whether the controllers' target lane is the right-most one (highway-env's own
    right-lane reward reads the target lane too)."""
    return int(vehicle.target_lane_index[2]) == lanes(vehicle) - 1


def at_top_speed(vehicle) -> bool:
    """Whether the speed set-point is the highest of the target speeds."""
    return int(vehicle.speed_index) == len(vehicle.target_speeds) - 1
