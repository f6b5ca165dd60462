"""The highway DSL (paper §5.3): its signature, and what its predicates and skills mean.

All lanes are relative to the ego car's *target lane*, the set-point of its steering
controller (where ``laneLeft()`` / ``laneRight()`` move it, and the lane highway-env's
own right-lane reward reads).  Time-to-collision between a follower and its leader
in one lane, from current positions and speeds:

    gap = s_leader - s_follower - (length_leader + length_follower) / 2 - margin
    ttc = 0 if gap <= 0, else gap / (v_follower - v_leader) if the follower is faster, else infinity

with ``s`` the position along the lane, ``v`` the speed along it, and ``margin``
(env arg, 5 m: the bumper-to-bumper gap highway-env's own drivers keep at standstill,
``IDMVehicle.DISTANCE_WANTED`` less a car's length) the distance counted as touching.  A lane is
*clear ahead* when the ego car's ttc to the nearest car ahead of it in that lane is at
least the threshold (env arg ``ttc``, 3 s), and *clear behind* when the nearest car
behind it there has a ttc to the ego car of at least the threshold.
"""

from __future__ import annotations

import math
from typing import Callable

from pbrlang.domains.base import PredicateSig, Signature, SkillSig
from pbrlang.domains.highway.world import FASTER, IDLE, LANE_LEFT, LANE_RIGHT, SLOWER, HighwayWorld, \
    at_top_speed, lanes, on_rightmost_lane

HIGHWAY_SIGNATURE = Signature(
    types=(),
    predicates=(
        PredicateSig("frontIsClear"),
        PredicateSig("leftIsClear"),
        PredicateSig("rightIsClear"),
        PredicateSig("onRightmostLane"),
        PredicateSig("atTopSpeed"),
        PredicateSig("crashed"),
    ),
    skills=(
        SkillSig("laneLeft"),
        SkillSig("laneRight"),
        SkillSig("faster"),
        SkillSig("slower"),
        SkillSig("idle"),
    ),
)


def _along(lane, vehicle) -> tuple[float, float]:
    """The vehicle's position and speed along ``lane``."""
    s, _ = lane.local_coordinates(vehicle.position)
    return s, vehicle.speed * math.cos(vehicle.heading - lane.heading_at(s))


def ttc(lane, follower, leader, margin: float = 0.0) -> float:
    """Time-to-collision of ``follower`` into ``leader`` along ``lane``, their gap less
    ``margin`` (module docstring)."""
    s_f, v_f = _along(lane, follower)
    s_l, v_l = _along(lane, leader)
    gap = s_l - s_f - (leader.LENGTH + follower.LENGTH) / 2 - margin
    if gap <= 0:
        return 0.0
    closing = v_f - v_l
    return gap / closing if closing > 0 else math.inf


def _clear_ahead(world: HighwayWorld, index) -> bool:
    ego = world.env.vehicle
    road = world.env.road
    front, _ = road.neighbour_vehicles(ego, index)
    return front is None or ttc(road.network.get_lane(index), ego, front, world.margin) >= world.ttc


def lane_clear(world: HighwayWorld, offset: int, behind: bool) -> bool:
    """Whether the lane ``offset`` lanes right of the target lane exists and is clear
    ahead (and, with ``behind``, behind) of the ego car."""
    ego = world.env.vehicle
    _from, _to, i = ego.target_lane_index
    j = int(i) + offset
    if not 0 <= j < lanes(ego):
        return False
    index = (_from, _to, j)
    road = world.env.road
    lane = road.network.get_lane(index)
    front, rear = road.neighbour_vehicles(ego, index)
    if front is not None and ttc(lane, ego, front, world.margin) < world.ttc:
        return False
    return not (behind and rear is not None and ttc(lane, rear, ego, world.margin) < world.ttc)


def frontIsClear(world: HighwayWorld) -> bool:
    """Clear ahead in the target lane and, during a lane change, in the lane the car is on."""
    if not lane_clear(world, 0, behind=False):
        return False
    ego = world.env.vehicle
    here = ego.lane_index
    return here == ego.target_lane_index or _clear_ahead(world, here)


def leftIsClear(world: HighwayWorld) -> bool:
    return lane_clear(world, -1, behind=True)


def rightIsClear(world: HighwayWorld) -> bool:
    return lane_clear(world, 1, behind=True)


def onRightmostLane(world: HighwayWorld) -> bool:
    return on_rightmost_lane(world.env.vehicle)


def atTopSpeed(world: HighwayWorld) -> bool:
    return at_top_speed(world.env.vehicle)


def crashed(world: HighwayWorld) -> bool:
    """True only in the last state of an episode that ends in a collision: ``while (not
    crashed())`` drives for the whole horizon (the task has no goal to loop towards)."""
    return bool(world.env.vehicle.crashed)


PREDICATES: dict[str, Callable[[HighwayWorld], bool]] = {
    f.__name__: f for f in (frontIsClear, leftIsClear, rightIsClear, onRightmostLane, atTopSpeed, crashed)
}
ACTIONS = {"laneLeft": LANE_LEFT, "laneRight": LANE_RIGHT, "faster": FASTER, "slower": SLOWER, "idle": IDLE}
SKILLS: dict[str, Callable[[HighwayWorld], float]] = {
    name: (lambda a: lambda w: w.step(a))(action) for name, action in ACTIONS.items()
}
